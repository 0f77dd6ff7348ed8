"""Peer 1: a straightforward numba version (one variant at a time, prange over variants,
branches in the damper, libm sin/cos at every RK4 stage). `python numba_plain.py [threads]`."""
import sys
import time

import numba
import numpy as np

from common import (C_HIGH, C_LOW, DECIMATION, DT, K, KNEE, KT, M, MEASURE_FROM, STEPS, W, grid,
                    gains, m, report)


@numba.njit(cache=True)
def deriv(zs, vs, zu, vu, zr):
    x = zu - zs
    v = vu - vs
    fs = K * x
    if abs(v) <= KNEE:
        fd = C_LOW * v
    else:
        fd = C_LOW * KNEE * np.sign(v) + C_HIGH * (v - KNEE * np.sign(v))
    ft = KT * (zr - zu)
    if ft < -W:
        ft = -W
    return vs, (fs + fd) / M, vu, (ft - fs - fd) / m


@numba.njit(parallel=True, cache=True)
def run(amp, freq, steps, measure_from, dec):
    n = amp.shape[0]
    out = np.zeros((n, 10))
    for i in numba.prange(n):
        a = amp[i]
        w = 2.0 * np.pi * freq[i]
        zs = vs = zu = vu = 0.0
        acc = np.zeros(9)
        for k in range(steps):
            t = k * DT
            r0 = a * np.sin(w * t)
            r1 = a * np.sin(w * (t + 0.5 * DT))
            r2 = a * np.sin(w * (t + DT))
            k1 = deriv(zs, vs, zu, vu, r0)
            k2 = deriv(zs + 0.5 * DT * k1[0], vs + 0.5 * DT * k1[1], zu + 0.5 * DT * k1[2],
                       vu + 0.5 * DT * k1[3], r1)
            k3 = deriv(zs + 0.5 * DT * k2[0], vs + 0.5 * DT * k2[1], zu + 0.5 * DT * k2[2],
                       vu + 0.5 * DT * k2[3], r1)
            k4 = deriv(zs + DT * k3[0], vs + DT * k3[1], zu + DT * k3[2], vu + DT * k3[3], r2)
            zs += DT / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
            vs += DT / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
            zu += DT / 6.0 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2])
            vu += DT / 6.0 * (k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3])
            done = k + 1
            if done >= measure_from and done % dec == 0:
                th = w * done * DT
                c, s = np.cos(th), np.sin(th)
                acc[0] += 1.0
                acc[1] += c
                acc[2] += s
                acc[3] += c * c
                acc[4] += c * s
                acc[5] += s * s
                acc[6] += zs
                acc[7] += zs * c
                acc[8] += zs * s
        out[i, :9] = acc
        out[i, 9] = a
    return out


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    numba.set_num_threads(threads)
    amp, freq = grid()
    run(amp[:2], freq[:2], 100, 50, DECIMATION)  # compile
    best = None
    for _ in range(int(sys.argv[2]) if len(sys.argv) > 2 else 1):
        t0 = time.perf_counter()
        sums = run(amp, freq, STEPS, MEASURE_FROM, DECIMATION)
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    report(f"numba plain ({threads} threads, best)", best, amp.size, STEPS, gains(sums))


if __name__ == "__main__":
    main()
