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
//! ladder and fail there; the quick one runs at h = 2 dx. Morris's operator
//! (isotropic, but its pair force lies along v_ab, not r_ab, so it does not
//! conserve angular momentum) put the disc's torque 40 % low and broke the
//! torque balance by 64 %: it is not for bodies that turn.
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
    order: false,
    full_only: false,
    run,
};

const METRIC_T: &str = "|T - T_couette| / |T_couette| (disc in a ring)";
const METRIC_B: &str = "|T_disc + T_ring| / |T_disc| (torque balance)";
const TOLERANCE_T: f64 = 0.05;
const TOLERANCE_B: f64 = 0.01;

fn run(quick: bool) -> Vec<Row> {
    // R1 / dx, h / dx
    let rungs: &[(f64, f64)] = if quick {
        &[(10.0, 2.0)]
    } else {
        &[(10.0, 1.3), (20.0, 1.3), (10.0, 2.0), (20.0, 2.0)]
    };
    rungs
        .iter()
        .flat_map(|&(per_radius, h)| couette(per_radius, h))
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

fn couette(per_radius: f64, smoothing: f64) -> Vec<Row> {
    let name = CASE.name;
    let r1 = 0.01;
    let r2 = 2.0 * r1;
    let dx = r1 / per_radius;
    let (rho, mu, omega) = (1000.0, 1.0, 2.0);
    let nu = mu / rho;
    // Ring thick enough that no kernel reaches through it.
    let r3 = r2 + (2.0 * smoothing + 2.0).ceil() * dx;
    let half = r3 + (2.0 * smoothing + 2.0).ceil() * dx;
    let t_relax = (r2 - r1).powi(2) / (PI * PI * nu);
    let t_end = 8.0 * t_relax;
    let t_avg = 5.0 * t_relax;
    // c0 = 50 x the disc's rim speed: pressure waves cross the gap many
    // times per viscous time, and density errors stay ~4e-4.
    let c0 = 50.0 * omega * r1;
    let c = half;
    let src = format!(
        r#"name = "pellet_torque"
dimension = 2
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
lo = [0.0, 0.0]
hi = [{w}, {w}]
[tank]
lo = [0.0, 0.0]
hi = [{w}, {w}]
[[pellet]]
material = "solid"
shape = {{ kind = "ball", radius = {r1} }}
position = [{c}, {c}]
angular_velocity = {omega}
motion = "prescribed"
[[pellet]]
material = "solid"
shape = {ring}
position = [{c}, {c}]
motion = "prescribed"
"#,
        w = 2.0 * half,
        ring = ring_shape(r2, r3, 64),
    );
    let res = format!("R1/dx = {per_radius}, h = {smoothing} dx");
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

#[cfg(test)]
mod tests {
    #[test]
    fn the_ring_is_a_closed_band_of_quadrilaterals() {
        let s = super::ring_shape(1.0, 1.5, 8);
        assert_eq!(s.matches("polygon").count(), 8);
        assert!(s.starts_with("{ kind = \"compound\""));
    }
}
