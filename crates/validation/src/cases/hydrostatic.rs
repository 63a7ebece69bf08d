//! Hydrostatic tank: after settling, the pressure at the bottom is rho0 g H
//! (REFERENCE.md), within 2 %, and no particle is lost through the walls.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

pub const CASE_2D: Case = Case {
    name: "hydrostatic_2d",
    order: false,
    full_only: false,
    run: |quick| run::<2>(quick),
};

pub const CASE_3D: Case = Case {
    name: "hydrostatic_3d",
    order: false,
    full_only: true,
    run: |quick| run::<3>(quick),
};

const METRIC: &str = "rel. error of bottom-row pressure vs rho0 g (H - z)";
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

fn run<const D: usize>(quick: bool) -> Vec<Row> {
    let name = if D == 2 { CASE_2D.name } else { CASE_3D.name };
    let depth = 0.2;
    let width = if D == 2 { 0.2 } else { 0.1 };
    let ladder: &[f64] = match (D, quick) {
        (2, true) => &[0.01, 0.005],
        (2, false) => &[0.01, 0.005, 0.0025],
        _ => &[0.01, 0.005],
    };
    let settle = 0.5; // s: ~20 acoustic crossings of the depth at c0 = 10 sqrt(2 g H)
    ladder
        .iter()
        .map(|&dx| {
            let started = Instant::now();
            let mut sim = match util::composition::<D>(&scene(D, dx, depth, width), "hydrostatic.toml") {
                Ok(s) => s,
                Err(e) => return failed(name, dx, METRIC, TOLERANCE, e),
            };
            if let Err(e) = sim.initialise().map_err(|e| e.to_string()).and_then(|_| util::run_until(&mut sim, settle, |_| {})) {
                return failed(name, dx, METRIC, TOLERANCE, e);
            }
            let p = &sim.fluid.particles;
            let fluid: Vec<usize> = (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid).collect();
            let inside = fluid
                .iter()
                .filter(|&&a| (0..D).all(|ax| p.position[a][ax] > 0.0 && (ax == 1 || p.position[a][ax] < width)))
                .count();
            let bottom: Vec<usize> = fluid.iter().copied().filter(|&a| p.position[a][1] < dx).collect();
            let z = bottom.iter().map(|&a| p.position[a][1]).sum::<f64>() / bottom.len() as f64;
            let pressure = bottom.iter().map(|&a| p.pressure[a]).sum::<f64>() / bottom.len() as f64;
            let expect = 2800.0 * 9.81 * (depth - z);
            let lost = fluid.len() - inside;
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
                format!("p_bottom = {pressure:.1} Pa vs {expect:.1} Pa at z = {z:.4} m after {settle} s; {lost} particles outside the tank"),
            )
        })
        .collect()
}
