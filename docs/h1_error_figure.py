"""Draws a Welch H1 with its normalized random error (h1_random_error_*.npy) as a band.

    sed 's/time_scale = 1.0 /time_scale = 0.25/' sweeps/paper-nonlinear.toml > /tmp/pn.toml
    frfsweep run /tmp/pn.toml --out out/pn-quarter
    python3 docs/h1_error_figure.py out/pn-quarter docs/h1_error_band_sprung_acceleration.png sprung_acceleration
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

run, out, resp = sys.argv[1], sys.argv[2], sys.argv[3]
f = np.load(f"{run}/frf_frequency.npy")
g = np.load(f"{run}/h1_gain_{resp}.npy").reshape(-1, len(f))[0]
e = np.load(f"{run}/h1_random_error_{resp}.npy").reshape(-1, len(f))[0]
c = np.load(f"{run}/coherence_{resp}.npy").reshape(-1, len(f))[0]
fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
ax.loglog(f, g, label="H1")
ax.fill_between(f, g * (1 - 2 * e), g * (1 + 2 * e), alpha=0.3, label="±2 ε (random error)")
ax.set_ylabel(f"|H1| {resp}")
ax.legend()
ax.grid(True, which="both", alpha=0.3)
bx.semilogx(f, c, label="coherence γ²")
bx.semilogx(f, e, label="ε = sqrt(1-γ²)/(|γ| sqrt(2 n_d))")
bx.set_xlabel("frequency [Hz]")
bx.legend()
bx.grid(True, which="both", alpha=0.3)
fig.suptitle("Welch H1 of the nonlinear paper car (quarter-length paper chirp) with its error band")
fig.tight_layout()
fig.savefig(out, dpi=110)
