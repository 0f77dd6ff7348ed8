"""MATLAB files: a run's run.mat against its .npy arrays (scipy.io.loadmat), and estimate
reading .mat inputs as MATLAB's `save` writes them."""

import json
import subprocess

import numpy as np
import pytest

import frfsweep

from conftest import ROOT

sio = pytest.importorskip("scipy.io", reason="scipy is not installed: loadmat/savemat needed")

DEFAULT = ROOT / "sweeps" / "default.toml"


def test_run_mat_loads_in_scipy_with_every_array_equal_to_its_npy(tmp_path):
    text = DEFAULT.read_text().replace(
        'formats = ["npy", "csv", "png", "svg"]', 'formats = ["npy", "mat"]'
    )
    assert 'formats = ["npy", "mat"]' in text
    out = tmp_path / "run"
    r = frfsweep.run(text, out=out, engine="cpu")
    m = json.loads((out / "manifest.json").read_text())
    assert "run.mat" in m["files"]
    mat = sio.loadmat(out / "run.mat")
    npys = [f for f in m["files"] if f.endswith(".npy")]
    assert len(npys) >= 20
    for f in npys:
        a = np.load(out / f)
        v = mat[f[:-4]]
        assert v.dtype == np.float64, f
        if a.ndim >= 2:
            assert v.shape == a.shape, f
        else:
            assert v.shape == (1, a.size), f  # a 1-D array is a row, as savemat writes it
        b = v.reshape(a.shape)
        assert a.tobytes() == b.tobytes(), f
    # Every array of the manifest is in the file, and nothing else.
    names = {k for k in mat if not k.startswith("__")}
    assert names == {f[:-4] for f in npys}
    # A run written only as .mat loads through scipy.
    only = frfsweep.run(text.replace('["npy", "mat"]', '["mat"]'), out=tmp_path / "only", engine="cpu")
    assert only["gain_tire_force"].tobytes() == r["gain_tire_force"].tobytes()


@pytest.mark.parametrize("compress", [False, True])
def test_estimate_reads_mat_inputs_as_csv(tmp_path, compress, frfsweep_cli):
    rng = np.random.default_rng(3)
    n = 4000
    x = rng.standard_normal(n)
    y = np.convolve(x, [0.4, 0.4, 0.2], mode="same")
    # As MATLAB saves: column vectors, a scalar fs alongside (not a column).
    sio.savemat(
        tmp_path / "meas.mat",
        {"road": x[:, None], "accel": y[:, None], "fs": 100.0},
        do_compression=compress,
    )
    np.savetxt(tmp_path / "meas.csv", np.column_stack([x, y]), delimiter=",",
               header="road,accel", comments="", fmt="%.17g")
    outs = {}
    for ext in ["mat", "csv"]:
        out = tmp_path / f"est-{ext}"
        subprocess.run(
            [str(frfsweep_cli), "estimate", "--input", str(tmp_path / f"meas.{ext}"),
             "--input-column", "road", "--output-column", "accel", "--fs", "100",
             "--segment-length", "512", "--formats", "none", "--out", str(out)],
            check=True, capture_output=True,
        )
        outs[ext] = out
    for f in ["frequency.npy", "h1_gain_accel.npy", "h1_phase_accel.npy", "coherence_accel.npy"]:
        assert np.load(outs["mat"] / f).tobytes() == np.load(outs["csv"] / f).tobytes(), f


def test_estimate_names_the_int32_limit_of_mat_inputs(tmp_path, frfsweep_cli):
    """matfile 0.5 cannot parse int32 variables (int16 and single it reads): the error names
    the file and says how to save it instead, and nothing is written."""
    x = (np.random.default_rng(5).standard_normal(2000) * 1000).astype(np.int32)
    sio.savemat(tmp_path / "counts.mat", {"road": x[:, None], "accel": x[:, None]})
    out = tmp_path / "est"
    p = subprocess.run(
        [str(frfsweep_cli), "estimate", "--input", str(tmp_path / "counts.mat"),
         "--input-column", "road", "--output-column", "accel", "--fs", "100",
         "--segment-length", "256", "--formats", "none", "--out", str(out)],
        capture_output=True, text=True,
    )
    assert p.returncode != 0
    assert "counts.mat" in p.stderr and "int32" in p.stderr and "double(x)" in p.stderr, p.stderr
    assert not (out / "manifest.json").exists()
    # the same counts as int16 are read
    sio.savemat(tmp_path / "c16.mat", {"road": x[:, None].astype(np.int16),
                                        "accel": x[:, None].astype(np.int16)})
    subprocess.run(
        [str(frfsweep_cli), "estimate", "--input", str(tmp_path / "c16.mat"),
         "--input-column", "road", "--output-column", "accel", "--fs", "100",
         "--segment-length", "256", "--formats", "none", "--out", str(tmp_path / "e16")],
        check=True, capture_output=True,
    )
