"""frfsweep.analytic against the CLI's `analytic` and the closed form of a linear car."""

import subprocess

import numpy as np
import pytest

import frfsweep

from conftest import ROOT

LINEAR = {
    "vehicle": {"sprung_mass": 300.0, "unsprung_mass": 40.0},
    "spring": {"kind": "linear", "rate": 25000.0},
    "damper": {"kind": "linear", "coefficient": 1500.0},
    "tire": {"stiffness": 200000.0, "damping": 0.0, "lift_off": False},
}


def test_analytic_of_a_linear_car_dict_is_the_closed_form():
    f = np.array([0.5, 1.0, 1.4, 3.0, 10.0, 25.0])
    a = frfsweep.analytic(LINEAR, frequencies=f)
    assert a.exact
    M, m, k, c, kt = 300.0, 40.0, 25000.0, 1500.0, 200000.0
    s = 2j * np.pi * f
    delta = (M * s**2 + c * s + k) * (m * s**2 + c * s + k + kt) - (c * s + k) ** 2
    h_zM = (c * s + k) * kt / delta
    h_zm = (M * s**2 + c * s + k) * kt / delta
    np.testing.assert_allclose(a["sprung_displacement"], h_zM, rtol=1e-12)
    np.testing.assert_allclose(a["tire_force"], kt * (1 - h_zm), rtol=1e-10)
    assert a.units["tire_force"] == "N/m"
    assert set(a.frf) == {
        "sprung_displacement", "unsprung_displacement", "sprung_acceleration",
        "unsprung_acceleration", "suspension_deflection", "tire_force",
    }


def test_analytic_of_a_file_matches_the_cli(tmp_path, frfsweep_cli):
    out = tmp_path / "an"
    subprocess.run(
        [str(frfsweep_cli), "analytic", str(ROOT / "sweeps" / "default.toml"), "--out", str(out),
         "--points", "50"],
        check=True, capture_output=True,
    )
    f = np.load(out / "frequency.npy")
    a = frfsweep.analytic(ROOT / "sweeps" / "default.toml", frequencies=f)
    assert not a.exact
    # The CLI writes gains (Rust's hypot) and unwrapped phases of the same complex numbers:
    # equal to rounding (NumPy's abs may differ from Rust's norm in the last bit).
    for r in a.frf:
        g = np.load(out / f"gain_{r}.npy")
        np.testing.assert_allclose(np.abs(a[r]), g, rtol=1e-15, atol=0, err_msg=r)
        p = np.load(out / f"phase_{r}.npy")
        np.testing.assert_allclose(np.unwrap(np.angle(a[r])), p, rtol=0, atol=1e-12, err_msg=r)
    with pytest.raises(frfsweep.FrfsweepError, match="vehicle.sprung_mass"):
        frfsweep.analytic({**LINEAR, "vehicle": {"sprung_mass": -1.0, "unsprung_mass": 40.0}})
