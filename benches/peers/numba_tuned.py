"""Peer 2: a tuned numba kernel: variants in blocks of 16 lanes (inner loop over lanes, so LLVM
vectorises it), branch-free bilinear damper (clamp by min/max), the sine road's sin/cos by a
rotation recurrence re-anchored exactly every 256 steps, fastmath, prange over blocks.
`python numba_tuned.py [threads] [repeats]`."""
import sys
import time

import numba
import numpy as np

from common import (C_HIGH, C_LOW, DECIMATION, DT, K, KNEE, KT, M, MEASURE_FROM, STEPS, W, grid,
                    gains, m, report)

LANES = 16
ANCHOR = 256


@numba.njit(parallel=True, fastmath=True, cache=True)
def run(amp, freq, steps, measure_from, dec):
    n = amp.shape[0]
    nb = n // LANES
    out = np.zeros((n, 10))
    h, hh, h6 = DT, 0.5 * DT, DT / 6.0
    dcl = C_LOW - C_HIGH
    for b in numba.prange(nb):
        zs = np.zeros(LANES)
        vs = np.zeros(LANES)
        zu = np.zeros(LANES)
        vu = np.zeros(LANES)
        a = amp[b * LANES:(b + 1) * LANES].copy()
        w = 2.0 * np.pi * freq[b * LANES:(b + 1) * LANES]
        s = np.zeros(LANES)   # A sin(w t)
        c = np.zeros(LANES)   # A cos(w t)
        ch = np.cos(0.5 * w * DT)
        sh = np.sin(0.5 * w * DT)
        cf = np.cos(w * DT)
        sf = np.sin(w * DT)
        acc = np.zeros((9, LANES))
        for k in range(steps):
            if k % ANCHOR == 0:
                for j in range(LANES):
                    th = w[j] * (k * DT)
                    s[j] = a[j] * np.sin(th)
                    c[j] = a[j] * np.cos(th)
            for j in range(LANES):
                r0 = s[j]
                r1 = s[j] * ch[j] + c[j] * sh[j]
                s2 = s[j] * cf[j] + c[j] * sf[j]
                c2 = c[j] * cf[j] - s[j] * sf[j]
                s[j] = s2
                c[j] = c2
                z1, v1, z2, v2 = zs[j], vs[j], zu[j], vu[j]
                # stage 1
                x = z2 - z1; v = v2 - v1
                fd = C_HIGH * v + dcl * min(max(v, -KNEE), KNEE)
                f = K * x + fd
                ft = max(KT * (r0 - z2), -W)
                a1s = f / M; a1u = (ft - f) / m
                # stage 2
                y1 = z1 + hh * v1; u1 = v1 + hh * a1s; y2 = z2 + hh * v2; u2 = v2 + hh * a1u
                x = y2 - y1; v = u2 - u1
                fd = C_HIGH * v + dcl * min(max(v, -KNEE), KNEE)
                f = K * x + fd
                ft = max(KT * (r1 - y2), -W)
                a2s = f / M; a2u = (ft - f) / m
                b1, b2 = u1, u2
                # stage 3
                y1 = z1 + hh * b1; u1 = v1 + hh * a2s; y2 = z2 + hh * b2; u2 = v2 + hh * a2u
                x = y2 - y1; v = u2 - u1
                fd = C_HIGH * v + dcl * min(max(v, -KNEE), KNEE)
                f = K * x + fd
                ft = max(KT * (r1 - y2), -W)
                a3s = f / M; a3u = (ft - f) / m
                c1, c2_ = u1, u2
                # stage 4
                y1 = z1 + h * c1; u1 = v1 + h * a3s; y2 = z2 + h * c2_; u2 = v2 + h * a3u
                x = y2 - y1; v = u2 - u1
                fd = C_HIGH * v + dcl * min(max(v, -KNEE), KNEE)
                f = K * x + fd
                ft = max(KT * (s2 - y2), -W)
                a4s = f / M; a4u = (ft - f) / m
                zs[j] = z1 + h6 * (v1 + 2.0 * (b1 + c1) + u1)
                vs[j] = v1 + h6 * (a1s + 2.0 * (a2s + a3s) + a4s)
                zu[j] = z2 + h6 * (v2 + 2.0 * (b2 + c2_) + u2)
                vu[j] = v2 + h6 * (a1u + 2.0 * (a2u + a3u) + a4u)
            done = k + 1
            if done >= measure_from and done % dec == 0:
                for j in range(LANES):
                    cc = c[j] / a[j]
                    ss = s[j] / a[j]
                    y = zs[j]
                    acc[0, j] += 1.0
                    acc[1, j] += cc
                    acc[2, j] += ss
                    acc[3, j] += cc * cc
                    acc[4, j] += cc * ss
                    acc[5, j] += ss * ss
                    acc[6, j] += y
                    acc[7, j] += y * cc
                    acc[8, j] += y * ss
        for j in range(LANES):
            for q in range(9):
                out[b * LANES + j, q] = acc[q, j]
            out[b * LANES + j, 9] = a[j]
    return out


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    numba.set_num_threads(threads)
    amp, freq = grid()
    run(amp[:LANES], freq[:LANES], 300, 100, DECIMATION)  # compile
    best = None
    for _ in range(int(sys.argv[2]) if len(sys.argv) > 2 else 3):
        t0 = time.perf_counter()
        sums = run(amp, freq, STEPS, MEASURE_FROM, DECIMATION)
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    report(f"numba tuned ({threads} threads, best)", best, amp.size, STEPS, gains(sums))


if __name__ == "__main__":
    main()
