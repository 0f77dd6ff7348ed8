//! The registers against the scalar reference, on every instruction set this machine runs.

use super::*;

/// `$err::<S>()` below `$bound` for every f64 register type this machine runs.
macro_rules! assert_f64_isas {
    ($err:ident, $bound:expr) => {{
        #[allow(unused_mut)]
        let mut errs = vec![
            ("scalar", $err::<Scalar<f64>>()),
            ("x2", $err::<X2<Scalar<f64>>>()),
            ("portable", $err::<PortableD>()),
        ];
        #[cfg(target_arch = "x86_64")]
        {
            if super::super::isa::Isa::Avx512.testable(stringify!($err)) {
                errs.push(("avx512", $err::<Avx512D>()));
            }
            if super::super::isa::Isa::Avx2.testable(stringify!($err)) {
                errs.push(("avx2", $err::<Avx2D>()));
            }
        }
        for (isa, e) in errs {
            assert!(e < $bound, "{isa} {}: {e:e}", stringify!($err));
        }
    }};
}

impl<S: Simd> Vx<S> {
    /// `tanh x`: [`Vx::tanh_scaled`] with scale 1 (the kernel always scales).
    fn tanh(self) -> Self {
        self.tanh_scaled(Vx::splat(S::E::ONE), Vx::splat(S::E::TANH_CLAMP))
    }
}

fn tanh_error<S: Simd<E = f64>>() -> f64 {
    let mut worst: f64 = 0.0;
    let mut buf = [0.0f64; 16];
    for j in -4000..=4000 {
        let x = j as f64 * 0.006 + 1e-4;
        for (k, b) in buf.iter_mut().enumerate() {
            *b = x * [1.0, -1.0, 1e-3, 3.0][k % 4] * (1.0 + k as f64 * 1e-3);
        }
        let mut out = [0.0f64; 16];
        for u in 0..16 / S::W {
            Vx::<S>::load(&buf, u).tanh().store(&mut out, u);
        }
        for k in 0..16 {
            worst = worst.max((out[k] - buf[k].tanh()).abs());
        }
    }
    worst
}

/// `tanh(x / v_ε)` the friction's way (`v_ε` = 5 mm/s and 0.37 mm/s): scale and clamp
/// inside, against libm's `tanh` of the scaled argument, across the clamp. This grid is
/// finer than [`tanh_error`]'s around `tanh ≈ 0.75`, where the formula's three roundings
/// (`1 - e`, `1 + e`, the quotient) reach 3.3e-16 (3 ulp), in [`Vx::tanh`] as here.
fn tanh_scaled_error<S: Simd<E = f64>>() -> f64 {
    let mut worst: f64 = 0.0;
    for v_eps in [0.005, 3.7e-4] {
        let s = 1.0 / v_eps;
        let x_max = f64::TANH_CLAMP * v_eps;
        let mut buf = [0.0f64; 16];
        for j in -3000..=3000 {
            let x = j as f64 * (30.0 * v_eps / 3000.0) + 1e-7;
            for (k, b) in buf.iter_mut().enumerate() {
                *b = x * [1.0, -1.0, 1e-3, 0.7][k % 4] * (1.0 + k as f64 * 1e-3);
            }
            let out = tanh_registers::<S>(&buf, s, x_max);
            for k in 0..16 {
                worst = worst.max((out[k] - (buf[k] * s).tanh()).abs());
            }
        }
    }
    worst
}

/// [`Vx::tanh_scaled`] of 16 lanes, a register of `S` at a time.
fn tanh_registers<S: Simd<E = f64>>(x: &[f64; 16], s: f64, x_max: f64) -> [f64; 16] {
    let mut out = [0.0f64; 16];
    for u in 0..16 / S::W {
        Vx::<S>::load(x, u)
            .tanh_scaled(Vx::splat(s), Vx::splat(x_max))
            .store(&mut out, u);
    }
    out
}

/// Worst error of [`Vx::tanh_scaled`] on registers that mix lanes inside and past the clamp
/// (so that the chunk does not skip the formula), up to the largest friction scale and the
/// runaway velocity: past `x_max` a lane must give ±1 exactly (else the error is 1).
fn tanh_past_clamp_error<S: Simd<E = f64>>() -> f64 {
    let mut worst: f64 = 0.0;
    for s in [200.0, 2.7e3, super::MAX_FRICTION_SCALE] {
        let x_max = f64::TANH_CLAMP / s;
        let inside = [0.3 / s, -7.0 / s, 19.0 / s, 1e-3 / s];
        let past = [20.0 / s, -20.5 / s, 40.0 / s, 1.0, -1e3, 1e3, 1e-3, -1e-12];
        for k in 0..16 / S::W {
            let mut buf = [0.0f64; 16];
            for (i, b) in buf.iter_mut().enumerate() {
                // one inside lane per register, the rest past the clamp
                *b = if i % S::W == k % S::W {
                    inside[i % 4]
                } else {
                    past[(i + k) % 8]
                };
            }
            let out = tanh_registers::<S>(&buf, s, x_max);
            for i in 0..16 {
                if buf[i].abs() >= x_max {
                    if out[i] != buf[i].signum() {
                        return 1.0;
                    }
                } else {
                    worst = worst.max((out[i] - (buf[i] * s).tanh()).abs());
                }
            }
        }
    }
    worst
}

#[test]
fn exp2_sixteenths_are_the_rounded_powers() {
    // libm's exp2 is within an ulp; the entries are rounded to nearest from 50 digits
    for (j, &t) in super::EXP2_SIXTEENTHS.iter().enumerate() {
        let libm = (j as f64 / 16.0).exp2();
        assert!(
            (t - libm).abs() <= f64::EPSILON * libm,
            "2^({j}/16): {t} {libm}"
        );
    }
}

#[test]
fn tanh_scaled_is_one_past_the_clamp() {
    assert_f64_isas!(tanh_past_clamp_error, 4e-16);
}

#[test]
fn tanh_scaled_matches_libm() {
    assert_f64_isas!(tanh_scaled_error, 4e-16);
    let mut worst32: f64 = 0.0;
    let (s, x_max) = (200.0f32, f32::TANH_CLAMP * 0.005);
    for j in -3000..=3000 {
        let x = (j as f64 * 5e-5) as f32;
        let t = Vx::<Scalar<f32>>::splat(x)
            .tanh_scaled(Vx::splat(s), Vx::splat(x_max))
            .0;
        worst32 = worst32.max((t as f64 - ((x * s) as f64).tanh()).abs());
    }
    assert!(worst32 < 3e-7, "f32 tanh_scaled error {worst32:e}");
    // no friction: a zero scale and clamp give tanh = ±1 times a zero force, never NaN
    let z = Vx::<Scalar<f64>>::splat(f64::INFINITY)
        .tanh_scaled(Vx::splat(0.0), Vx::splat(0.0))
        .0;
    assert_eq!(z, 1.0);
}

#[test]
fn tanh_matches_libm() {
    assert_f64_isas!(tanh_error, 4e-16);
    let mut worst32: f64 = 0.0;
    for j in -3000..=3000 {
        let x = (j as f64 * 0.004) as f32;
        let t = Vx::<Scalar<f32>>::splat(x).tanh().0;
        worst32 = worst32.max((t as f64 - (x as f64).tanh()).abs());
    }
    assert!(worst32 < 3e-7, "f32 tanh error {worst32:e}");
    let big = Vx::<Scalar<f64>>::splat(-1e300).tanh().0;
    assert_eq!(big, -1.0);
}

/// At and beyond the clamp the formula gives ±1 exactly, so the shortcut taken when every
/// lane is there changes no bit.
fn saturated_lanes_are_exact<S: Simd>() {
    let c = S::E::TANH_CLAMP.to_f64();
    let xs = [
        c,
        -c,
        1.5 * c,
        -40.0 * c,
        1e30,
        c * (1.0 + 1e-6),
        -c * 1.001,
        3.0 * c,
    ];
    let mut mixed = [S::E::ZERO; 16];
    let mut sat = [S::E::ZERO; 16];
    for k in 0..16 {
        // mixed: lane 0 of every register below the clamp (the formula runs for all)
        let x = S::E::from_f64(xs[k % 8]);
        sat[k] = x;
        mixed[k] = if k % S::W == 0 {
            S::E::from_f64(0.3)
        } else {
            x
        };
    }
    let (mut a, mut b) = ([S::E::ZERO; 16], [S::E::ZERO; 16]);
    for u in 0..16 / S::W {
        Vx::<S>::load(&mixed, u).tanh().store(&mut a, u);
        Vx::<S>::load(&sat, u).tanh().store(&mut b, u);
    }
    for k in 0..16 {
        let one = if sat[k].to_f64() < 0.0 { -1.0 } else { 1.0 };
        assert_eq!(b[k].to_f64(), one, "shortcut, lane {k}");
        if k % S::W != 0 {
            assert_eq!(a[k].to_f64(), one, "formula, lane {k}");
        }
    }
}

#[test]
fn tanh_shortcut_at_the_clamp_changes_no_bit() {
    saturated_lanes_are_exact::<X2<Scalar<f64>>>();
    saturated_lanes_are_exact::<X2<Scalar<f32>>>();
    saturated_lanes_are_exact::<PortableD>();
    saturated_lanes_are_exact::<PortableS>();
    #[cfg(target_arch = "x86_64")]
    {
        if super::super::isa::Isa::Avx512.testable("tanh_shortcut_at_the_clamp") {
            saturated_lanes_are_exact::<Avx512D>();
            saturated_lanes_are_exact::<Avx512S>();
        }
        if super::super::isa::Isa::Avx2.testable("tanh_shortcut_at_the_clamp") {
            saturated_lanes_are_exact::<Avx2D>();
            saturated_lanes_are_exact::<Avx2S>();
        }
    }
}

#[test]
fn max_min_are_the_x86_forms() {
    type S = Scalar<f64>;
    assert_eq!(S::max(f64::NAN, 3.0), 3.0);
    assert_eq!(S::min(f64::NAN, 3.0), 3.0);
    assert_eq!(S::max(1.0, 0.5), 1.0);
    #[cfg(target_arch = "x86_64")]
    if super::super::isa::Isa::Avx512.testable("max_min_are_the_x86_forms") {
        let a = [f64::NAN, 1.0, -2.0, 0.0, 5.0, -1.0, 2.0, 3.0];
        let b = [3.0; 8];
        let mut o = [0.0; 8];
        Vx::<Avx512D>::load(&a, 0)
            .max(Vx::load(&b, 0))
            .store(&mut o, 0);
        assert_eq!(o, [3.0, 3.0, 3.0, 3.0, 5.0, 3.0, 3.0, 3.0]);
    }
}

/// Inputs for the element-wise comparison: rounding ties both ways, values at and past
/// `2^(p-1)` and `2^p` (where rounding must leave them), signed zeros, tiny and huge values.
fn edge_inputs() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        0.5,
        -0.5,
        1.5,
        -1.5,
        2.5,
        -2.5,
        0.49999999999999994,
        1e-300,
        -3.7,
        7.25,
        1e300,
        -1e300,
    ];
    for p in [23, 24, 51, 52, 53] {
        let t = 2f64.powi(p);
        v.extend([
            t,
            -t,
            t + 0.5,
            -(t + 0.5),
            t - 0.5,
            t + 1.0,
            t - 1.0,
            t + 2.0,
        ]);
    }
    v.extend((0..64).map(|k| (k as f64 - 31.5) * 0.37));
    v
}

/// A two-operand operation of the scalar reference.
type Reference<E> = fn(E, E) -> E;

/// An operation's name, its result in a register of `S`, and the reference that should give it.
type Case<S> = (&'static str, <S as Simd>::R, Reference<<S as Simd>::E>);

/// Every element-wise operation of `S` against [`Scalar`] on [`edge_inputs`], lane by lane,
/// bit for bit (`mad` too: the portable registers fuse it exactly where `Scalar` does).
fn elementwise_matches_scalar<S: Simd>() {
    type One<E> = Scalar<E>;
    assert_eq!(S::FMA, One::<S::E>::FMA, "mad rounds as the reference does");
    let xs = edge_inputs();
    let e = |x: f64| S::E::from_f64(x);
    let bits = |x: S::E| x.to_f64().to_bits();
    let w = S::W;
    let mut buf_a = [S::E::ZERO; 16];
    let mut buf_b = [S::E::ZERO; 16];
    let mut out = [S::E::ZERO; 16];
    for chunk in 0..xs.len() {
        for k in 0..16 {
            buf_a[k] = e(xs[(chunk + k) % xs.len()]);
            buf_b[k] = e(xs[(chunk * 7 + 3 * k + 1) % xs.len()]);
        }
        for u in 0..16 / w {
            let a = S::load(&buf_a, u);
            let b = S::load(&buf_b, u);
            let ops: [Case<S>; 12] = [
                ("add", S::add(a, b), One::<S::E>::add),
                ("mad", S::mad(a, b, a), |a, b| One::<S::E>::mad(a, b, a)),
                ("abs", S::abs(a), |a, _| One::<S::E>::abs(a)),
                ("neg", S::neg(a), |a, _| One::<S::E>::neg(a)),
                ("sub", S::sub(a, b), One::<S::E>::sub),
                ("mul", S::mul(a, b), One::<S::E>::mul),
                ("div", S::div(a, b), One::<S::E>::div),
                ("max", S::max(a, b), One::<S::E>::max),
                ("min", S::min(a, b), One::<S::E>::min),
                ("copysign", S::copysign(a, b), One::<S::E>::copysign),
                ("round", S::round(a), |a, _| One::<S::E>::round(a)),
                ("select", S::select(S::le(a, b), a, b), |a, b| {
                    if a <= b {
                        a
                    } else {
                        b
                    }
                }),
            ];
            for (name, r, f) in ops {
                S::store(&mut out, u, r);
                for k in u * w..(u + 1) * w {
                    let want = f(buf_a[k], buf_b[k]);
                    let same = bits(out[k]) == bits(want)
                        || (out[k].to_f64().is_nan() && want.to_f64().is_nan());
                    assert!(
                        same,
                        "{name}({:e}, {:e}) = {:e}, scalar {:e}",
                        buf_a[k].to_f64(),
                        buf_b[k].to_f64(),
                        out[k].to_f64(),
                        want.to_f64()
                    );
                }
            }
            let gt = S::kbits(S::gt(a, b));
            for k in 0..w {
                assert_eq!(
                    gt >> k & 1 == 1,
                    buf_a[u * w + k] > buf_b[u * w + k],
                    "gt lane {k}"
                );
            }
        }
    }
    // scale2 over the exponents the exp reduction uses, and masks from memory
    for k in -60..=60 {
        let a = S::splat(e(1.37));
        S::store(&mut out, 0, S::scale2(a, S::splat(e(k as f64))));
        assert_eq!(
            out[0].to_f64(),
            e(1.37).to_f64() * 2f64.powi(k),
            "scale2 {k}"
        );
    }
    let flags: [u64; 16] = std::array::from_fn(|k| [0, 1, 7, 0, u64::MAX, 0, 0, 2][k % 8]);
    for u in 0..16 / w {
        let m = S::kbits(S::kload(&flags, u));
        for k in 0..w {
            assert_eq!(m >> k & 1 == 1, flags[u * w + k] != 0, "kload lane {k}");
        }
    }
    assert_eq!(S::kbits(S::ktrue()), (1u64 << w) - 1);
}

#[test]
fn portable_registers_match_the_scalar_reference() {
    elementwise_matches_scalar::<PortableD>();
    elementwise_matches_scalar::<PortableS>();
    // the f32 run widens its lanes through the f64 register
    let src: [f32; 16] = std::array::from_fn(|k| k as f32 * 0.3 - 2.0);
    for u in 0..16 / PortableD::W {
        let w = f32::widen::<PortableD, 16>(&src, u);
        let mut out = [0.0f64; 16];
        w.store(&mut out, 0);
        for k in 0..PortableD::W {
            assert_eq!(out[k], src[u * PortableD::W + k] as f64);
        }
    }
}
