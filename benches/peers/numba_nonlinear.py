"""Peer 4: a tuned numba kernel of the full nonlinear model, as frfsweep runs it on
`sweeps/bench-nonlinear-map.toml`: table spring with bump stop, hard limit and rebound stop,
asymmetric table damper with hysteresis (first-order lag of the viscous force) and dry friction
`F_c tanh(v / v_eps)`, tire with damping and lift-off, about static equilibrium with gravity.
Same grid, steps and fit as `numba_tuned.py` (32 x 128 stepped sines, RK4 at 4 kHz, 100,000
steps, first harmonic of sprung displacement over the last 50,000, every 4th step).

Written as `numba_tuned.py` is: variants in blocks of 16 lanes with the inner loops over lanes
(LLVM vectorises them; here one loop per RK4 stage, as a whole nonlinear step in one loop body
spills registers), the sine road by a rotation recurrence re-anchored exactly every 256
steps, fastmath, prange over blocks, and everything in the step branch-free:

- the tables as hinge sums about the segment that holds the static point (the spring) or rest
  (the damper): `c + s_a x + sum ds_k max(x, x_k) + sum ds_k min(x, x_k)`, one min/max and one
  multiply-add per break point, no search; collinear points (the damper table's round
  velocities) give no hinge, so the damper (2300 / 3300 N s/m at rest, knees at +-0.2 m/s)
  and the spring are 3 hinges each;
- the stops as `max(., 0)` terms, the tire's lift-off as `max(F, -W)`;
- the friction's `tanh` without a libm call (numba has no vector `tanh`/`exp` without SVML, and
  one scalar call would keep the whole lane loop scalar): `tanh y = sign(y) (1 - e)/(1 + e)`,
  `e = exp(-2|y|)` with `|y|` clamped at 19.1 (where tanh is 1 in f64), `exp` by Cody-Waite
  reduction, a degree-11 polynomial (Estrin) and exponent scaling through bit casts.

The physics follows `src/model/` (spring.rs, damper.rs, tire.rs, table.rs, quarter_car.rs,
equilibrium.rs) and the reference step `src/engine/rk4.rs` / `src/engine/cpu.rs`: state
`[z_M, dz_M, z_m, dz_m, F_h]`, forces `F_s(z_m - z_M)` (about static), `F_d = F_h + F_c tanh`,
`dF_h/dt = (F_table(v) - F_h) / tau`, `dF_t = max(k_t (z_r - z_m) + c_t (dz_r - dz_m), -W)`.

`python numba_nonlinear.py [threads] [repeats] [--compare RUN_DIR]`: prints the kernel time
(best of repeats, after a JIT warm-up; cache=True) as the other peers do; with `--compare` it
also fits unsprung displacement and prints the relative differences of the gains (and the phase
differences) against a frfsweep run directory's `gain_*.npy` / `phase_*.npy`.
"""
import math
import sys
import time
from bisect import bisect_right

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from common import DECIMATION, DT, MEASURE_FROM, STEPS, grid, report

LANES = 16
ANCHOR = 256

# --- the corner of sweeps/bench-nonlinear-map.toml (SI units) ---------------------------------
M, m, G = 300.0, 40.0, 9.80665
SPRING_X = [0.0, 0.05, 0.10, 0.15, 0.20]            # compression from free length (m)
SPRING_F = [0.0, 1230.0, 2480.0, 3760.0, 5060.0]    # N
BUMP_GAP, BUMP_K, BUMP_K3 = 0.178, 30000.0, 2.0e7   # m, N/m, N/m^3
HARD_X, HARD_K = 0.228, 1.0e7                        # m, N/m
REB_X, REB_K = 0.038, 50000.0                        # m, N/m
COMP_V = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0]
COMP_F = [115.0, 230.0, 460.0, 578.0, 814.0, 1404.0]
REB_V = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0]
REB_F = [165.0, 330.0, 660.0, 830.0, 1170.0, 2020.0]
TAU = 0.004                                          # hysteresis time constant (s)
F_C, V_EPS = 40.0, 0.005                             # friction (N, m/s)
KT, CT = 200000.0, 50.0                              # tire (N/m, N s/m), lift-off on


# --- setup in Python, mirroring the Rust model ----------------------------------------------
def table_eval(xs, ys, x):
    """PiecewiseLinear::eval (table.rs): segment by partition_point, end slopes continued."""
    i = min(max(bisect_right(xs, x), 1), len(xs) - 1) - 1
    return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])


def spring_force(sp, x):
    """Spring::force (spring.rs): curve + bump stop + hard limit - rebound stop - offset."""
    xs, ys, gap, xh, xr, offset = sp
    f = table_eval(xs, ys, x)
    d = max(x - gap, 0.0)
    f = f + d * (BUMP_K + BUMP_K3 * d * d)
    f = f + HARD_K * max(x - xh, 0.0)
    f = f - REB_K * max(xr - x, 0.0)
    return f - offset


def solve_static(sp):
    """equilibrium.rs: F_s(x0) = M g by bracketing and bisection."""
    target = M * G
    f = lambda x: spring_force(sp, x) - target
    lo, hi = -1.0, 1.0
    while f(hi) < 0.0:
        hi *= 2.0
    while f(lo) > 0.0:
        lo *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0.0:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-15:
            break
    return 0.5 * (lo + hi)


def hinges(x, y):
    """Hinges::table (src/engine/block/params.rs): anchor slope, constant, right and left hinges
    `(x_k, ds_k)` about the segment that holds 0; collinear points (16 ulp) give none."""
    n = len(x)
    s = [(y[j + 1] - y[j]) / (x[j + 1] - x[j]) for j in range(n - 1)]
    a = min(max(bisect_right(x, 0.0), 1), n - 1) - 1
    eps = np.finfo(float).eps
    col = lambda d, k: abs(d) <= 16.0 * eps * max(abs(s[k]), abs(s[k - 1]))
    c = y[a] - s[a] * x[a]
    right, left = [], []
    for k in range(a + 1, n - 1):
        d = s[k] - s[k - 1]
        if not col(d, k):
            right.append((x[k], d))
            c -= d * x[k]
    for k in range(1, a + 1):
        d = s[k - 1] - s[k]
        if not col(d, k):
            left.append((x[k], d))
            c -= d * x[k]
    return s[a], c, right, left


def system():
    """QuarterCar::system (quarter_car.rs): the corner about static equilibrium, as the kernel's
    parameter tuple."""
    free = (SPRING_X, SPRING_F, BUMP_GAP, HARD_X, REB_X, 0.0)
    x0 = solve_static(free)
    # Spring::about(x0): the table and the stops shifted, offset = the shifted force at 0
    f0 = table_eval(SPRING_X, SPRING_F, x0)
    xs = [v - x0 for v in SPRING_X]
    ys = [v - f0 for v in SPRING_F]
    shifted = (xs, ys, BUMP_GAP - x0, HARD_X - x0, REB_X - x0, 0.0)
    offset = spring_force(shifted, 0.0)
    ss, sc, sr, sl = hinges(xs, ys)
    # damper.rs signed_table: rebound (negative) through the origin to compression
    dv = [-v for v in REB_V[::-1]] + [0.0] + COMP_V
    df = [-f for f in REB_F[::-1]] + [0.0] + COMP_F
    ds, dc, dr, dl = hinges(dv, df)
    if (len(sr), len(sl), len(dr), len(dl)) != (1, 2, 1, 2):
        raise SystemExit(f"kernel is written for spring hinges 1+2, damper 1+2; got "
                         f"{len(sr)}+{len(sl)}, {len(dr)}+{len(dl)}")
    w = (M + m) * G
    p = (1.0 / M, 1.0 / m, -w, KT, CT,
         ss, sc - offset, sr[0][0], sr[0][1], sl[0][0], sl[0][1], sl[1][0], sl[1][1],
         BUMP_GAP - x0, BUMP_K, BUMP_K3, HARD_X - x0, HARD_K, REB_X - x0, REB_K,
         ds, dc, dr[0][0], dr[0][1], dl[0][0], dl[0][1], dl[1][0], dl[1][1],
         F_C, 1.0 / V_EPS, 1.0 / TAU)
    return tuple(float(v) for v in p), x0


# indices into the parameter tuple (compile-time constants in the kernel)
(P_IM, P_IMU, P_FLOOR, P_KT, P_CT,
 P_SS, P_SC, P_SR0X, P_SR0D, P_SL0X, P_SL0D, P_SL1X, P_SL1D,
 P_GAP, P_KB, P_KB3, P_XH, P_KH, P_XR, P_KR,
 P_DS, P_DC, P_DR0X, P_DR0D, P_DL0X, P_DL0D, P_DL1X, P_DL1D,
 P_FC, P_IVE, P_ITAU) = range(31)

# exp on |r| <= ln2/2: 1 + r + r^2 q(r), q of degree 9 fitted at Chebyshev nodes (the
# coefficients of frfsweep's EXP_POLY, src/engine/block/lanes.rs; 1.7e-17 relative)
E11, E10, E9, E8, E7, E6, E5, E4, E3, E2 = (
    2.5100375832561234e-08, 2.7620075879983367e-07, 2.7557268480310024e-06,
    2.4801521322368692e-05, 0.00019841269863040545, 0.0013888888917196719,
    0.008333333333330065, 0.041666666666624164, 0.16666666666666669, 0.5000000000000001)
LOG2E = 1.4426950408889634
LN2_HI, LN2_LO = 6.931471803691238e-1, 1.9082149292705877e-10   # fdlibm's split of ln 2
TANH_CLAMP = 19.1           # tanh(19.1) = 1 - 5.1e-17: 1 in f64
ROUND_MAGIC = 6755399441055744.0   # 1.5 2^52: an integer k (|k| < 2^51) added has bits k + those
MAGIC_BITS = 0x4338000000000000    # the bits of 1.5 2^52


@intrinsic
def _bits(typingctx, x):
    """float64 -> its int64 bit pattern (a free register bitcast; vectorises)."""
    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.IntType(64))
    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, x):
    """int64 bit pattern -> float64."""
    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.DoubleType())
    return types.float64(types.int64), codegen


@numba.njit(fastmath=True, inline="always")
def tanh_fast(y):
    """tanh y, branch-free (absolute error a few 1e-16)."""
    a = min(abs(y), TANH_CLAMP)
    z = -2.0 * a
    kf = np.floor(z * LOG2E + 0.5)
    r = (z - kf * LN2_HI) - kf * LN2_LO
    r2 = r * r
    r4 = r2 * r2
    # q(r) by Estrin
    q = ((E2 + E3 * r) + (E4 + E5 * r) * r2) + ((E6 + E7 * r) + (E8 + E9 * r) * r2) * r4 \
        + (E10 + E11 * r) * (r4 * r4)
    p = 1.0 + r + r2 * q
    # p 2^k: k (integer-valued, -55..0) added to the exponent bits
    k = _bits(kf + ROUND_MAGIC) - MAGIC_BITS
    e = _from_bits(_bits(p) + (k << 52))
    return math.copysign((1.0 - e) / (1.0 + e), y)


@numba.njit(fastmath=True, inline="always")
def deriv(P, zs, vs, zu, vu, fh, zr, vr):
    """System::derivative (quarter_car.rs): sprung and unsprung accelerations and dF_h/dt."""
    x = zu - zs          # spring compression change from static (m)
    v = vu - vs          # compression velocity (m/s)
    # spring about static: table hinges + bump stop + hard limit - rebound stop (offset in c)
    fs = P[P_SC] + P[P_SS] * x + P[P_SR0D] * max(x, P[P_SR0X]) \
        + P[P_SL0D] * min(x, P[P_SL0X]) + P[P_SL1D] * min(x, P[P_SL1X])
    d = max(x - P[P_GAP], 0.0)
    fs += d * (P[P_KB] + P[P_KB3] * d * d)
    fs += P[P_KH] * max(x - P[P_XH], 0.0)
    fs -= P[P_KR] * max(P[P_XR] - x, 0.0)
    # damper: lagged viscous force + friction; the lag is driven by the table force
    fd = fh + P[P_FC] * tanh_fast(v * P[P_IVE])
    ftab = P[P_DC] + P[P_DS] * v + P[P_DR0D] * max(v, P[P_DR0X]) \
        + P[P_DL0D] * min(v, P[P_DL0X]) + P[P_DL1D] * min(v, P[P_DL1X])
    # tire: dynamic contact force, never below -W (lift-off)
    ft = max(P[P_KT] * (zr - zu) + P[P_CT] * (vr - vu), P[P_FLOOR])
    return (fs + fd) * P[P_IM], (ft - fs - fd) * P[P_IMU], (ftab - fh) * P[P_ITAU]


@numba.njit(parallel=True, fastmath=True, cache=True)
def run(amp, freq, steps, measure_from, dec, P, two):
    n = amp.shape[0]
    nb = n // LANES
    out = np.zeros((n, 13))
    h, hh, h6 = DT, 0.5 * DT, DT / 6.0
    for b in numba.prange(nb):
        zs = np.zeros(LANES)
        vs = np.zeros(LANES)
        zu = np.zeros(LANES)
        vu = np.zeros(LANES)
        fh = np.zeros(LANES)
        a = amp[b * LANES:(b + 1) * LANES].copy()
        f = freq[b * LANES:(b + 1) * LANES].copy()
        w = 2.0 * np.pi * f
        s = np.zeros(LANES)   # A sin(w t)
        c = np.zeros(LANES)   # A cos(w t)
        ch = np.cos(0.5 * w * DT)
        sh = np.sin(0.5 * w * DT)
        cf = np.cos(w * DT)
        sf = np.sin(w * DT)
        acc = np.zeros((12, LANES))
        rm = np.zeros(LANES)       # road displacement at t + h/2
        qm = np.zeros(LANES)       # road velocity at t + h/2
        ks = np.zeros((3, LANES))  # sprung accelerations of stages 1-3
        ku = np.zeros((3, LANES))  # unsprung accelerations
        kh = np.zeros((3, LANES))  # dF_h/dt
        for k in range(steps):
            if k % ANCHOR == 0:
                for j in range(LANES):
                    # the reference's angle: 2 pi frac(f t)
                    cyc = f[j] * (k * DT)
                    th = 2.0 * np.pi * (cyc - np.floor(cyc))
                    s[j] = a[j] * np.sin(th)
                    c[j] = a[j] * np.cos(th)
            # one lane loop per RK4 stage (a whole nonlinear step in one loop spills registers:
            # 17 -> 14 ns per variant-step here); k1..k3 wait in per-block rows (L1)
            for j in range(LANES):
                # road at t (displacement A sin, velocity A w cos), t + h/2 and t + h by rotation
                r0 = s[j]
                q0 = w[j] * c[j]
                rm[j] = s[j] * ch[j] + c[j] * sh[j]
                qm[j] = w[j] * (c[j] * ch[j] - s[j] * sh[j])
                s2 = s[j] * cf[j] + c[j] * sf[j]
                c2 = c[j] * cf[j] - s[j] * sf[j]
                s[j] = s2
                c[j] = c2
                # stage 1 at the state
                a1s, a1u, d1 = deriv(P, zs[j], vs[j], zu[j], vu[j], fh[j], r0, q0)
                ks[0, j] = a1s
                ku[0, j] = a1u
                kh[0, j] = d1
            for j in range(LANES):
                # stage 2 at s + h/2 k1
                a2s, a2u, d2 = deriv(P, zs[j] + hh * vs[j], vs[j] + hh * ks[0, j],
                                     zu[j] + hh * vu[j], vu[j] + hh * ku[0, j],
                                     fh[j] + hh * kh[0, j], rm[j], qm[j])
                ks[1, j] = a2s
                ku[1, j] = a2u
                kh[1, j] = d2
            for j in range(LANES):
                # stage 3 at s + h/2 k2 (k2's position rates are stage 2's velocities)
                a3s, a3u, d3 = deriv(P, zs[j] + hh * (vs[j] + hh * ks[0, j]), vs[j] + hh * ks[1, j],
                                     zu[j] + hh * (vu[j] + hh * ku[0, j]), vu[j] + hh * ku[1, j],
                                     fh[j] + hh * kh[1, j], rm[j], qm[j])
                ks[2, j] = a3s
                ku[2, j] = a3u
                kh[2, j] = d3
            for j in range(LANES):
                z1, v1, z2, v2, f1 = zs[j], vs[j], zu[j], vu[j], fh[j]
                b1 = v1 + hh * ks[0, j]    # stage velocities: k2, k3, k4 of the positions
                b2 = v2 + hh * ku[0, j]
                c1 = v1 + hh * ks[1, j]
                c2_ = v2 + hh * ku[1, j]
                u1 = v1 + h * ks[2, j]
                u2 = v2 + h * ku[2, j]
                # stage 4 at s + h k3, road at t + h
                a4s, a4u, d4 = deriv(P, z1 + h * c1, u1, z2 + h * c2_, u2, f1 + h * kh[2, j],
                                     s[j], w[j] * c[j])
                zs[j] = z1 + h6 * (v1 + 2.0 * (b1 + c1) + u1)
                vs[j] = v1 + h6 * (ks[0, j] + 2.0 * (ks[1, j] + ks[2, j]) + a4s)
                zu[j] = z2 + h6 * (v2 + 2.0 * (b2 + c2_) + u2)
                vu[j] = v2 + h6 * (ku[0, j] + 2.0 * (ku[1, j] + ku[2, j]) + a4u)
                fh[j] = f1 + h6 * (kh[0, j] + 2.0 * (kh[1, j] + kh[2, j]) + d4)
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
                if two:
                    for j in range(LANES):
                        cc = c[j] / a[j]
                        ss = s[j] / a[j]
                        y = zu[j]
                        acc[9, j] += y
                        acc[10, j] += y * cc
                        acc[11, j] += y * ss
        for j in range(LANES):
            for q in range(12):
                out[b * LANES + j, q] = acc[q, j]
    return out


def fit(sums, amp, col):
    """Gain |Y1| / A and phase arg(Y1 / A) (rad) from the normal equations of [1, cos, sin];
    `col` is the first of the three projection columns (6: sprung, 9: unsprung displacement).
    Y1 = b + i a (a the cos, b the sin coefficient), as src/observe/harmonic.rs."""
    n, sc, ss, cc, cs, s2 = (sums[:, q] for q in range(6))
    g = np.stack([np.stack([n, sc, ss], -1), np.stack([sc, cc, cs], -1),
                  np.stack([ss, cs, s2], -1)], -2)
    x = np.linalg.solve(g, sums[:, col:col + 3, None])[:, :, 0]
    return np.hypot(x[:, 1], x[:, 2]) / amp, np.arctan2(x[:, 1], x[:, 2])


def compare(ref_dir, sums, amp, freq):
    import os
    shape = (32, 128)
    for name, col in (("sprung_displacement", 6), ("unsprung_displacement", 9)):
        path = os.path.join(ref_dir, f"gain_{name}.npy")
        if not os.path.exists(path):
            continue
        gain, phase = fit(sums, amp, col)
        gain, phase = gain.reshape(shape), phase.reshape(shape)
        ref = np.load(path)
        rel = np.abs(gain / ref - 1.0)
        i = np.unravel_index(np.argmax(rel), shape)
        print(f"{name}: gain rel. diff worst {rel.max():.3e} at A = {amp.reshape(shape)[i]:.4g} m,"
              f" f = {freq.reshape(shape)[i]:.4g} Hz (gain {ref[i]:.4g}); median {np.median(rel):.3e};"
              f" 99th pct {np.quantile(rel, 0.99):.3e}; cells > 1e-6: {(rel > 1e-6).sum()}")
        ppath = os.path.join(ref_dir, f"phase_{name}.npy")
        if os.path.exists(ppath):
            dp = np.abs(np.angle(np.exp(1j * (phase - np.load(ppath)))))
            print(f"{name}: phase abs. diff worst {dp.max():.3e} rad, median {np.median(dp):.3e} rad")
        for extra in ("lift_off_fraction", "bump_stop_fraction"):
            p = os.path.join(ref_dir, f"{extra}.npy")
            if os.path.exists(p):
                e = np.load(p)
                print(f"  {extra}: {e[i]:.3f} at the worst cell; median rel. diff where it is"
                      f" > 0: {np.median(rel[e > 0]) if (e > 0).any() else float('nan'):.3e}"
                      f" ({(e > 0).sum()} cells), where 0: {np.median(rel[e == 0]):.3e}")


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    ref_dir = sys.argv[sys.argv.index("--compare") + 1] if "--compare" in sys.argv else None
    if ref_dir in args:
        args.remove(ref_dir)
    threads = int(args[0]) if len(args) > 0 else 2
    repeats = int(args[1]) if len(args) > 1 else 3
    numba.set_num_threads(threads)
    P, _ = system()
    amp, freq = grid()
    run(amp[:LANES], freq[:LANES], 300, 100, DECIMATION, P, False)  # compile (or load cache)
    best = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        sums = run(amp, freq, STEPS, MEASURE_FROM, DECIMATION, P, ref_dir is not None)
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    gain, _ = fit(sums, amp, 6)
    report(f"numba nonlinear ({threads} threads, best)", best, amp.size, STEPS, gain)
    if ref_dir is not None:
        compare(ref_dir, sums, amp, freq)


if __name__ == "__main__":
    main()
