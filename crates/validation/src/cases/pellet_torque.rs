//! The bath's torque on a turning body (docs/references.md, "Pellets").
//!
//! Circular Couette flow, 2D: a disc of radius R1 turned at a prescribed
//! Omega inside a concentric, fixed ring of inner radius R2, the gap filled
//! with a viscous bath, no gravity. The steady flow is
//! u_theta = A r + B / r with B = Omega R1^2 R2^2 / (R2^2 - R1^2), the shear
//! stress at r is -2 mu B / r^2, so the torque per unit length on the disc
//! is -4 pi mu Omega R1^2 R2^2 / (R2^2 - R1^2) and the ring takes its
//! negative (Landau & Lifshitz, Fluid Mechanics, section 18, problem 2).
//!
//! Both solids are prescribed pellets (`motion = "prescribed"`): the disc a
//! ball, the ring a compound of 64 quadrilaterals, each sampled on the
//! bath's lattice, so their surfaces are staircases. The radii in the
//! reference are the sampled ones, from the areas: R1 = sqrt(N_disc dx^2 /
//! pi), R2 = sqrt(R1^2 + N_gap dx^2 / pi) with N_gap the bath particles in
//! the gap (the volume each solid takes up on the lattice); with the nominal
//! radii instead the reference moves by less than 1 % at R1 = 10 dx, stated
//! in the note. Re = Omega R1 (R2 - R1) / nu = 0.2: creeping flow. The run
//! lasts 8 viscous times (R2 - R1)^2 / (pi^2 nu) of the gap's slowest mode,
//! and the torques are averaged over the last 3 (the transient is then
//! below e^-5 of the start).
//!
//! Cleary's operator (the default) at h = 1.3 dx: its lattice calibration
//! makes shear along a lattice axis exact, and the operator's lattice sums
//! need a factor 32 % smaller for shear along the diagonal (9.27 against
//! 7.04 in the units of `lattice_viscous_factor`'s sum, cubic spline; 4.7 %
//! at h = 2 dx), so a flow that shears in every direction, as around a
//! turning disc, is too viscous: the disc's torque came out 12 % high at
//! R1 = 10 dx and 14 % at 20 dx (not a resolution error), and 2.9 % / 1.8 %
//! with the continuum factor xi = 4 (measured). Those rows are in the full
//! ladder and fail there; the quick ladder's Cleary rows run at h = 2 dx.
//! Morris's operator
//! (isotropic, but its pair force lies along v_ab, not r_ab, so it does not
//! conserve angular momentum) put the disc's torque 40 % low and broke the
//! torque balance by 64 %: it is not for bodies that turn.
//!
//! The isotropic Cleary operator (`viscous_operator = "cleary_isotropic"`,
//! `sph_fluid::viscosity_isotropic`: a central pair weight that makes the
//! fourth moment isotropic, xi = D + 2) removes that anisotropy and keeps
//! angular momentum: at h = 1.3 dx the disc's torque came out 1.9 % low at
//! R1 = 10 dx and 0.84 % at 20 dx, balance 0.42 % and 0.38 % (2026-12-24).
//! Its R1 = 10 dx, h = 1.3 dx row is the quick ladder's second rung. With
//! Wendland C2 at h = 2 dx (the default kernel there) the balance failed,
//! 23 % with Cleary's operator and 7.4 % with the isotropic one, until
//! 2026-12-24: the viscous step, set by the diffusion number alone, was
//! past the scheme's stability bound for that kernel (lambda dt = 1.05 for
//! the lattice's fastest mode, `sph_fluid::viscosity::VISCOUS_STABILITY`),
//! and the still bath outside the ring grew from 4e-8 m/s at 4 ms to the
//! rim speed by 60 ms, its kinetic energy as large as the gap's; the ring
//! took its drag. At 0.8 of the stable step: Cleary 0.88 % (balance
//! 0.29 %), isotropic 2.7 % low (0.42 %); both pass, and the Cleary row is
//! the quick ladder's third rung.
//!
//! Rows: the disc's torque against the analytic value, within 5 % (the
//! issue's criterion); and the balance of the disc's and the ring's torques,
//! |T_disc + T_ring| / |T_disc|, within 1 % (in a steady flow the bath's
//! angular momentum is constant, so the solids' torques cancel: a failing
//! row means the fluid-solid force is not a pairwise exchange, or the flow
//! is not steady).

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::f64::consts::PI;
use std::time::Instant;

/// The disc in a ring: the bath's torque against circular Couette flow.
pub const CASE: Case = Case {
    name: "pellet_torque_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC_T: &str = "|T - T_couette| / |T_couette| (disc in a ring)";
const METRIC_B: &str = "|T_disc + T_ring| / |T_disc| (torque balance)";
const TOLERANCE_T: f64 = 0.05;
const TOLERANCE_B: f64 = 0.01;

fn run(quick: bool) -> Vec<Row> {
    // R1 / dx, h / dx, kernel, operator. Wendland C2 is the default kernel
    // at h = 2 dx; its rung failed the balance until the viscous step kept
    // to the operator's stability bound (module comment).
    let cubic = "cubic_spline";
    let (cleary, isotropic) = ("cleary", "cleary_isotropic");
    let rungs: &[(f64, f64, &str, &str)] = if quick {
        &[
            (10.0, 2.0, cubic, cleary),
            (10.0, 1.3, cubic, isotropic),
            (10.0, 2.0, "wendland_c2", cleary),
        ]
    } else {
        &[
            (10.0, 1.3, cubic, cleary),
            (20.0, 1.3, cubic, cleary),
            (10.0, 2.0, cubic, cleary),
            (20.0, 2.0, cubic, cleary),
            (10.0, 2.0, "wendland_c2", cleary),
            (10.0, 1.3, cubic, isotropic),
            (20.0, 1.3, cubic, isotropic),
            (10.0, 2.0, "wendland_c2", isotropic),
        ]
    };
    rungs
        .iter()
        .flat_map(|&(per_radius, h, kernel, operator)| couette(per_radius, h, kernel, operator))
        .collect()
}

/// The ring between radii `r_in` and `r_out` as a compound of `n`
/// quadrilaterals, in the TOML of a `shape` key.
fn ring_shape(r_in: f64, r_out: f64, n: usize) -> String {
    let parts: Vec<String> = (0..n)
        .map(|i| {
            let (a0, a1) = (
                2.0 * PI * i as f64 / n as f64,
                2.0 * PI * (i + 1) as f64 / n as f64,
            );
            let v = |r: f64, a: f64| format!("[{:.12}, {:.12}]", r * a.cos(), r * a.sin());
            format!(
                "{{ kind = \"polygon\", vertices = [{}, {}, {}, {}] }}",
                v(r_in, a0),
                v(r_out, a0),
                v(r_out, a1),
                v(r_in, a1)
            )
        })
        .collect();
    format!("{{ kind = \"compound\", parts = [{}] }}", parts.join(", "))
}

/// The set-up both torque cases share: a ball of radius `r1` turned at
/// `omega` inside a fixed solid of inner radius r2 = 2 r1, the gap filled
/// with a viscous bath, no gravity, in a closed box.
#[derive(Clone, Copy)]
struct Gap {
    r1: f64,
    r2: f64,
    /// Outer radius of the fixed solid, m: thick enough that no kernel
    /// reaches through it.
    r3: f64,
    dx: f64,
    smoothing: f64,
    rho: f64,
    mu: f64,
    omega: f64,
    /// Half the box's side, m.
    half: f64,
    /// 8 viscous times (R2 - R1)^2 / (pi^2 nu) of the gap's slowest mode, s.
    t_end: f64,
    /// The torques are averaged from here on (5 viscous times), s.
    t_avg: f64,
}

impl Gap {
    fn new(r1: f64, per_radius: f64, smoothing: f64) -> Self {
        let r2 = 2.0 * r1;
        let dx = r1 / per_radius;
        let (rho, mu, omega) = (1000.0, 1.0, 2.0);
        let layers = (2.0 * smoothing + 2.0).ceil() * dx;
        let t_relax = (r2 - r1).powi(2) / (PI * PI * mu / rho);
        Self {
            r1,
            r2,
            r3: r2 + layers,
            dx,
            smoothing,
            rho,
            mu,
            omega,
            half: r2 + 2.0 * layers,
            t_end: 8.0 * t_relax,
            t_avg: 5.0 * t_relax,
        }
    }

    /// The scene in `dim` dimensions with the fixed solid's `shape` (TOML);
    /// the turning ball and the solid are prescribed pellets centred in the
    /// box. c0 = 50 x the rim speed: pressure waves cross the gap many times
    /// per viscous time, and density errors stay ~4e-4.
    fn scene(&self, dim: usize, shape: &str) -> String {
        let Self {
            r1,
            dx,
            smoothing,
            rho,
            mu,
            omega,
            half,
            t_end,
            ..
        } = *self;
        let c0 = 50.0 * omega * r1;
        let vector = |x: f64| format!("[{}]", vec![x.to_string(); dim].join(", "));
        let (lo, hi, centre) = (vector(0.0), vector(2.0 * half), vector(half));
        let spin = if dim == 2 {
            omega.to_string()
        } else {
            format!("[0.0, 0.0, {omega}]")
        };
        format!(
            r#"name = "pellet_torque"
dimension = {dim}
[particles]
spacing = {dx}
smoothing_ratio = {smoothing}
[time]
end = {t_end}
[[material]]
name = "bath"
density = {rho}
viscosity = {mu}
sound_speed = {c0}
[[material]]
name = "solid"
density = {rho}
viscosity = {mu}
sound_speed = {c0}
[[fluid_block]]
material = "bath"
lo = {lo}
hi = {hi}
[tank]
lo = {lo}
hi = {hi}
[[pellet]]
material = "solid"
shape = {{ kind = "ball", radius = {r1} }}
position = {centre}
angular_velocity = {spin}
motion = "prescribed"
[[pellet]]
material = "solid"
shape = {shape}
position = {centre}
motion = "prescribed"
"#
        )
    }
}

/// `scene` with the viscous operator `operator` (the scene format's name).
fn with_operator(scene: &str, operator: &str) -> String {
    format!("{scene}[physics]\nviscous_operator = \"{operator}\"\n")
}

fn couette(per_radius: f64, smoothing: f64, kernel: &str, operator: &str) -> Vec<Row> {
    let name = CASE.name;
    let r1 = 0.01;
    let g = Gap::new(r1, per_radius, smoothing);
    let Gap {
        r2,
        r3,
        dx,
        mu,
        omega,
        t_end,
        t_avg,
        ..
    } = g;
    let src = with_operator(
        &util::with_kernel(&g.scene(2, &ring_shape(r2, r3, 64)), kernel),
        operator,
    );
    let res = format!("R1/dx = {per_radius}, h = {smoothing} dx, {kernel}, {operator}");
    let fail = |e: String| {
        vec![
            failed(name, dx, METRIC_T, TOLERANCE_T, format!("{res}: {e}")),
            failed(name, dx, METRIC_B, TOLERANCE_B, format!("{res}: {e}")),
        ]
    };
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&src, "pellet_torque.toml") {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let (disc, gap) = {
        let p = &sim.fluid.particles;
        let Some(b) = util::pellet_body(&sim, 0) else {
            return fail("the disc is missing".into());
        };
        let mid = 0.5 * (r2 + r3);
        let gap = (0..p.len())
            .filter(|&a| {
                p.kind[a] == sph_fluid::ParticleKind::Fluid
                    && (p.position[a] - b.position).norm() < mid
            })
            .count();
        (b.offsets.len(), gap)
    };
    let cell = dx * dx;
    let r1s = (disc as f64 * cell / PI).sqrt();
    let r2s = (r1s * r1s + gap as f64 * cell / PI).sqrt();
    let couette = |a: f64, b: f64| 4.0 * PI * mu * omega * a * a * b * b / (b * b - a * a);
    let reference = couette(r1s, r2s);
    let nominal = couette(r1, r2);
    let (mut t_disc, mut t_ring, mut n) = (0.0, 0.0, 0usize);
    let r = util::run_until(&mut sim, t_end, |sim| {
        if sim.fluid.time < t_avg {
            return;
        }
        if let (Some(d), Some(g)) = (util::pellet_body(sim, 0), util::pellet_body(sim, 1)) {
            t_disc += d.fluid_torque;
            t_ring += g.fluid_torque;
            n += 1;
        }
    });
    if let Err(e) = r {
        return fail(e);
    }
    let (t_disc, t_ring) = (t_disc / n.max(1) as f64, t_ring / n.max(1) as f64);
    let wall = started.elapsed().as_secs_f64();
    let particles = sim.fluid.particles.len();
    let steps = sim.fluid.step;
    // The disc turns anticlockwise: the bath's torque on it is clockwise.
    let error = (-t_disc - reference).abs() / reference;
    let balance = (t_disc + t_ring).abs() / t_disc.abs().max(f64::MIN_POSITIVE);
    vec![
        row(
            name,
            dx,
            particles,
            steps,
            wall,
            METRIC_T,
            error,
            TOLERANCE_T,
            format!(
                "{res}: T_disc = {t_disc:.5e} N m/m vs -{reference:.5e} (sampled radii R1 = {r1s:.5} m, \
                 R2 = {r2s:.5} m; nominal radii give {nominal:.5e}), mean of {n} steps over t {t_avg:.3}-{t_end:.3} s"
            ),
        ),
        row(
            name,
            dx,
            particles,
            steps,
            wall,
            METRIC_B,
            balance,
            TOLERANCE_B,
            format!("{res}: T_disc = {t_disc:.5e}, T_ring = {t_ring:.5e} N m/m"),
        ),
    ]
}

/// The sphere in a spherical shell: the bath's torque against the
/// concentric-spheres flow (3D, full ladder).
pub const CASE_3D: Case = Case {
    name: "pellet_torque_3d",
    order: None,
    full_only: true,
    run: run_3d,
};

const METRIC_T3: &str = "|T - T_spheres| / |T_spheres| (sphere in a shell)";

/// A sphere of radius R1 turning at Omega inside a fixed concentric shell
/// of inner radius R2: creeping flow u_phi = (A r + B / r^2) sin(theta),
/// torque 8 pi mu Omega R1^3 R2^3 / (R2^3 - R1^3) (Landau & Lifshitz,
/// Fluid Mechanics, section 20, problem 2; R2 -> infinity gives Kirchhoff's
/// 8 pi mu R^3 Omega). The shell is a prescribed pellet, a closed mesh of
/// two icospheres (the inner one wound inwards), written to a temporary
/// OBJ file; the radii are the sampled volumes' radii. Rows at R1 = 6 dx,
/// h = 2 dx and 1.3 dx with Cleary's operator and at 1.3 dx with the
/// isotropic one, within 5 %. Measured: 5.5 % low at 2 dx, 5.7 % high at
/// 1.3 dx (Cleary's anisotropy, as in 2D): both fail; 175,616 and 110,592
/// particles, 196 s and 143 s on an idle machine. The isotropic operator at
/// 1.3 dx: 4.0 % low, passes (277 steps against 310: its xi = D + 2 allows
/// a longer viscous step). At 0.8 of the operator's stable step (the
/// viscous step's fix, 2026-12-24) the same three errors to 0.01 % (5.53,
/// 5.72 and 3.99 %) in 126, 386 and 345 steps.
fn run_3d(_quick: bool) -> Vec<Row> {
    [(2.0, "cleary"), (1.3, "cleary"), (1.3, "cleary_isotropic")]
        .iter()
        .flat_map(|&(h, operator)| spheres(6.0, h, operator))
        .collect()
}

/// An icosphere of `level` subdivisions: unit vertices and outward triangles.
fn icosphere(level: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .to_vec();
    let norm = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    v.iter_mut().for_each(|p| *p = norm(*p));
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid = std::collections::HashMap::<(u32, u32), u32>::new();
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<[f64; 3]>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (v[a as usize], v[b as usize]);
                v.push(norm([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                (v.len() - 1) as u32
            })
        };
        for [a, b, c] in f {
            let ab = midpoint(a, b, &mut v);
            let bc = midpoint(b, c, &mut v);
            let ca = midpoint(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    (v, f)
}

/// OBJ text of the shell between radii `r_in` and `r_out`.
fn shell_obj(r_in: f64, r_out: f64) -> String {
    let (v, f) = icosphere(3);
    let n = v.len() as u32;
    let mut s = String::new();
    for r in [r_out, r_in] {
        for p in &v {
            s += &format!("v {:.12} {:.12} {:.12}\n", r * p[0], r * p[1], r * p[2]);
        }
    }
    for t in &f {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    // The inner surface faces the cavity: wound the other way.
    for t in &f {
        s += &format!("f {} {} {}\n", t[0] + 1 + n, t[2] + 1 + n, t[1] + 1 + n);
    }
    s
}

fn spheres(per_radius: f64, smoothing: f64, operator: &str) -> Vec<Row> {
    let name = CASE_3D.name;
    let r1 = 0.006;
    let g = Gap::new(r1, per_radius, smoothing);
    let Gap {
        r2,
        r3,
        dx,
        mu,
        omega,
        t_end,
        t_avg,
        ..
    } = g;
    let res = format!("R1/dx = {per_radius}, h = {smoothing} dx, {operator}");
    let fail = |e: String| {
        vec![failed(
            name,
            dx,
            METRIC_T3,
            TOLERANCE_T,
            format!("{res}: {e}"),
        )]
    };
    let obj = std::env::temp_dir().join(format!(
        "pyro_torque_shell_{}_{}_{operator}.obj",
        std::process::id(),
        (smoothing * 10.0) as u32
    ));
    if let Err(e) = std::fs::write(&obj, shell_obj(r2, r3)) {
        return fail(format!("cannot write {}: {e}", obj.display()));
    }
    // The cubic spline at both h, as measured before Wendland C2 became the
    // default at h >= 1.5 dx.
    let src = with_operator(
        &util::with_kernel(
            &g.scene(
                3,
                &format!("{{ kind = \"mesh\", file = \"{}\" }}", obj.display()),
            ),
            "cubic_spline",
        ),
        operator,
    );
    let started = Instant::now();
    let built = util::initialised::<3>(&src, "pellet_torque_3d.toml");
    let _ = std::fs::remove_file(&obj);
    let mut sim = match built {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let (disc, gap) = {
        let p = &sim.fluid.particles;
        let Some(b) = util::pellet_body(&sim, 0) else {
            return fail("the sphere is missing".into());
        };
        let mid = 0.5 * (r2 + r3);
        let gap = (0..p.len())
            .filter(|&a| {
                p.kind[a] == sph_fluid::ParticleKind::Fluid
                    && (p.position[a] - b.position).norm() < mid
            })
            .count();
        (b.offsets.len(), gap)
    };
    let cell = dx * dx * dx;
    let cube = |n: f64| (3.0 * n * cell / (4.0 * PI)).cbrt();
    let r1s = cube(disc as f64);
    let r2s = (r1s.powi(3) + cube(gap as f64).powi(3)).cbrt();
    let spheres =
        |a: f64, b: f64| 8.0 * PI * mu * omega * a.powi(3) * b.powi(3) / (b.powi(3) - a.powi(3));
    let reference = spheres(r1s, r2s);
    let (mut torque, mut n) = (0.0, 0usize);
    let r = util::run_until(&mut sim, t_end, |sim| {
        if sim.fluid.time < t_avg {
            return;
        }
        if let Some(d) = util::pellet_body(sim, 0) {
            torque += d.fluid_torque[2];
            n += 1;
        }
    });
    if let Err(e) = r {
        return fail(e);
    }
    let torque = torque / n.max(1) as f64;
    vec![row(
        name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_T3,
        (-torque - reference).abs() / reference,
        TOLERANCE_T,
        format!(
            "{res}: T_z = {torque:.5e} N m vs -{reference:.5e} (sampled R1 = {r1s:.5} m, R2 = {r2s:.5} m; \
             nominal radii give {:.5e}), mean of {n} steps over t {t_avg:.4}-{t_end:.4} s",
            spheres(r1, r2)
        ),
    )]
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shell_is_a_closed_mesh_with_a_cavity() {
        use rigid_pellets::{ShapeDim, ShapeSpec, parse_obj};
        use sph_fluid::Vector;
        use sph_kernels::Space;
        let (vertices, triangles) = parse_obj(&super::shell_obj(1.0, 1.5)).unwrap();
        let shape = <Space<3> as ShapeDim<3>>::build(&ShapeSpec::Mesh {
            vertices,
            triangles,
        })
        .unwrap();
        let inside = |x: f64, y: f64, z: f64| {
            <Space<3> as ShapeDim<3>>::contains(&shape, &Vector::<3>::new(x, y, z))
        };
        assert!(!inside(0.0, 0.0, 0.0) && !inside(0.5, 0.3, -0.2));
        assert!(inside(1.25, 0.0, 0.0) && inside(0.0, -0.8, 0.95));
        assert!(!inside(1.6, 0.0, 0.0));
    }

    #[test]
    fn the_ring_is_a_closed_band_of_quadrilaterals() {
        let s = super::ring_shape(1.0, 1.5, 8);
        assert_eq!(s.matches("polygon").count(), 8);
        assert!(s.starts_with("{ kind = \"compound\""));
    }
}
