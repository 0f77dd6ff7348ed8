"""Peer 3: numpy, vectorised over all 4096 variants, a Python loop over the steps.
Runs `STEPS // SCALE` steps (same per-step work, the window scaled alike) and reports
variant-steps/s. `python numpy_vectorised.py [scale]` (default 20: 5,000 steps)."""
import sys
import time

import numpy as np

from common import (C_HIGH, C_LOW, DECIMATION, DT, K, KNEE, KT, M, MEASURE_FROM, STEPS, W, grid,
                    gains, m, report)


def run(amp, freq, steps, measure_from, dec):
    n = amp.size
    w = 2.0 * np.pi * freq
    zs = np.zeros(n); vs = np.zeros(n); zu = np.zeros(n); vu = np.zeros(n)
    acc = np.zeros((9, n))
    dcl = C_LOW - C_HIGH

    def deriv(z1, v1, z2, v2, zr):
        x = z2 - z1
        v = v2 - v1
        f = K * x + C_HIGH * v + dcl * np.clip(v, -KNEE, KNEE)
        ft = np.maximum(KT * (zr - z2), -W)
        return (f / M, (ft - f) / m)

    for k in range(steps):
        t = k * DT
        r0 = amp * np.sin(w * t)
        r1 = amp * np.sin(w * (t + 0.5 * DT))
        r2 = amp * np.sin(w * (t + DT))
        a1 = deriv(zs, vs, zu, vu, r0)
        b1, b2 = vs + 0.5 * DT * a1[0], vu + 0.5 * DT * a1[1]
        a2 = deriv(zs + 0.5 * DT * vs, b1, zu + 0.5 * DT * vu, b2, r1)
        c1, c2 = vs + 0.5 * DT * a2[0], vu + 0.5 * DT * a2[1]
        a3 = deriv(zs + 0.5 * DT * b1, c1, zu + 0.5 * DT * b2, c2, r1)
        d1, d2 = vs + DT * a3[0], vu + DT * a3[1]
        a4 = deriv(zs + DT * c1, d1, zu + DT * c2, d2, r2)
        zs = zs + DT / 6.0 * (vs + 2.0 * (b1 + c1) + d1)
        zu = zu + DT / 6.0 * (vu + 2.0 * (b2 + c2) + d2)
        vs = vs + DT / 6.0 * (a1[0] + 2.0 * (a2[0] + a3[0]) + a4[0])
        vu = vu + DT / 6.0 * (a1[1] + 2.0 * (a2[1] + a3[1]) + a4[1])
        done = k + 1
        if done >= measure_from and done % dec == 0:
            th = w * (done * DT)
            c, s = np.cos(th), np.sin(th)
            acc += np.stack([np.ones(n), c, s, c * c, c * s, s * s, zs, zs * c, zs * s])
    return np.column_stack([acc.T, amp])


def main():
    scale = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    amp, freq = grid()
    steps = STEPS // scale
    t0 = time.perf_counter()
    sums = run(amp, freq, steps, MEASURE_FROM // scale, DECIMATION)
    dt = time.perf_counter() - t0
    report(f"numpy vectorised (1 thread, {steps} steps)", dt, amp.size, steps, gains(sums))


if __name__ == "__main__":
    main()
