"""The reference workload of issue 7, shared by the peers (run by hand, not in CI).

Bilinear quarter car: M 300 kg, m 40 kg, k 25 kN/m, tire 200 kN/m unilateral (lift-off) with
static preload (M + m) g, no tire damping, bilinear damper c_low 2800 / c_high 1440 N s/m, knee
0.2 m/s. 32 amplitudes (1-50 mm, log) x 128 frequencies (0.5-30 Hz, log) = 4096 variants, RK4 at
dt = 1/4000 s, 100,000 steps; first harmonic of sprung displacement fitted (mean, cos, sin) over
the last 50,000 steps, sampled every DECIMATION steps (4, as `sweeps/bench-bilinear-map.toml`).
States are about static equilibrium, as in frfsweep.
"""
import numpy as np

M, m, G = 300.0, 40.0, 9.80665
K, KT = 25000.0, 200000.0
C_LOW, C_HIGH, KNEE = 2800.0, 1440.0, 0.2
W = (M + m) * G
DT = 0.00025
STEPS = 100_000
MEASURE_FROM = 50_000
DECIMATION = 4

AMPLITUDES = np.geomspace(0.001, 0.05, 32)
FREQUENCIES = np.geomspace(0.5, 30.0, 128)


def grid():
    """Amplitude and frequency of every variant (amplitude-major, as the sweep file)."""
    a, f = np.meshgrid(AMPLITUDES, FREQUENCIES, indexing="ij")
    return a.ravel().copy(), f.ravel().copy()


def gains(sums):
    """|Y1(z_M)| / A from the normal equations of [1, cos, sin] per variant.

    `sums` rows: n, Σc, Σs, Σcc, Σcs, Σss, Σy, Σyc, Σys, then the amplitude."""
    out = np.empty(sums.shape[0])
    for i, r in enumerate(sums):
        n, sc, ss, cc, cs, s2, y, yc, ys, a = r
        g = np.array([[n, sc, ss], [sc, cc, cs], [ss, cs, s2]])
        x = np.linalg.solve(g, np.array([y, yc, ys]))
        out[i] = np.hypot(x[1], x[2]) / a
    return out


def report(name, seconds, variants, steps, g):
    vs = variants * steps / seconds
    print(f"{name}: {variants} variants x {steps} steps in {seconds:.3f} s = {vs:.3e} variant-steps/s;"
          f" gain range {g.min():.4f} .. {g.max():.4f}")
    return vs
