//! Hydrostatic tank: after settling, the pressure at the bottom is rho0 g H
//! (docs/references.md), within 2 %, and no particle is lost through the walls.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use sph_kernels::by_dimension;
use std::time::Instant;

/// The 2D hydrostatic tank.
pub const CASE_2D: Case = Case {
    name: "hydrostatic_2d",
    order: None,
    full_only: false,
    run: |quick| run::<2>(quick),
};

/// The 3D hydrostatic tank (full ladder only).
pub const CASE_3D: Case = Case {
    name: "hydrostatic_3d",
    order: None,
    full_only: true,
    run: |quick| run::<3>(quick),
};

const METRIC: &str = "rel. error of interior bottom-row pressure vs rho0 g (H - z)";
/// The issue's bound: within 2 % of rho g H.
const TOLERANCE: f64 = 0.02;

fn scene(d: usize, dx: f64, depth: f64, width: f64) -> String {
    let c0 = 10.0 * (2.0 * 9.81 * depth).sqrt();
    let v = |x: f64, y: f64, z: f64| {
        if d == 2 {
            format!("[{x}, {y}]")
        } else {
            format!("[{x}, {y}, {z}]")
        }
    };
    format!(
        r#"name = "hydrostatic"
dimension = {d}
[particles]
spacing = {dx}
[physics]
gravity = {g}
[time]
end = 1.0
[output]
frames = false
[[material]]
name = "slag"
density = 2800.0
viscosity = 0.3
sound_speed = {c0}
[[fluid_block]]
material = "slag"
lo = {lo}
hi = {hi}
[tank]
lo = {lo}
hi = {top}
"#,
        g = v(0.0, -9.81, 0.0),
        lo = v(0.0, 0.0, 0.0),
        hi = v(width, depth, width),
        top = v(width, 1.5 * depth, width),
    )
}

fn run<const D: usize>(quick: bool) -> Vec<Row>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let name = by_dimension::<D, _>(CASE_2D, CASE_3D).name;
    let depth = 0.2;
    let width = by_dimension::<D, _>(0.2, 0.1);
    let ladder: &[f64] = match quick {
        true => &[0.01, 0.005],
        false => by_dimension::<D, &[f64]>(&[0.01, 0.005, 0.0025], &[0.01, 0.005]),
    };
    let settle = 0.5; // s: ~20 acoustic crossings of the depth at c0 = 10 sqrt(2 g H)
    ladder
        .iter()
        .map(|&dx| {
            let started = Instant::now();
            let mut sim = match util::composition::<D>(&util::plain_continuity(&scene(D, dx, depth, width)), "hydrostatic.toml") {
                Ok(s) => s,
                Err(e) => return failed(name, dx, METRIC, TOLERANCE, e),
            };
            // Settle, then average over the last fifth of the run: the
            // residual acoustic sloshing decays ever more slowly as the
            // numerical dissipation falls with dx.
            // The bottom row away from the side walls (one kernel support in):
            // in 3D the wall-pressure extrapolation overshoots along the
            // floor's edges and corners (all-row mean in the note).
            let support = 2.6 * dx;
            let bottom_state = |s: &pyro_driver::Scheme<D>, interior: bool| {
                let p = &s.fluid.particles;
                let away = |a: usize| (0..D).filter(|&ax| ax != 1).all(|ax| p.position[a][ax] > support && p.position[a][ax] < width - support);
                let bottom: Vec<usize> = (0..p.len())
                    .filter(|&a| p.kind[a] == ParticleKind::Fluid && p.position[a][1] < dx && (!interior || away(a)))
                    .collect();
                let n = bottom.len().max(1) as f64;
                (
                    bottom.iter().map(|&a| p.pressure[a]).sum::<f64>() / n,
                    bottom.iter().map(|&a| p.position[a][1]).sum::<f64>() / n,
                )
            };
            let (mut p_sum, mut z_sum, mut all_sum, mut samples) = (0.0, 0.0, 0.0, 0usize);
            if let Err(e) = pyro_driver::compiled::initialise(&mut sim)
                .map_err(|e| e.to_string())
                .and_then(|_| util::run_until(&mut sim, 0.8 * settle, |_| {}))
                .and_then(|_| {
                    util::run_until(&mut sim, settle, |s| {
                        let (pb, zb) = bottom_state(s, true);
                        p_sum += pb;
                        z_sum += zb;
                        all_sum += bottom_state(s, false).0;
                        samples += 1;
                    })
                })
            {
                return failed(name, dx, METRIC, TOLERANCE, e);
            }
            let p = &sim.fluid.particles;
            let fluid: Vec<usize> = (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid).collect();
            let inside = fluid
                .iter()
                .filter(|&&a| (0..D).all(|ax| p.position[a][ax] > 0.0 && (ax == 1 || p.position[a][ax] < width)))
                .count();
            let z = z_sum / samples.max(1) as f64;
            let pressure = p_sum / samples.max(1) as f64;
            let all_rows = all_sum / samples.max(1) as f64;
            let expect = 2800.0 * 9.81 * (depth - z);
            // A still bath never needs the wall guard: a put-back fails the row too.
            let guarded = sim.fluid.wall_guard_moves();
            let lost = fluid.len() - inside + guarded as usize;
            let error = if lost > 0 { f64::INFINITY } else { (pressure / expect - 1.0).abs() };
            row(
                name,
                dx,
                p.len(),
                sim.fluid.step,
                started.elapsed().as_secs_f64(),
                METRIC,
                error,
                TOLERANCE,
                format!(
                    "p_bottom = {pressure:.1} Pa vs {expect:.1} Pa at z = {z:.4} m averaged over {:.2}-{settle} s \
                     (whole bottom row incl. wall edges: {all_rows:.1} Pa); {} particles outside the tank, {guarded} wall-guard put-backs",
                    0.8 * settle,
                    fluid.len() - inside
                ),
            )
        })
        .collect()
}
