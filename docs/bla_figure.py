"""Draws the BLA map of a multisine run with its nonlinear distortion level as a band.

    frfsweep run sweeps/multisine-bla-map.toml --out out/multisine-bla-map  (2.4 s on the 2-core VM)
    python3 docs/bla_figure.py out/multisine-bla-map docs/bla_map_sprung_acceleration.png sprung_acceleration
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

run, out, resp = sys.argv[1], sys.argv[2], sys.argv[3]
f = np.load(f"{run}/bla_frequency.npy")
g = np.load(f"{run}/bla_gain_{resp}.npy")
d = np.load(f"{run}/distortion_{resp}.npy")
a = np.load(f"{run}/axis_excitation_amplitude.npy")
fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
for i, amp in enumerate(a):
    (line,) = ax.loglog(f, g[i], label=f"{amp * 1e3:g} mm RMS")
    ax.fill_between(f, g[i] * (1 - d[i]), g[i] * (1 + d[i]), color=line.get_color(), alpha=0.2)
    bx.semilogy(f, np.maximum(d[i], 1e-6), color=line.get_color())
ax.set_ylabel(f"|BLA| {resp}")
ax.legend()
ax.grid(True, which="both", alpha=0.3)
bx.set_ylabel("distortion σ_s/|BLA| [1]")
bx.set_xlabel("frequency [Hz]")
bx.grid(True, which="both", alpha=0.3)
fig.suptitle("BLA of the paper's nonlinear car, band: ±1 distortion level (8 realizations)")
fig.tight_layout()
fig.savefig(out, dpi=110)
