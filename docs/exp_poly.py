"""The f64 `exp` polynomial of the block engine's `tanh` (src/engine/block/lanes.rs, EXP_POLY).

exp(r) ~ 1 + r + r^2 q(r) on |r| <= ln2/2, q of degree 9 fitted to (e^r - 1 - r)/r^2 at
Chebyshev nodes (mpmath.chebyfit: near-minimax). Prints the coefficients highest degree first,
as the kernel lists them, and the worst relative error of p against e^r on a fine grid, in
exact arithmetic (the kernel's rounding comes on top). Run: python3 docs/exp_poly.py
"""
import mpmath as mp

mp.mp.dps = 50
L = mp.log(2) / 2


def g(r):
    if abs(r) < mp.mpf("1e-20"):
        return mp.mpf(1) / 2
    return (mp.exp(r) - 1 - r) / r**2


c = mp.chebyfit(g, [-L, L], 10)
cf = [float(x) for x in c]
worst = 0
for i in range(4001):
    r = -L + 2 * L * i / 4000
    q = mp.polyval([mp.mpf(x) for x in cf], r)
    worst = max(worst, abs((1 + r + r * r * q) / mp.exp(r) - 1))
for x in cf:
    print(repr(x) + ",")
print("1.0,\n1.0,")
print("worst relative error with the f64 coefficients:", mp.nstr(worst, 3))
