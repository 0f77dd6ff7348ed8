"""frfsweep.run / frfsweep.load against the CLI's run of the same file."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

import frfsweep

from conftest import ROOT

DEFAULT = ROOT / "sweeps" / "default.toml"


@pytest.fixture(scope="module")
def py_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("py") / "run"
    seen = []
    r = frfsweep.run(
        str(DEFAULT), out=out, engine="cpu", progress=lambda d, t: seen.append((d, t))
    )
    return out, r, seen


def test_run_arrays_are_bit_identical_to_the_cli(py_run, cli_run):
    out, r, _ = py_run
    cli = cli_run(DEFAULT)
    cli_manifest = json.loads((cli / "manifest.json").read_text())
    npys = [f for f in cli_manifest["files"] if f.endswith(".npy")]
    assert len(npys) >= 20, npys
    assert sorted(f[:-4] for f in npys) == sorted(r.keys())
    for f in npys:
        a = np.load(cli / f)
        b = np.load(out / f)
        assert a.shape == b.shape, f
        # Bit for bit: the same bytes, NaN patterns included.
        assert a.tobytes() == b.tobytes(), f
        assert r[f[:-4]].tobytes() == a.tobytes(), f
    for f in ["variants.csv", "frf.csv"]:
        if (cli / f).exists():
            assert (cli / f).read_bytes() == (out / f).read_bytes(), f
    m = json.loads((out / "manifest.json").read_text())
    assert m["spec_hash"] == cli_manifest["spec_hash"]
    assert m["engine"] == cli_manifest["engine"]


def test_result_axes_units_and_manifest(py_run):
    out, r, seen = py_run
    g = r["gain_tire_force"]
    assert g.shape == (6, 40)
    assert [a.parameter for a in r.axes] == ["excitation.amplitude", "excitation.frequency"]
    assert [a.unit for a in r.axes] == ["m", "Hz"]
    assert [a.name for a in r.axes] == ["excitation_amplitude", "excitation_frequency"]
    np.testing.assert_array_equal(r.axes[1].values, r["axis_excitation_frequency"])
    assert r.unit("gain_tire_force") == "N/m"
    assert r.unit("phase_tire_force") == "rad"
    assert r.dims("gain_tire_force") == ["excitation_amplitude", "excitation_frequency"]
    assert r.manifest["status"] == "complete"
    assert r.path == Path(out)
    # The progress callback saw the start and the end.
    assert seen[0][1] == 240 and seen[-1] == (240, 240), seen


def test_load_reads_the_same_arrays(py_run):
    out, r, _ = py_run
    l = frfsweep.load(out)
    assert sorted(l.keys()) == sorted(r.keys())
    for k in r:
        assert l[k].tobytes() == r[k].tobytes(), k
    assert l.manifest == r.manifest


def test_load_refuses_a_directory_without_manifest(tmp_path):
    with pytest.raises(frfsweep.FrfsweepError, match="no manifest"):
        frfsweep.load(tmp_path)


def test_run_without_out_keeps_arrays_in_memory(py_run):
    _, r, _ = py_run
    text = DEFAULT.read_text().replace('formats = ["npy", "csv", "png", "svg"]', 'formats = ["npy"]')
    m = frfsweep.run(text, engine="cpu", set={"excitation.settle_time": 8.0})
    assert m.path is None
    assert m["gain_tire_force"].tobytes() == r["gain_tire_force"].tobytes()


def test_errors_carry_the_cli_message(tmp_path):
    bad = DEFAULT.read_text().replace("sprung_mass = 300.0", "sprung_mass = -300.0")
    f = tmp_path / "bad.toml"
    f.write_text(bad)
    with pytest.raises(frfsweep.FrfsweepError) as e:
        frfsweep.run(str(f), out=tmp_path / "o", engine="cpu")
    msg = str(e.value)
    assert f"{f}:10: `vehicle.sprung_mass`" in msg, msg
    with pytest.raises(ValueError, match="unknown engine"):
        frfsweep.run(str(DEFAULT), out=tmp_path / "o", engine="tpu")


def test_to_xarray(py_run):
    xr = pytest.importorskip("xarray", reason="xarray is not installed: to_xarray() is untested")
    _, r, _ = py_run
    ds = r.to_xarray()
    v = ds["gain_tire_force"]
    assert v.dims == ("excitation_amplitude", "excitation_frequency")
    assert v.attrs["units"] == "N/m"
    np.testing.assert_array_equal(ds["excitation_frequency"].values, r.axes[1].values)
    assert ds["excitation_frequency"].attrs["units"] == "Hz"
    np.testing.assert_array_equal(v.values, r["gain_tire_force"])


def test_to_xarray_sampled_axes_and_lines(cli_run):
    """Sampled axes become coordinates along ``sample``; multisine lines get their frequency."""
    pytest.importorskip("xarray", reason="xarray is not installed: to_xarray() is untested")
    lhs = frfsweep.load(cli_run(ROOT / "sweeps" / "damper-design-lhs.toml"))
    assert not lhs.is_grid
    ds = lhs.to_xarray()
    assert ds["rms_sprung_acceleration"].dims == ("sample",)
    for a in lhs.axes:
        c = ds.coords[a.name]
        assert c.dims == ("sample",), a.name
        np.testing.assert_array_equal(c.values, a.values)
        assert c.attrs["units"] == (a.unit or "") and c.attrs["kind"] == a.kind
    # one sample picked by its parameters, as an engineer would select it
    i = int(np.argmax(lhs.axes[0].values))
    sel = ds.isel(sample=i)
    assert float(sel[lhs.axes[0].name]) == lhs.axes[0].values.max()
    assert float(sel["rms_sprung_acceleration"]) == lhs["rms_sprung_acceleration"][i]

    bla = frfsweep.load(cli_run(ROOT / "sweeps" / "multisine-bla-map.toml"))
    ds = bla.to_xarray()
    v = ds["bla_gain_tire_force"]
    assert v.dims == ("excitation_amplitude", "line")
    np.testing.assert_array_equal(ds["line_frequency"].values, bla["bla_frequency"])
    assert ds["line_frequency"].attrs["units"] == "Hz"
    np.testing.assert_array_equal(ds["excitation_amplitude"].values, bla.axes[0].values)


def test_ctrl_c_abandons_the_batch_in_flight(tmp_path):
    """One long batch (the nonlinear bench map with a 125 s fit window: about 20 s on two
    cores): Ctrl-C 0.3 s in stops it inside the batch, keeps no partial result and leaves a
    resumable directory. Before, the batch ran to its end and the run finished."""
    import signal
    import threading

    out = tmp_path / "run"
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt, match="0 of 1 batches") as e:
            frfsweep.run(
                str(ROOT / "sweeps" / "bench-nonlinear-map.toml"),
                out=out,
                engine="cpu",
                batch_size=4096,
                set={"excitation.measure_time": 125.0},
            )
    finally:
        timer.cancel()
    assert "--resume" in str(e.value)
    assert not (out / "manifest.json").exists()
    assert json.loads((out / "progress.json").read_text())["finished"] == []
    assert not list(out.glob("batches/*")), list(out.glob("batches/*"))


def test_ctrl_c_stops_after_the_batch_in_flight_and_resume_finishes(tmp_path, cli_run):
    import signal

    out = tmp_path / "run"
    calls = []

    def progress(done, total):
        calls.append(done)
        if len(calls) == 2:  # after the first batch: as if Ctrl-C were pressed now
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt, match="--resume"):
        frfsweep.run(str(DEFAULT), out=out, engine="cpu", batch_size=16, progress=progress)
    assert not (out / "manifest.json").exists()  # not a finished run
    finished = json.loads((out / "progress.json").read_text())["finished"]
    assert 1 <= len(finished) < 15, len(finished)
    r = frfsweep.run(str(DEFAULT), out=out, engine="cpu", batch_size=16, resume=True)
    cli = cli_run(DEFAULT)
    for k in ["gain_tire_force", "phase_sprung_acceleration", "rms_suspension_deflection"]:
        assert r[k].tobytes() == np.load(cli / f"{k}.npy").tobytes(), k


def test_progress_true_draws_a_tqdm_bar(tmp_path, capsys):
    pytest.importorskip("tqdm", reason="tqdm is not installed: the default progress bar is untested")
    frfsweep.run(str(DEFAULT), out=tmp_path / "run", engine="cpu", batch_size=120, progress=True)
    err = capsys.readouterr().err
    assert "240/240" in err and "variant" in err, err
