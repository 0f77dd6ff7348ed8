#!/usr/bin/env python3
"""A hand-written CUDA kernel of the bilinear quarter car, the near-limit peer of frfsweep's GPU
engine (issue 15, item 8). Run through CuPy (`cupy.RawKernel`); without CuPy it prints
`SKIP: cupy not importable` and exits 0.

    python3 benches/cuda_bilinear.py --run RUN_DIR [--grids 32x128,128x512,...] [--json OUT]

The model is the one of `sweeps/bench-bilinear-map.toml`, read from the run directory's
`manifest.json` (its resolved spec) so that the kernel integrates exactly the car, road, time
step and windows frfsweep integrated, and refused when the spec is anything but that model:

    M z''_M = k (z_m - z_M) + F_d
    m z''_m = max(k_t (z_r - z_m) + c_t (z_r' - z_m'), -(M + m) g) - k (z_m - z_M) - F_d
    F_d = c_high v + (c_low - c_high) clamp(v, -v_knee, v_knee),   v = z_m' - z_M'
    z_r = A sin(2 pi f t),  z_r' = 2 pi f A cos(2 pi f t)

(positions about static equilibrium, as in src/model/quarter_car.rs), classical RK4 in f32, one
thread per variant, the road at t, t + h/2, t + h. The sine's phase is an exact 64-bit integer
count of cycles (2^-64 cycle units per half step, wrapping once per cycle), so the angle is
as exact at t = 25 s as at t = 0; sin/cos by the `__sincosf` intrinsic on [-pi, pi).
Every `decimation`-th step from the end of the settling window on, the sprung displacement
and the road are fitted by least squares to [1, cos, sin] (sums in f64, as frfsweep's
observers), and the peak |z_M| is kept. The host solves the 3x3 normal equations per variant:
gain = |Y1(z_M)| / |Y1(z_r)|, phase = arg(Y1(z_M) / Y1(z_r)), as frfsweep's
`gain_sprung_displacement.npy` and `phase_sprung_displacement.npy`.

Check: the grid of RUN_DIR (its axis values, exactly) is integrated and compared with that run's
gain, phase and peak arrays (run it on the CPU f64 engine's directory: the reference). It fails
(exit 1) unless the median relative difference of gain and peak is <= 1e-4 (the GPU parity bar)
and their 99th percentile <= 1e-3, and the phase's 99th-percentile difference <= 1e-3 rad: a
wrong sign, constant or window moves the median by orders of magnitude more.

Timing: for each grid AxF of --grids (amplitude steps x frequency steps over the spec's axis
ranges, log-spaced as frfsweep's log_range), one untimed launch (the first also compiles), then
`--repeats` launches timed by CUDA events: kernel-only variant-steps/s (no host transfers).
Grids whose predicted time exceeds what is left of --budget seconds are skipped.

`--emulate-cpu` compiles the same kernel source as C++ with the system compiler (`cc`/`g++`,
the CUDA built-ins defined as plain C) and runs the check on the CPU, one "thread" after another:
how the kernel was checked on a machine without a GPU. It needs numpy, not CuPy.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from fractions import Fraction

KERNEL = r"""
extern "C" __global__ void bilinear_rk4(
    const int n,                         // variants
    const float* __restrict__ amp,       // A (m)
    const float* __restrict__ vamp,      // 2 pi f A (m/s)
    const unsigned long long* __restrict__ inc,  // frac(f h / 2) in units of 2^-64 cycle
    const int* __restrict__ steps,       // RK4 steps of the variant
    const int* __restrict__ first,       // first observed step (a multiple of dec)
    const int dec,                       // steps per output sample
    const float h,                       // time step (s)
    const float inv_M, const float inv_m,   // 1/kg
    const float k,                       // spring rate (N/m)
    const float c_low, const float c_high, const float v_knee,
    const float k_t, const float c_t,    // tire (N/m, N s/m)
    const float W,                       // static wheel load (M + m) g (N)
    double* __restrict__ acc,            // 12 sums per variant (below)
    float* __restrict__ peak)            // max |z_M| over the observed samples
{
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= n) return;
    const float A = amp[i], V = vamp[i];
    const unsigned long long d = inc[i];
    const int ns = steps[i], n0 = first[i];
    const float hh = 0.5f * h, h6 = h / 6.0f;
    // 2 pi / 2^32: the top 32 bits of the phase, read as a signed integer, give [-pi, pi).
    const float TO_RAD = 1.4629180792671596e-09f;
    unsigned long long ph = 0ull;
    float zs = 0.0f, vs = 0.0f, zu = 0.0f, vu = 0.0f;
    float r0z = 0.0f, r0v = V;           // road at t = 0: sin 0, cos 0
    float c_end = 1.0f, s_end = 0.0f;
    double g0 = 0.0, gc = 0.0, gs = 0.0, gcc = 0.0, gcs = 0.0, gss = 0.0;
    double r1 = 0.0, rc = 0.0, rs = 0.0, y1 = 0.0, yc = 0.0, ys = 0.0;
    float pk = 0.0f;

#define OBSERVE(C, S, ZR, Y)                                              \
    {                                                                     \
        const double c_ = (double)(C), s_ = (double)(S);                  \
        const double r_ = (double)(ZR), y_ = (double)(Y);                 \
        g0 += 1.0; gc += c_; gs += s_;                                    \
        gcc += c_ * c_; gcs += c_ * s_; gss += s_ * s_;                   \
        r1 += r_; rc += c_ * r_; rs += s_ * r_;                           \
        y1 += y_; yc += c_ * y_; ys += s_ * y_;                           \
        pk = fmaxf(pk, fabsf(Y));                                         \
    }
    // derivative at (z_M, v_M, z_m, v_m) with road (rz, rv): accelerations (aM, am)
#define ACCEL(ZS, VS, ZU, VU, RZ, RV, AM, AU)                             \
    {                                                                     \
        const float defl_ = (ZU) - (ZS), vc_ = (VU) - (VS);               \
        const float fs_ = k * defl_;                                      \
        const float fd_ = c_high * vc_                                    \
                        + (c_low - c_high) * fminf(fmaxf(vc_, -v_knee), v_knee); \
        const float ft_ = fmaxf(k_t * ((RZ) - (ZU)) + c_t * ((RV) - (VU)), -W); \
        AM = (fs_ + fd_) * inv_M;                                         \
        AU = (ft_ - fs_ - fd_) * inv_m;                                   \
    }

    int next = n0;                       // the next observed step
    if (n0 == 0) { OBSERVE(c_end, s_end, r0z, zs); next = dec; }
    for (int s = 1; s <= ns; ++s) {
        float sm, cm, se, ce;
        ph += d;
        __sincosf((float)(int)(unsigned int)(ph >> 32) * TO_RAD, &sm, &cm);
        ph += d;
        __sincosf((float)(int)(unsigned int)(ph >> 32) * TO_RAD, &se, &ce);
        const float rmz = A * sm, rmv = V * cm, rez = A * se, rev = V * ce;
        float a1, b1, a2, b2, a3, b3, a4, b4;
        ACCEL(zs, vs, zu, vu, r0z, r0v, a1, b1);
        const float zs2 = zs + hh * vs, vs2 = vs + hh * a1, zu2 = zu + hh * vu, vu2 = vu + hh * b1;
        ACCEL(zs2, vs2, zu2, vu2, rmz, rmv, a2, b2);
        const float zs3 = zs + hh * vs2, vs3 = vs + hh * a2, zu3 = zu + hh * vu2, vu3 = vu + hh * b2;
        ACCEL(zs3, vs3, zu3, vu3, rmz, rmv, a3, b3);
        const float zs4 = zs + h * vs3, vs4 = vs + h * a3, zu4 = zu + h * vu3, vu4 = vu + h * b3;
        ACCEL(zs4, vs4, zu4, vu4, rez, rev, a4, b4);
        zs = zs + h6 * (vs + 2.0f * (vs2 + vs3) + vs4);
        vs = vs + h6 * (a1 + 2.0f * (a2 + a3) + a4);
        zu = zu + h6 * (vu + 2.0f * (vu2 + vu3) + vu4);
        vu = vu + h6 * (b1 + 2.0f * (b2 + b3) + b4);
        r0z = rez; r0v = rev;
        if (s == next) { OBSERVE(ce, se, rez, zs); next += dec; }
    }
    double* o = acc + 12 * (long long)i;
    o[0] = g0; o[1] = gc; o[2] = gs; o[3] = gcc; o[4] = gcs; o[5] = gss;
    o[6] = r1; o[7] = rc; o[8] = rs; o[9] = y1; o[10] = yc; o[11] = ys;
    peak[i] = pk;
#undef OBSERVE
#undef ACCEL
}
"""

# The CUDA built-ins as plain C++, for --emulate-cpu: one "thread" per call.
CPU_PRELUDE = r"""
#include <math.h>
#define __global__
#define __restrict__
struct Idx { unsigned int x; };
static Idx blockIdx, blockDim, threadIdx;
static inline void emu_sincosf(float x, float* s, float* c) { *s = sinf(x); *c = cosf(x); }
#define __sincosf emu_sincosf
"""
CPU_DRIVER = r"""
extern "C" void run_all(int n, const float* amp, const float* vamp,
    const unsigned long long* inc, const int* steps, const int* first, int dec, float h,
    float inv_M, float inv_m, float k, float c_low, float c_high, float v_knee, float k_t,
    float c_t, float W, double* acc, float* peak) {
    blockDim.x = 1; threadIdx.x = 0;
    for (int i = 0; i < n; ++i) {
        blockIdx.x = (unsigned int)i;
        bilinear_rk4(n, amp, vamp, inc, steps, first, dec, h, inv_M, inv_m, k, c_low, c_high,
                     v_knee, k_t, c_t, W, acc, peak);
    }
}
"""


def fail(msg):
    print(f"cuda_bilinear: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def load_model(run_dir):
    """The bilinear model of a frfsweep run directory's resolved spec, or an error."""
    with open(os.path.join(run_dir, "manifest.json")) as fh:
        m = json.load(fh)
    s = m["spec"]
    v, sp, d, t, e, it = (s[k] for k in ("vehicle", "spring", "damper", "tire", "excitation", "integration"))
    problems = []
    if sp["kind"] != "linear" or any(sp.get(x) for x in ("bump_stop", "hard_limit", "rebound_stop")):
        problems.append("spring is not a linear spring without stops")
    if d["kind"] != "bilinear" or d.get("hysteresis") or d.get("friction"):
        problems.append("damper is not bilinear without hysteresis and friction")
    if e["kind"] not in ("stepped-sine", "sine") or e.get("harmonics") != 1:
        problems.append("excitation is not a stepped sine fitted with 1 harmonic")
    if not t.get("lift_off", True):
        problems.append("tire without lift-off")
    axes = [a["parameter"] for a in m["axes"]]
    if axes != ["excitation.amplitude", "excitation.frequency"]:
        problems.append(f"axes {axes}, not [excitation.amplitude, excitation.frequency]")
    def opt(d, key, default):
        x = d.get(key)
        return default if x is None else x

    if opt(sp, "scale", 1.0) != 1.0 or opt(d, "scale", 1.0) != 1.0:
        problems.append("spring or damper scale is not 1")
    if problems:
        fail(f"{run_dir}: not the bilinear bench model: " + "; ".join(problems))
    g = opt(v, "gravity", 9.80665)
    dt = it["dt"]
    rate = it.get("output_rate") or 1.0 / dt
    dec = round(1.0 / (dt * rate))
    return {
        "M": v["sprung_mass"], "m": v["unsprung_mass"], "g": g,
        "k": sp["rate"], "c_low": d["c_low"], "c_high": d["c_high"],
        "v_knee": opt(d, "knee_velocity", 0.2),
        "k_t": t["stiffness"], "c_t": opt(t, "damping", 0.0),
        "dt": dt, "dec": dec,
        "settle_cycles": opt(e, "settle_cycles", 20.0), "settle_time": opt(e, "settle_time", 0.0),
        "measure_cycles": opt(e, "measure_cycles", 10.0), "measure_time": opt(e, "measure_time", 0.0),
        "axes": m["axes"], "spec_axes": s["axis"], "manifest": m,
    }


def variants(model, np, amps, freqs):
    """Per-variant kernel inputs for the grid amps x freqs (C order, frequency fastest)."""
    dt, dec = model["dt"], model["dec"]
    F = np.asarray(freqs, dtype=np.float64)
    settle = np.maximum(model["settle_cycles"] / F, model["settle_time"])
    measure = np.maximum(model["measure_cycles"] / F, model["measure_time"])
    steps = np.rint((settle + measure) / dt).astype(np.int64)
    # frfsweep observes step s (and t = 0 as s = 0) when s dt >= settle - 1e-12 and s % dec == 0
    # (src/engine/cpu.rs): the smallest such s, by the same f64 comparison.
    thr = settle - 1e-12
    s0 = np.maximum(np.floor(thr / dt).astype(np.int64) - 1, 0)
    for _ in range(3):
        s0 = np.where(s0 * dt >= thr, s0, s0 + 1)
    first = ((s0 + dec - 1) // dec) * dec
    if steps.max() >= 2**31 - dec:
        fail("more than 2^31 steps per variant")
    # Cycles per half step, exactly, in 2^-64 units (wrapping: only the fraction matters).
    half = Fraction(dt) / 2
    inc = np.array([int(round(Fraction(float(f)) * half * 2**64)) % 2**64 for f in F], dtype=np.uint64)
    na, nf = len(amps), len(F)
    A = np.repeat(np.asarray(amps, dtype=np.float64), nf)
    tile = lambda x: np.tile(x, na)
    return {
        "amp": A.astype(np.float32),
        "vamp": (2.0 * math.pi * tile(F) * A).astype(np.float32),
        "inc": tile(inc),
        "steps": tile(steps).astype(np.int32),
        "first": tile(first).astype(np.int32),
        "n": A.size,
        "variant_steps": int(steps.sum()) * na,
    }


def scalars(model, np):
    f = np.float32
    W = (model["M"] + model["m"]) * model["g"]
    return (np.int32(model["dec"]), f(model["dt"]), f(1.0 / model["M"]), f(1.0 / model["m"]),
            f(model["k"]), f(model["c_low"]), f(model["c_high"]), f(model["v_knee"]),
            f(model["k_t"]), f(model["c_t"]), f(W))


def fit(np, acc, peak):
    """Gain, phase and peak of z_M from the kernel's sums (12 per variant)."""
    a = acc.reshape(-1, 12)
    G = np.empty((a.shape[0], 3, 3))
    G[:, 0, 0], G[:, 0, 1], G[:, 0, 2] = a[:, 0], a[:, 1], a[:, 2]
    G[:, 1, 1], G[:, 1, 2], G[:, 2, 2] = a[:, 3], a[:, 4], a[:, 5]
    G[:, 1, 0], G[:, 2, 0], G[:, 2, 1] = a[:, 1], a[:, 2], a[:, 4]
    P = np.stack([a[:, 6:9], a[:, 9:12]], axis=2)  # [n, basis, channel (road, z_M)]
    X = np.linalg.solve(G, P)
    Y = X[:, 2, :] + 1j * X[:, 1, :]  # Y1 = b1 + i a1, as src/observe/harmonic.rs
    H = Y[:, 1] / Y[:, 0]
    return np.abs(H), np.angle(H), peak.astype(np.float64)


def compare(np, run_dir, gain, phase, peak):
    ref = {q: np.load(os.path.join(run_dir, f"{q}_sprung_displacement.npy")).ravel()
           for q in ("gain", "phase", "peak")}
    out, ok = {}, True
    for q, x in (("gain", gain), ("peak", peak)):
        r = np.abs(x - ref[q]) / np.abs(ref[q])
        med, p99, mx = float(np.median(r)), float(np.quantile(r, 0.99)), float(r.max())
        good = med <= 1e-4 and p99 <= 1e-3 and np.isfinite(x).all()
        ok &= bool(good)
        out[q] = {"median_rel": med, "p99_rel": p99, "max_rel": mx, "pass": bool(good)}
    dp = np.abs(np.angle(np.exp(1j * (phase - ref["phase"]))))
    p99 = float(np.quantile(dp, 0.99))
    good = p99 <= 1e-3 and np.isfinite(phase).all()
    ok &= bool(good)
    out["phase"] = {"median_abs_rad": float(np.median(dp)), "p99_abs_rad": p99,
                    "max_abs_rad": float(dp.max()), "pass": bool(good)}
    i = int(np.argmax(ref["peak"]))
    out["largest_peak_m"] = {"reference": float(ref["peak"][i]), "cuda": float(peak[i]), "variant": i}
    out["reference_engine"] = None
    out["pass"] = bool(ok)
    return out


def axis_grid(np, spec_axis, steps):
    """frfsweep's log_range/range values for `steps` points (src/sweep/axis.rs)."""
    if spec_axis.get("log_range"):
        r = spec_axis["log_range"]
        v = np.exp(np.linspace(math.log(r["from"]), math.log(r["to"]), steps))
    elif spec_axis.get("range"):
        r = spec_axis["range"]
        v = np.linspace(r["from"], r["to"], steps)
    else:
        fail(f"axis {spec_axis['parameter']} is neither range nor log_range")
    v[0] = r["from"]
    if steps > 1:
        v[-1] = r["to"]
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", required=True, help="frfsweep run directory of the bilinear bench map (the check's reference)")
    ap.add_argument("--grids", default="32x128,128x512,256x1024,512x2048",
                    help="amplitude x frequency steps to time (default: 4,096 to 1,048,576 variants)")
    ap.add_argument("--repeats", type=int, default=3, help="timed launches per grid")
    ap.add_argument("--block", type=int, default=128, help="threads per block")
    ap.add_argument("--budget", type=float, default=120.0, help="seconds for the whole script")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--emulate-cpu", action="store_true", help="run the check on the CPU (kernel compiled as C++)")
    args = ap.parse_args()
    t_start = time.monotonic()
    result = {"peer": "hand-written CUDA kernel (benches/cuda_bilinear.py), f32 RK4, one thread per variant",
              "status": None}

    def finish(code):
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(result, fh, indent=2)
        sys.exit(code)

    try:
        import numpy as np
    except ImportError as e:
        print(f"SKIP: numpy not importable ({e})")
        result["status"] = "skipped: numpy not importable"
        finish(0)
    model = load_model(args.run)
    amps = np.array(model["axes"][0]["values"], dtype=np.float64)
    freqs = np.array(model["axes"][1]["values"], dtype=np.float64)
    check_in = variants(model, np, amps, freqs)
    sc = scalars(model, np)

    if args.emulate_cpu:
        import ctypes
        with tempfile.TemporaryDirectory() as tmp:
            src = os.path.join(tmp, "k.cpp")
            lib = os.path.join(tmp, "k.so")
            with open(src, "w") as fh:
                fh.write(CPU_PRELUDE + KERNEL + CPU_DRIVER)
            cxx = os.environ.get("CXX", "g++")
            subprocess.run([cxx, "-O2", "-ffp-contract=off", "-shared", "-fPIC", "-o", lib, src], check=True)
            so = ctypes.CDLL(lib)
            n = check_in["n"]
            acc = np.zeros(12 * n, dtype=np.float64)
            peak = np.zeros(n, dtype=np.float32)
            P = lambda a: a.ctypes.data_as(ctypes.c_void_p)
            cf = ctypes.c_float
            t0 = time.monotonic()
            so.run_all(ctypes.c_int(n), P(check_in["amp"]), P(check_in["vamp"]), P(check_in["inc"]),
                       P(check_in["steps"]), P(check_in["first"]), ctypes.c_int(int(sc[0])),
                       *[cf(float(x)) for x in sc[1:]], P(acc), P(peak))
            dt = time.monotonic() - t0
        gain, phase, pk = fit(np, acc, peak)
        chk = compare(np, args.run, gain, phase, pk)
        chk["reference_engine"] = model["manifest"].get("engine")
        result.update(status="emulated on the CPU (no GPU)", check=chk,
                      check_variants=n, emulate_seconds=dt)
        print(json.dumps(chk, indent=2))
        print(("PASS" if chk["pass"] else "FAIL") + f": CPU emulation of the kernel, {n} variants, against {args.run}")
        finish(0 if chk["pass"] else 1)

    try:
        import cupy as cp
    except Exception as e:  # ImportError, or a CUDA runtime that does not load
        print(f"SKIP: cupy not importable ({type(e).__name__}: {e})")
        result["status"] = "skipped: cupy not importable"
        finish(0)

    dev = cp.cuda.Device()
    props = cp.cuda.runtime.getDeviceProperties(dev.id)
    name = props["name"].decode() if isinstance(props["name"], bytes) else str(props["name"])
    result["device"] = name
    result["sm_count"] = int(props.get("multiProcessorCount", 0))
    result["cupy"] = cp.__version__
    print(f"device: {name} ({result['sm_count']} SMs), CuPy {cp.__version__}")
    kern = cp.RawKernel(KERNEL, "bilinear_rk4", options=("--use_fast_math",))

    def launch(inp):
        n = inp["n"]
        d = {k: cp.asarray(inp[k]) for k in ("amp", "vamp", "inc", "steps", "first")}
        acc = cp.zeros(12 * n, dtype=cp.float64)
        peak = cp.zeros(n, dtype=cp.float32)
        grid = ((n + args.block - 1) // args.block,)
        call = lambda: kern(grid, (args.block,), (np.int32(n), d["amp"], d["vamp"], d["inc"],
                                                 d["steps"], d["first"], *sc, acc, peak))
        return call, acc, peak

    # The check first (it also compiles the kernel).
    call, acc, peak = launch(check_in)
    call()
    cp.cuda.Device().synchronize()
    gain, phase, pk = fit(np, cp.asnumpy(acc), cp.asnumpy(peak))
    chk = compare(np, args.run, gain, phase, pk)
    chk["reference_engine"] = model["manifest"].get("engine")
    chk["variants"] = check_in["n"]
    result["check"] = chk
    print(("PASS" if chk["pass"] else "FAIL") + f": CUDA kernel against {args.run} ({check_in['n']} variants): "
          f"gain median rel {chk['gain']['median_rel']:.2e}, p99 {chk['gain']['p99_rel']:.2e}; "
          f"peak median rel {chk['peak']['median_rel']:.2e}; phase p99 {chk['phase']['p99_abs_rad']:.2e} rad")

    rows = []
    rate = None  # variant-steps/s of the last timed grid, to predict the next
    for g in args.grids.split(","):
        na, nf = (int(x) for x in g.lower().split("x"))
        inp = variants(model, np, axis_grid(np, model["spec_axes"][0], na), axis_grid(np, model["spec_axes"][1], nf))
        row = {"grid": [na, nf], "variants": inp["n"], "variant_steps": inp["variant_steps"]}
        left = args.budget - (time.monotonic() - t_start)
        if rate and inp["variant_steps"] / rate * (args.repeats + 1) > left:
            row["status"] = "skipped: time budget"
            rows.append(row)
            print(f"{na}x{nf}: skipped (time budget: {left:.0f} s left)")
            continue
        call, acc, peak = launch(inp)
        call()  # untimed
        cp.cuda.Device().synchronize()
        times = []
        for _ in range(args.repeats):
            e0, e1 = cp.cuda.Event(), cp.cuda.Event()
            e0.record()
            call()
            e1.record()
            e1.synchronize()
            times.append(cp.cuda.get_elapsed_time(e0, e1) / 1e3)
        best = min(times)
        rate = inp["variant_steps"] / best
        row.update(status="ok", kernel_seconds=times, best_kernel_seconds=best,
                   variant_steps_per_second=rate)
        rows.append(row)
        print(f"{na}x{nf} = {inp['n']} variants: kernel {', '.join(f'{t:.4f}' for t in times)} s, "
              f"best {rate:.3e} variant-steps/s")
        del acc, peak
    result["sizes"] = rows
    result["status"] = "ok" if chk["pass"] else "failed: check"
    finish(0 if chk["pass"] else 1)


if __name__ == "__main__":
    main()
