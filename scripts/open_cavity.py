#!/usr/bin/env python3
"""Reference Nusselt numbers for the differentially heated square cavity,
with a no-slip lid (de Vahl Davis 1983) and with a flat, stress-free top
(an open bath whose surface barely moves), from a finite-difference
stream-function / vorticity solution of the Boussinesq equations.

Units: lengths L, velocities alpha / L, T' = (T - T_ref) / dT; left wall
T' = +1/2, right wall -1/2, floor and top insulated:

    d omega/dt + u . grad omega = Pr lap omega + Ra Pr dT/dx
    dT/dt + u . grad T = lap T,   lap psi = -omega,
    u = dpsi/dy, v = -dpsi/dx.

Second-order central differences on a uniform (N+1)^2 node grid; the wall
vorticity from Jensen's second-order formula omega_w = -(8 psi_1 - psi_2)
/ (2 h^2); on the free top psi = 0 and omega = 0 (v = 0, du/dy = 0). The
diffusion is implicit (one sparse LU per grid), the advection explicit,
marched to a steady state (the steady answer does not depend on the time
scheme). Nu is the mean over the whole cavity, 1 + int int u T dA (the
measure the SPH cases use), and the hot wall's mean -dT/dx (one-sided,
second order) as a check. Three grids give Richardson's extrapolation
and the observed order.

The no-slip rows must reproduce de Vahl Davis's benchmark (Ra 1e4: Nu
2.243, u_max 16.178 on x = 1/2, v_max 19.617 on y = 1/2) before the
free-top rows are trusted; the case natural_convection_open_2d quotes the
free-top figures this script prints.

Usage: python3 scripts/open_cavity.py [Ra ...]   (default 1e4)
"""
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

PR = 0.71


def laplacian_temperature(n):
    """Interior columns i = 1..n-1, all rows j = 0..n (insulated floor and
    top by mirrored ghost rows), Dirichlet side walls."""
    mx, my = n - 1, n + 1
    h2 = (1.0 / n) ** 2
    dxx = sp.diags([np.ones(mx - 1), -2 * np.ones(mx), np.ones(mx - 1)], [-1, 0, 1])
    lower = np.ones(my - 1)
    upper = np.ones(my - 1)
    upper[0] = 2.0  # ghost row j = -1 equals row 1
    lower[-1] = 2.0  # ghost row j = n + 1 equals row n - 1
    dyy = sp.diags([lower, -2 * np.ones(my), upper], [-1, 0, 1])
    return (sp.kron(sp.identity(my), dxx) + sp.kron(dyy, sp.identity(mx))) / h2


def coupled_matrix(n, dt, free_top):
    """psi on the interior nodes and omega on every node in one implicit
    system: lap psi = -omega, (1/dt - Pr lap) omega = rhs inside, the wall
    vorticity tied to psi by Jensen's formula (a lagged wall vorticity is
    unstable at these steps), omega = 0 on a free top and in the corners."""
    m = n - 1
    h2 = (1.0 / n) ** 2
    npsi = m * m

    def p(j, i):  # psi unknown of interior node (j, i), 1 <= i, j <= n - 1
        return (j - 1) * m + (i - 1)

    def w(j, i):  # omega unknown of node (j, i)
        return npsi + j * (n + 1) + i

    rows, cols, vals = [], [], []

    def put(r, c, v):
        rows.append(r)
        cols.append(c)
        vals.append(v)

    for j in range(1, n):
        for i in range(1, n):
            r = p(j, i)
            put(r, p(j, i), -4.0 / h2)
            for jj, ii in ((j, i - 1), (j, i + 1), (j - 1, i), (j + 1, i)):
                if 1 <= ii <= n - 1 and 1 <= jj <= n - 1:
                    put(r, p(jj, ii), 1.0 / h2)
            put(r, w(j, i), 1.0)
            r = w(j, i)
            put(r, w(j, i), 1.0 / dt + 4.0 * PR / h2)
            for jj, ii in ((j, i - 1), (j, i + 1), (j - 1, i), (j + 1, i)):
                put(r, w(jj, ii), -PR / h2)
    for j in range(n + 1):
        for i in range(n + 1):
            if 1 <= i <= n - 1 and 1 <= j <= n - 1:
                continue
            r = w(j, i)
            put(r, r, 1.0)
            corner = i in (0, n) and j in (0, n)
            if corner or (free_top and j == n):
                continue
            if i == 0:
                inward = ((j, 1), (j, 2))
            elif i == n:
                inward = ((j, n - 1), (j, n - 2))
            elif j == 0:
                inward = ((1, i), (2, i))
            else:
                inward = ((n - 1, i), (n - 2, i))
            put(r, p(*inward[0]), 8.0 / (2 * h2))
            put(r, p(*inward[1]), -1.0 / (2 * h2))
    size = npsi + (n + 1) ** 2
    a = sp.csc_matrix((vals, (rows, cols)), shape=(size, size))
    return spla.splu(a), npsi


def solve(ra, n, free_top, t_max=4.0, fields=False):
    h = 1.0 / n
    psi = np.zeros((n + 1, n + 1))  # [j, i]
    om = np.zeros((n + 1, n + 1))
    x = np.linspace(0, 1, n + 1)
    tt = np.tile(0.5 - x, (n + 1, 1))  # conduction start
    umax_est = 0.2 * np.sqrt(ra) + 5.0
    dt = 0.4 * h / umax_est
    lu, npsi = coupled_matrix(n, dt, free_top)
    lap_t = laplacian_temperature(n)
    lu_t = spla.splu(sp.csc_matrix(sp.identity((n - 1) * (n + 1)) / dt - lap_t))
    t = 0.0
    rhs = np.zeros(npsi + (n + 1) ** 2)
    while t < t_max:
        u = np.zeros_like(psi)
        v = np.zeros_like(psi)
        u[1:-1, 1:-1] = (psi[2:, 1:-1] - psi[:-2, 1:-1]) / (2 * h)
        v[1:-1, 1:-1] = -(psi[1:-1, 2:] - psi[1:-1, :-2]) / (2 * h)
        if free_top:
            # the surface slides: u = dpsi/dy there (one-sided, 2nd order)
            u[-1, 1:-1] = (3 * psi[-1, 1:-1] - 4 * psi[-2, 1:-1] + psi[-3, 1:-1]) / (2 * h)
        fx = (om[1:-1, 2:] - om[1:-1, :-2]) / (2 * h)
        fy = (om[2:, 1:-1] - om[:-2, 1:-1]) / (2 * h)
        adv = u[1:-1, 1:-1] * fx + v[1:-1, 1:-1] * fy
        dtdx = (tt[1:-1, 2:] - tt[1:-1, :-2]) / (2 * h)
        om_in = np.zeros((n + 1, n + 1))
        om_in[1:-1, 1:-1] = om[1:-1, 1:-1] / dt - adv + ra * PR * dtdx
        rhs[:npsi] = 0.0
        rhs[npsi:] = om_in.ravel()
        z = lu.solve(rhs)
        psi_new = np.zeros_like(psi)
        psi_new[1:-1, 1:-1] = z[:npsi].reshape(n - 1, n - 1)
        om_new = z[npsi:].reshape(n + 1, n + 1)
        # temperature: rows 0..n (ghost mirrors), side walls Dirichlet
        tx = (tt[:, 2:] - tt[:, :-2]) / (2 * h)
        ty = np.zeros((n + 1, n - 1))
        ty[1:-1] = (tt[2:, 1:-1] - tt[:-2, 1:-1]) / (2 * h)
        rhs_t = tt[:, 1:-1] / dt - (u[:, 1:-1] * tx + v[:, 1:-1] * ty)
        rhs_t[:, 0] += 0.5 / h**2
        rhs_t[:, -1] += -0.5 / h**2
        t_new = lu_t.solve(rhs_t.ravel()).reshape(n + 1, n - 1)
        change = (
            max(
                np.abs(psi_new - psi).max() / max(np.abs(psi).max(), 1e-12),
                np.abs(t_new - tt[:, 1:-1]).max(),
            )
            / dt
        )
        psi, om = psi_new, om_new
        tt[:, 1:-1] = t_new
        t += dt
        if change < 1e-8 and t > 0.2:
            break
    u = np.zeros_like(psi)
    u[1:-1, :] = (psi[2:, :] - psi[:-2, :]) / (2 * h)
    if free_top:
        u[-1, :] = (3 * psi[-1, :] - 4 * psi[-2, :] + psi[-3, :]) / (2 * h)
    v = np.zeros_like(psi)
    v[:, 1:-1] = -(psi[:, 2:] - psi[:, :-2]) / (2 * h)
    wts = np.full(n + 1, h)
    wts[0] = wts[-1] = h / 2  # trapezoid
    nu_mean = 1.0 + wts @ (u * tt) @ wts
    dtdx_wall = (-3 * tt[:, 0] + 4 * tt[:, 1] - tt[:, 2]) / (2 * h)
    nu_wall = -(wts @ dtdx_wall)
    # mid-line maxima: a parabola through the largest node and its two
    # neighbours (a node's own value would converge at first order)
    mid = n // 2
    u_max = peak(np.abs(u[:, mid]))
    v_max = peak(np.abs(v[mid, :]))
    u_top = np.abs(u[-1, :]).max()
    if fields:
        return u, v, tt
    return nu_mean, nu_wall, u_max, v_max, u_top, t, change


def peak(f):
    """The largest value of a sampled profile, from the parabola through
    its largest sample and the two beside it (the end values if it peaks
    at an end)."""
    k = int(np.argmax(f))
    if k == 0 or k == len(f) - 1:
        return f[k]
    a, b, c = f[k - 1], f[k], f[k + 1]
    curvature = a - 2 * b + c
    if curvature >= 0:
        return b
    return b - (c - a) ** 2 / (8 * curvature)


def richardson(f1, f2, f3):
    """Grids n, 2n, 4n: the observed order and the extrapolated value."""
    p = np.log(abs((f1 - f2) / (f2 - f3))) / np.log(2.0)
    return f3 + (f3 - f2) / (2**p - 1), p


def main():
    ras = [float(a) for a in sys.argv[1:]] or [1e4]
    grids = (40, 80, 160)
    for ra in ras:
        for free_top in (False, True):
            label = "free top" if free_top else "no-slip lid"
            rows = []
            for n in grids:
                r = solve(ra, n, free_top)
                rows.append(r)
                print(
                    f"Ra {ra:.0e} {label:11s} N {n:3d}: Nu {r[0]:.5f} (hot wall {r[1]:.5f}) "
                    f"u_max(x=1/2) {r[2]:.3f} v_max(y=1/2) {r[3]:.3f} |u| on top {r[4]:.3f} "
                    f"(t {r[5]:.2f}, residual {r[6]:.1e})",
                    flush=True,
                )
            names = ("Nu", "Nu hot wall", "u_max", "v_max", "|u| top")
            for k, name in enumerate(names[: 5 if free_top else 4]):
                val, p = richardson(*(row[k] for row in rows))
                print(f"  {label}: {name} extrapolated {val:.4f} (observed order {p:.2f})")


if __name__ == "__main__":
    main()
