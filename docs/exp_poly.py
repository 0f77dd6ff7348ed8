"""The f64 `exp` polynomials of the block engine's `tanh` (src/engine/block/lanes.rs).

Two reductions, two polynomials fitted at Chebyshev nodes (mpmath.chebyfit: near-minimax):
- `Real::EXP_POLY`, the plain reduction (e^z = 2^k e^r, |r| <= ln2/2):
  exp(r) ~ 1 + r + r^2 q(r), q of degree 9 fitted to (e^r - 1 - r)/r^2;
- `ExpTable::poly`, the table reduction (e^z = 2^(t/16) = 2^(k/16) 2^(u/16), t = 16 z log2 e,
  k = round(t), |u| <= 1/2): 2^(u/16) by a polynomial of degree 6, with the table
  `EXP2_SIXTEENTHS` of 2^(j/16), j = 0..15, rounded to nearest.
Prints the coefficients highest degree first, as the kernel lists them, the worst relative
error of p against e^r on a fine grid in exact arithmetic (the kernel's rounding comes on
top), and the table. Run: python3 docs/exp_poly.py
"""
import mpmath as mp

mp.mp.dps = 50


def g(r):
    if abs(r) < mp.mpf("1e-30"):
        return mp.mpf(1) / 2
    return (mp.exp(r) - 1 - r) / r**2


def fit(name, half_width, degree):
    c = mp.chebyfit(g, [-half_width, half_width], degree + 1)
    cf = [float(x) for x in c]
    worst = 0
    for i in range(4001):
        r = -half_width + 2 * half_width * i / 4000
        q = mp.polyval([mp.mpf(x) for x in cf], r)
        worst = max(worst, abs((1 + r + r * r * q) / mp.exp(r) - 1))
    print(f"{name}: |r| <= {mp.nstr(half_width, 6)}, q of degree {degree}")
    for x in cf:
        print("    " + repr(x) + ",")
    print("    1.0,\n    1.0,")
    print("  worst relative error with the f64 coefficients:", mp.nstr(worst, 3))


fit("EXP_POLY", mp.log(2) / 2, 9)

f = lambda u: mp.power(2, u / 16)
c = mp.chebyfit(f, [-0.5, 0.5], 7)
cf = [float(x) for x in c]
worst = max(
    abs(mp.polyval([mp.mpf(x) for x in cf], u) / f(u) - 1)
    for u in (-0.5 + i / 4000 for i in range(4001))
)
print("ExpTable::poly: 2^(u/16) on |u| <= 1/2, degree 6")
for x in cf:
    print("    " + repr(x) + ",")
print("  worst relative error with the f64 coefficients:", mp.nstr(worst, 3))
print("EXP2_SIXTEENTHS:")
for j in range(16):
    print("    " + repr(float(mp.mpf(2) ** (mp.mpf(j) / 16))) + ",")
