#!/usr/bin/env python3
"""Reference values of Velum's real SH basis at 60 significant digits (mpmath), for tests/sh_basis.rs.

Velum's basis (docs/ARCHITECTURE.md, "SH basis"): real, orthonormal, no Condon-Shortley phase, z polar axis:
  m > 0: sqrt(2) K_lm P_l^m(cos t) cos(m p),  m < 0: sqrt(2) K_l|m| P_l^|m|(cos t) sin(|m| p),  m = 0: K_l0 P_l(cos t)
computed here from mpmath's complex spherharm (which carries the CS phase (-1)^m), independent of
Velum's recurrence. Each row: the float64 direction (x, y, z) exactly as Rust reads it, l, m, value.
Run once: python3 make_sh_reference.py > sh_reference_mpmath.csv
"""
import math
import mpmath as mp

mp.mp.dps = 60


def real_sh(l, m, x, y, z):
    X, Y, Z = mp.mpf(x), mp.mpf(y), mp.mpf(z)
    r = mp.sqrt(X * X + Y * Y + Z * Z)
    X, Y, Z = X / r, Y / r, Z / r
    theta = mp.atan2(mp.sqrt(X * X + Y * Y), Z)
    phi = mp.atan2(Y, X)
    am = abs(m)
    c = mp.spherharm(l, am, theta, phi) * (-1) ** am
    if m == 0:
        return mp.re(c)
    if m > 0:
        return mp.sqrt(2) * mp.re(c)
    return mp.sqrt(2) * mp.im(c)


def direction(theta, phi):
    return (math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta))


rows = []
low = [direction(t, p) for t, p in [(0.3, 0.4), (1.2, -2.5), (2.9, 1.0), (math.pi / 2, 0.77), (0.0, 0.0)]]
for d in low:
    for l in range(0, 9):
        for m in range(-l, l + 1):
            rows.append((d, l, m))
high_thetas = [1e-3, 1e-2, 0.7, math.pi / 2 - 0.01, 3.0, math.pi - 1e-3]
for t in high_thetas:
    d = direction(t, 0.9)
    for l, m in [(100, 0), (100, 1), (100, -1), (100, 37), (100, -50), (100, 99), (100, 100), (100, -100), (60, 30), (30, -30)]:
        rows.append((d, l, m))
# Underflow: Y_100,100 at t = 1e-6 is ~2e-601, below the smallest double: must come out 0.
rows.append((direction(1e-6, 0.9), 100, 100))

print("x,y,z,l,m,value")
for (x, y, z), l, m in rows:
    v = real_sh(l, m, x, y, z)
    print(f"{x!r},{y!r},{z!r},{l},{m},{mp.nstr(v, 25, min_fixed=0, max_fixed=0)}")
