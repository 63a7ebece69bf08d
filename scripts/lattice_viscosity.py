#!/usr/bin/env python3
"""Lattice test of viscous pair operators (plain python, no numpy).

Run: python3 scripts/lattice_viscosity.py (about 12 s). The design study
behind docs/references.md's note on Cleary's operator at h = 1.3 dx
(pellet_torque_2d): which pair forms answer a shear flow the same way at
every angle to the lattice.

Square (2D) / cubic (3D) lattice, dx = 1, V_b = 1, rho = 1, nu = 1, cubic
spline (sigma = 10/(7 pi h^2) in 2D, 1/(pi h^3) in 3D), support 2h,
eta^2 = 0.01 h^2 as in the code.  Test field u = n_par (n_perp . x)^2:
div u = 0, exact nu lap u = 2 n_par.  Printed: the operator's acceleration
along n_par over 2 (1 = exact) and its cross component over 2.

Operators (g = F/(r^2+eta^2), F = W'(r)/r, r = r_a - r_b, v = v_a - v_b):
 cleary_cal  xi_lat * 2 sum g (v.r) r, xi_lat calibrated on axis shear (code default)
 cleary_D+2  same with xi = D+2
 morris      xi_M * 2 sum g r^2 v   (xi_M calibrated, not central)
 BL_cleary   Cleary with grad W -> 0.5(L_a+L_b) grad W, L = (-sum F r r^T)^-1, xi = D+2
 ER3D        Espanol-Revenga mix (3D, Stokes): 5/6 Morris-part + 1/6 Cleary-part,
             scaled to be exact on the axis (shows anisotropy only)
 radial_tuned Cleary with g -> g (1 + c (r/h)^2), c fitted so that the lattice
             4th moment is isotropic, xi recalibrated on axis
 R4          Cleary with pair weight w_ab = 1 + (ee):0.5(K_a+K_b):(ee), K_a solved
             so that sum_b w g s s s s = -(1/(D+2)) (dd+dd+dd); xi = D+2 (central)
 TP          two-pass Bonet-Lok stress divergence: G_a = sum (v_b-v_a) (x) L_a gradW,
             tau = G + G^T + tr(G) I, a_a = sum (tau_a L_a + tau_b L_b) gradW
             (Cleary's continuum operator nu(lap v + 2 grad div v))
 TP+stab     TP + kappa * Cleary-form on d_ab = v_ab - 0.5(G_a+G_b) r_ab (kappa=0.5)
"""
import math, random, itertools

ETA = 0.01

def kernel(D, h):
    sig = 10.0 / (7.0 * math.pi * h * h) if D == 2 else 1.0 / (math.pi * h ** 3)
    def F(r):
        q = r / h
        if q < 1.0: d = -3.0 * q + 2.25 * q * q
        elif q < 2.0: d = -0.75 * (2.0 - q) ** 2
        else: return 0.0
        return sig / h * d / r
    return F

def dot(a, b): return sum(x * y for x, y in zip(a, b))
def sub(a, b): return [x - y for x, y in zip(a, b)]
def add(a, b): return [x + y for x, y in zip(a, b)]
def scl(s, a): return [s * x for x in a]
def matvec(M, v): return [dot(row, v) for row in M]

def solve(A, b):
    n = len(b); M = [row[:] + [b[i]] for i, row in enumerate(A)]
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(M[i][k])); M[k], M[p] = M[p], M[k]
        for i in range(k + 1, n):
            f = M[i][k] / M[k][k]
            for j in range(k, n + 1): M[i][j] -= f * M[k][j]
    x = [0.0] * n
    for i in reversed(range(n)):
        x[i] = (M[i][n] - sum(M[i][j] * x[j] for j in range(i + 1, n))) / M[i][i]
    return x

def inv(A):
    n = len(A)
    cols = [solve(A, [1.0 if i == j else 0.0 for i in range(n)]) for j in range(n)]
    return [[cols[j][i] for j in range(n)] for i in range(n)]

def monomials(D, deg):
    return [m for m in itertools.product(range(deg + 1), repeat=D) if sum(m) == deg]

def mono(e, m):
    p = 1.0
    for x, k in zip(e, m): p *= x ** k
    return p

class Cloud:
    """Particles (lattice, optionally jittered) with neighbour lists."""
    def __init__(self, D, h, n, jitter=0.0, seed=1):
        self.D, self.h, self.F = D, h, kernel(D, h)
        self.eta2 = ETA * h * h
        rng = random.Random(seed)
        rng_idx = range(-n, n + 1)
        self.x = [[float(i) + (rng.uniform(-jitter, jitter) if jitter else 0.0) for i in c]
                  for c in itertools.product(rng_idx, repeat=D)]
        self.idx = {tuple(int(round(v)) for v in c): k
                    for k, c in enumerate(itertools.product(rng_idx, repeat=D))}
        R = int(math.ceil(2 * h)) + 1
        offs = [o for o in itertools.product(range(-R, R + 1), repeat=D) if any(o)]
        self.nb = []
        keys = list(itertools.product(rng_idx, repeat=D))
        for k, c in enumerate(keys):
            lst = []
            for o in offs:
                j = self.idx.get(tuple(ci + oi for ci, oi in zip(c, o)))
                if j is None: continue
                r = sub(self.x[k], self.x[j]); rn = math.sqrt(dot(r, r))
                if rn < 2 * h: lst.append((j, r, rn))
            self.nb.append(lst)
        self.keys = keys
        self.cache = {}

    def g(self, rn): return self.F(rn) / (rn * rn + self.eta2)

    def L(self, a):
        if ('L', a) in self.cache: return self.cache[('L', a)]
        D = self.D; S = [[0.0] * D for _ in range(D)]
        for j, r, rn in self.nb[a]:
            f = self.F(rn)
            for i in range(D):
                for k in range(D): S[i][k] -= f * r[i] * r[k]
        Li = inv(S); self.cache[('L', a)] = Li; return Li

    def K(self, a):
        """R4 correction: quartic form coefficients k_m, w(e) = 1 + sum k_m e^m."""
        if ('K', a) in self.cache: return self.cache[('K', a)]
        D = self.D; ms = monomials(D, 4)
        # target moments: c (dd+dd+dd), c = -1/(D+2); component for monomial alpha
        c = -1.0 / (D + 2)
        def target(m):
            if any(k % 2 for k in m): return 0.0
            # e.g. (4,0): 3c, (2,2): c  -> product of (k-1)!! over axes * c
            p = 1.0
            for k in m: p *= {0: 1, 2: 1, 4: 3}[k]
            return p * c
        N = [[0.0] * len(ms) for _ in ms]; rhs = [target(m) for m in ms]
        for j, r, rn in self.nb[a]:
            gg = self.g(rn) * rn ** 4; e = scl(1.0 / rn, r)
            ph = [mono(e, m) for m in ms]
            for i in range(len(ms)):
                rhs[i] -= gg * ph[i]
                for k in range(len(ms)): N[i][k] += gg * ph[i] * ph[k]
        kk = solve(N, rhs); self.cache[('K', a)] = (ms, kk); return ms, kk

    def w(self, a, e):
        ms, kk = self.K(a); return 1.0 + sum(k * mono(e, m) for k, m in zip(kk, ms))

    def G(self, a, v):
        key = ('G', a, id(v))
        if key in self.cache: return self.cache[key]
        D = self.D; La = self.L(a); G = [[0.0] * D for _ in range(D)]
        for j, r, rn in self.nb[a]:
            gw = matvec(La, scl(self.F(rn), r)); dv = sub(v[j], v[a])
            for i in range(D):
                for k in range(D): G[i][k] += dv[i] * gw[k]
        self.cache[key] = G; return G

    # ---- operators -------------------------------------------------------
    def cleary(self, a, v, xi, weight=None, radial=None, BL=False):
        acc = [0.0] * self.D
        for j, r, rn in self.nb[a]:
            vab = sub(v[a], v[j]); gg = self.g(rn)
            if radial: gg *= radial(rn)
            if weight == 'R4':
                e = scl(1.0 / rn, r); gg *= 0.5 * (self.w(a, e) + self.w(j, e))
            if BL:
                Lm = [[0.5 * (p + q) for p, q in zip(ra, rb)] for ra, rb in zip(self.L(a), self.L(j))]
                dirv = matvec(Lm, r)
            else:
                dirv = r
            acc = add(acc, scl(xi * 2.0 * gg * dot(vab, r), dirv))
        return acc

    def morris(self, a, v, xi):
        acc = [0.0] * self.D
        for j, r, rn in self.nb[a]:
            acc = add(acc, scl(xi * 2.0 * self.g(rn) * rn * rn, sub(v[a], v[j])))
        return acc

    def tau(self, a, v):
        G = self.G(a, v); D = self.D; tr = sum(G[i][i] for i in range(D))
        return [[G[i][k] + G[k][i] + (tr if i == k else 0.0) for k in range(D)] for i in range(D)]

    def twopass(self, a, v, kappa=0.0):
        D = self.D; acc = [0.0] * D; ta = self.tau(a, v); La = self.L(a)
        for j, r, rn in self.nb[a]:
            tb = self.tau(j, v); Lb = self.L(j); gw = scl(self.F(rn), r)
            acc = add(acc, add(matvec(ta, matvec(La, gw)), matvec(tb, matvec(Lb, gw))))
            if kappa:
                Gm = [[0.5 * (p + q) for p, q in zip(ra, rb)] for ra, rb in zip(self.G(a, v), self.G(j, v))]
                d = sub(sub(v[a], v[j]), matvec(Gm, r))
                acc = add(acc, scl(kappa * (D + 2) * 2.0 * self.g(rn) * dot(d, r), r))
        return acc

def lattice_sum(D, h, term):
    F = kernel(D, h); e2 = ETA * h * h; R = int(math.ceil(2 * h)); s = 0.0
    for o in itertools.product(range(-R, R + 1), repeat=D):
        rn = math.sqrt(dot(o, o))
        if 0 < rn < 2 * h: s += term(o, rn, F(rn) / (rn * rn + e2))
    return s

def xi_cleary(D, h, radial=None):
    rad = radial or (lambda rn: 1.0)
    return -1.0 / lattice_sum(D, h, lambda s, rn, g: s[0] ** 2 * s[1] ** 2 * g * rad(rn))

def xi_morris(D, h):
    return -1.0 / lattice_sum(D, h, lambda s, rn, g: s[0] ** 2 * rn * rn * g)

def aniso(D, h, c):
    rad = lambda rn: 1.0 + c * (rn / h) ** 2
    A = lattice_sum(D, h, lambda s, rn, g: s[0] ** 4 * g * rad(rn))
    B = lattice_sum(D, h, lambda s, rn, g: s[0] ** 2 * s[1] ** 2 * g * rad(rn))
    return A - 3 * B

def fit_radial(D, h):
    lo, hi = -0.99, 10.0
    flo = aniso(D, h, lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi); fm = aniso(D, h, mid)
        if (fm > 0) == (flo > 0): lo, flo = mid, fm
        else: hi = mid
    return 0.5 * (lo + hi)

def directions(D):
    if D == 2:
        out = []
        for deg in (0.0, 22.5, 45.0):
            t = math.radians(deg)
            out.append((f"{deg:4.1f}deg", [math.cos(t), math.sin(t)], [-math.sin(t), math.cos(t)]))
        return out
    s2, s3, s6 = math.sqrt(2), math.sqrt(3), math.sqrt(6)
    return [("axis    ", [1, 0, 0], [0, 1, 0]),
            ("face-45 ", [1 / s2, 1 / s2, 0], [-1 / s2, 1 / s2, 0]),
            ("body-dia", [1 / s3, 1 / s3, 1 / s3], [1 / s2, -1 / s2, 0]),
            ("face-22 ", [math.cos(math.pi / 8), math.sin(math.pi / 8), 0], [0, 0, 1])]

def field(cloud, npar, nperp):
    return [scl(dot(nperp, x) ** 2, npar) for x in cloud.x]

def operators(D, h, cloud):
    xc = xi_cleary(D, h); xm = xi_morris(D, h)
    c = fit_radial(D, h); rad = lambda rn: 1.0 + c * (rn / h) ** 2
    xr = xi_cleary(D, h, rad)
    ops = [("cleary_cal", lambda a, v: cloud.cleary(a, v, xc)),
           ("cleary_D+2", lambda a, v: cloud.cleary(a, v, D + 2.0)),
           ("morris", lambda a, v: cloud.morris(a, v, xm)),
           ("BL_cleary", lambda a, v: cloud.cleary(a, v, D + 2.0, BL=True))]
    if D == 3:
        # 5/6 Morris + 1/6 Cleary (continuum weights), normalised on axis below
        ops.append(("ER3D", lambda a, v: add(scl(5 / 6, cloud.morris(a, v, xm)), scl(1 / 6, cloud.cleary(a, v, xc)))))
    ops += [(f"radial c={c:+.3f}", lambda a, v: cloud.cleary(a, v, xr, radial=rad)),
            ("R4", lambda a, v: cloud.cleary(a, v, D + 2.0, weight='R4')),
            ("TP", lambda a, v: cloud.twopass(a, v)),
            ("TP+stab", lambda a, v: cloud.twopass(a, v, kappa=0.5))]
    return ops, xc, xm

def lattice_table(D, h):
    n = int(math.ceil(2 * h)) * 2 + 1 if D == 2 else int(math.ceil(2 * h)) * 2
    cl = Cloud(D, h, n)
    a0 = cl.idx[tuple([0] * D)]
    ops, xc, xm = operators(D, h, cl)
    dirs = directions(D)
    print(f"\n== {D}D lattice, h = {h} dx: xi_lat = {xc:.4f}, xi_M = {xm:.4f}; "
          f"ratio = a.n_par/2 (cross = a.n_perp/2) ==")
    print(f"{'operator':18s}" + "".join(f"{d[0]:>20s}" for d in dirs))
    fields = [field(cl, npar, nperp) for _, npar, nperp in dirs]
    for name, op in ops:
        row = []
        for (lab, npar, nperp), v in zip(dirs, fields):
            acc = op(a0, v); row.append((dot(acc, npar) / 2, dot(acc, nperp) / 2))
        if name == "ER3D":
            s = row[0][0]; row = [(p / s, q / s) for p, q in row]
        print(f"{name:18s}" + "".join(f"   {p:7.4f} ({q:+.4f})" for p, q in row))
    # R4 weights on the lattice shells
    ms, kk = cl.K(a0)
    ws = sorted({round(cl.w(a0, scl(1 / rn, r)), 4) for j, r, rn in cl.nb[a0]})
    print(f"R4 pair weights on this lattice: min {ws[0]}, max {ws[-1]}")
    # checkerboard mode (-1)^{sum i} e_x: damping rate -a_x/v_x at the centre
    v = [[(-1.0) ** sum(k) if i == 0 else 0.0 for i in range(D)] for k in cl.keys]
    rates = {name: -op(a0, v)[0] / v[a0][0] for name, op in ops if name in ("cleary_cal", "R4", "TP", "TP+stab", "morris")}
    print("checkerboard damping rate (nu/dx^2 units): " + ", ".join(f"{k} {r:.3f}" for k, r in rates.items()))
    # The stripe mode (-1)^{i_x} e_x, k = (pi, 0): the fastest for eq 4 on the
    # lattice (sph_fluid::viscosity::lattice_viscous_rate scans every k).
    v = [[(-1.0) ** k[0] if i == 0 else 0.0 for i in range(D)] for k in cl.keys]
    rates = {name: -op(a0, v)[0] / v[a0][0] for name, op in ops if name in ("cleary_cal", "R4", "TP", "TP+stab", "morris")}
    print("stripe (pi, 0) damping rate (nu/dx^2 units): " + ", ".join(f"{k} {r:.3f}" for k, r in rates.items()))

def jitter_table(D, h, jit, nsamp=25, seed=7):
    n = 9 if D == 2 else 6
    cl = Cloud(D, h, n, jitter=jit, seed=seed)
    ops, xc, xm = operators(D, h, cl)
    inner = [k for k, c in enumerate(cl.keys) if max(abs(ci) for ci in c) <= (2 if D == 2 else 1)]
    dirs = directions(D)[::2] if D == 2 else directions(D)[:2]
    print(f"\n-- {D}D jittered lattice (+-{jit} dx uniform), h = {h}: mean / sd over {len(inner)} particles --")
    print(f"{'operator':18s}" + "".join(f"{d[0]:>22s}" for d in dirs))
    fields = [field(cl, npar, nperp) for _, npar, nperp in dirs]
    for name, op in ops:
        if name == "ER3D": continue
        cells = []
        for (lab, npar, nperp), v in zip(dirs, fields):
            vals = [dot(op(a, v), npar) / 2 for a in inner]
            m = sum(vals) / len(vals); sd = math.sqrt(sum((x - m) ** 2 for x in vals) / len(vals))
            cells.append(f"   {m:7.3f} +- {sd:6.3f}  ")
        print(f"{name:18s}" + "".join(cells))
    wmin = min(cl.w(a, scl(1 / rn, r)) for a in inner for j, r, rn in cl.nb[a])
    wmax = max(cl.w(a, scl(1 / rn, r)) for a in inner for j, r, rn in cl.nb[a])
    print(f"R4 weights: min {wmin:.3f} max {wmax:.3f}")

def half_space(D, h):
    """Free surface: particle a at the top row of a half-lattice (y <= 0)."""
    n = int(math.ceil(2 * h)) * 2 + 1
    cl = Cloud(D, h, n)
    keep = {k for k, c in enumerate(cl.keys) if c[1] <= 0}
    cl.nb = [[(j, r, rn) for j, r, rn in lst if j in keep] for lst in cl.nb]
    a0 = cl.idx[tuple([0] * D)]
    ms, kk = cl.K(a0)
    ws = [cl.w(a0, scl(1 / rn, r)) for j, r, rn in cl.nb[a0]]
    print(f"\nfree surface ({D}D, h={h}): R4 weights at the top row span {min(ws):.3f}..{max(ws):.3f}"
          f" (bulk 1 +- small); Shepard-type cut-off advised")

if __name__ == "__main__":
    for h in (1.3, 2.0):
        lattice_table(2, h)
    lattice_table(3, 1.3)
    jitter_table(2, 1.3, 0.1)
    jitter_table(2, 1.3, 0.25)
    half_space(2, 1.3)
