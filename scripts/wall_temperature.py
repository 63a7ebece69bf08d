#!/usr/bin/env python3
"""Steady conduction across a box between two walls held at T = 1 (x < 0)
and T = 0 (x > L): the SPH Laplacian of paper eq 7 (Cleary & Monaghan 1999)
on a 2D lattice, cubic spline at h = 1.3 dx, eta = 0.1 h, L = 10, 20, 30
and 40 dx, three wall layers a side, solved exactly for the bath's
temperatures; the gradient is the least-squares slope over the middle
third of the columns, as in the validation case `heat_held_walls`.

Prints the bath's interior gradient over the exact dT / L for two ways the
walls show their temperature to the bath: held (every layer at T_w) and
mirrored (2 T_w minus the kernel average of the bath around each wall
particle, the form sph_fluid::heat::conduction uses). Independent of the
Rust code: the lattice sums are written out here.
"""
import numpy as np

DX, H, LAYERS = 1.0, 1.3, 3
ETA2 = (0.1 * H) ** 2
SIGMA = 10.0 / (7.0 * np.pi * H * H)


def w(r):
    q = r / H
    return SIGMA * np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))


def grad_factor(r):
    """F with grad W = r_vec F."""
    q = r / H
    dw = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0)) * SIGMA / H
    return dw / r


def column_sums(x1, x2):
    """Eq 7's pair coefficient and the kernel weight, summed over a column."""
    c = wsum = 0.0
    for dy in range(-3, 4):
        r = np.hypot(x1 - x2, dy * DX)
        if r == 0 or r >= 2 * H:
            continue
        c += DX * DX * 2 * grad_factor(r) * r * r / (r * r + ETA2)
        wsum += w(r)
    return c, wsum


def solve(n, mirrored):
    N = n
    fluid = (np.arange(N) + 0.5) * DX
    left = -(np.arange(LAYERS) + 0.5) * DX
    right = N * DX + (np.arange(LAYERS) + 0.5) * DX
    xs = np.concatenate([fluid, left, right])
    held = np.concatenate([np.full(N, np.nan), np.ones(LAYERS), np.zeros(LAYERS)])
    m = len(xs)
    c = np.zeros((m, m))
    wk = np.zeros((m, m))
    for a in range(m):
        for b in range(m):
            if a != b:
                c[a, b], wk[a, b] = column_sums(xs[a], xs[b])
    # Each particle's shown temperature as base + coefficients on the bath's.
    base = np.zeros(m)
    coef = np.zeros((m, N))
    coef[:N, :N] = np.eye(N)
    for b in range(N, m):
        weights = wk[b, :N]
        if mirrored and weights.sum() > 0:
            base[b] = 2 * held[b]
            coef[b] = -weights / weights.sum()
        else:
            base[b] = held[b]
    # Steady state: sum_b c_ab (T_a - T_b) = 0 for every bath particle a.
    a_mat = np.zeros((N, N))
    rhs = np.zeros(N)
    for a in range(N):
        for b in range(m):
            if b != a:
                a_mat[a, a] += c[a, b]
                a_mat[a] -= c[a, b] * coef[b]
                rhs[a] += c[a, b] * base[b]
    t = np.linalg.solve(a_mat, rhs)
    middle = np.arange(N // 3, N - N // 3)
    slope = np.polyfit(fluid[middle], t[middle], 1)[0]
    return slope / (-1.0 / (N * DX))


for n in (10, 20, 30, 40):
    held, mirrored = solve(n, False), solve(n, True)
    print(f"L = {n} dx: interior gradient / (dT / L): held {held:.5f}, mirrored {mirrored:.5f}")
