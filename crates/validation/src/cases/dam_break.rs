//! 2D dam break against Martin & Moyce (1952) (docs/references.md): a column a
//! wide and 2a high, tank 1.6 m x 0.8 m, a = 0.25 m; front Z* = x_front / a
//! against T* = t sqrt(2 g / a) up to T* = 3. Three measures per resolution:
//! mean |dZ*| against the experiment unshifted (<= 0.30) and with the
//! simulated clock delayed by dT* = 0.175 (<= 0.10), and the mean |dZ*|
//! against this code's finest resolution (self-convergence). The front is
//! the largest particle x plus dx/2 (a particle's own extent), so Z*(0) = 1.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use sph_kernels::by_dimension;
use std::time::Instant;

/// The 2D dam break against Martin & Moyce (1952).
pub const CASE: Case = Case {
    name: "dam_break_2d",
    order: None,
    full_only: false,
    run: |quick| run::<2>(quick),
};

/// The same column across a tank 0.2 m deep (walls front and back), full ladder only.
pub const CASE_3D: Case = Case {
    name: "dam_break_3d",
    order: None,
    full_only: true,
    run: |quick| run::<3>(quick),
};

/// Tank depth of the 3D case, m.
const DEPTH_3D: f64 = 0.2;

const T_EXP: [f64; 14] = [
    0.0, 0.41, 0.84, 1.19, 1.43, 1.63, 1.82, 1.97, 2.20, 2.32, 2.50, 2.64, 2.82, 2.96,
];
const Z_EXP: [f64; 14] = [
    1.0, 1.11, 1.23, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67,
];
const A: f64 = 0.25;
const SHIFT: f64 = 0.175;
const TOL_UNSHIFTED: f64 = 0.30;
const TOL_SHIFTED: f64 = 0.10;
/// Self-convergence: a third of the unshifted bound; published codes' fronts
/// agree across resolutions to a few hundredths (docs/references.md).
const TOL_SELF: f64 = 0.10;
/// The honesty conditions of the time-to-solution figure.
const TOL_DENSITY: f64 = 0.01;
const TOL_MACH: f64 = 0.1;

/// The dam-break scene (TOML) in `dim` dimensions at particle spacing `dx`, m.
pub fn scene(dim: usize, dx: f64) -> String {
    let v = |x: f64, y: f64, z: f64| {
        if dim == 2 {
            format!("[{x}, {y}]")
        } else {
            format!("[{x}, {y}, {z}]")
        }
    };
    format!(
        r#"name = "dam_break"
dimension = {dim}
[particles]
spacing = {dx}
[physics]
gravity = {g}
density_diffusion = {{ kind = "fourtakas", delta = 0.1 }}
[time]
end = 0.34
cfl = 0.4
[output]
frames = false
[[material]]
name = "water"
density = 1000.0
viscosity = 1.0e-3
sound_speed = 45.0
[[fluid_block]]
material = "water"
lo = {lo}
hi = {column}
[tank]
lo = {lo}
hi = {tank}
"#,
        g = v(0.0, -9.81, 0.0),
        lo = v(0.0, 0.0, 0.0),
        column = v(A, 2.0 * A, DEPTH_3D),
        tank = v(1.6, 0.8, DEPTH_3D),
    )
}

struct Front {
    t_star: Vec<f64>,
    z_star: Vec<f64>,
    particles: usize,
    steps: u64,
    wall: f64,
    max_speed: f64,
    max_density_deviation: f64,
    c0: f64,
    /// Most fluid particles found outside the tank's walls at any check.
    leaked: usize,
}

fn simulate<const D: usize>(dx: f64) -> Result<Front, String>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let started = Instant::now();
    let mut sim = util::composition::<D>(&scene(D, dx), "dam_break.toml")?;
    pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
    let time_scale = (2.0 * 9.81 / A).sqrt();
    let front = |s: &pyro_driver::Scheme<D>| {
        let p = &s.fluid.particles;
        let x = (0..p.len())
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .map(|a| p.position[a][0])
            .fold(f64::NEG_INFINITY, f64::max);
        (x + 0.5 * dx) / A
    };
    let mut f = Front {
        t_star: vec![0.0],
        z_star: vec![front(&sim)],
        particles: sim.fluid.particles.len(),
        steps: 0,
        wall: 0.0,
        max_speed: 0.0,
        max_density_deviation: 0.0,
        c0: sim.fluid.config.materials[0].sound_speed,
        leaked: 0,
    };
    let end = 3.0 / time_scale;
    util::run_until(&mut sim, end, |s| {
        f.t_star.push(s.fluid.time * time_scale);
        f.z_star.push(front(s));
        if s.fluid.step % 10 == 0 {
            let p = &s.fluid.particles;
            let outside = (0..p.len())
                .filter(|&a| p.kind[a] == ParticleKind::Fluid)
                .filter(|&a| {
                    let x = &p.position[a];
                    x[0] < 0.0
                        || x[0] > 1.6
                        || x[1] < 0.0
                        || (2..D).any(|k| x[k] < 0.0 || x[k] > DEPTH_3D)
                })
                .count();
            f.leaked = f.leaked.max(outside);
            let d = s.fluid.diagnostics();
            f.max_speed = f.max_speed.max(d.max_speed);
            f.max_density_deviation = f.max_density_deviation.max(d.max_density_deviation);
        }
    })?;
    f.steps = sim.fluid.step;
    f.wall = started.elapsed().as_secs_f64();
    Ok(f)
}

fn mean_abs(f: &Front, shift: f64) -> f64 {
    let n = T_EXP.len() as f64;
    T_EXP
        .iter()
        .zip(Z_EXP)
        .map(|(&t, z)| (util::interp(&f.t_star, &f.z_star, (t - shift).max(0.0)) - z).abs())
        .sum::<f64>()
        / n
}

fn run<const D: usize>(quick: bool) -> Vec<Row>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let name = by_dimension::<D, _>(CASE, CASE_3D).name;
    // From 25 particles across the column up. At dx = 0.02 (12 across) the
    // front is 0.11 from the finest on average (measured), past TOL_SELF.
    // The quick ladder keeps the 0.01 rung (7.7 s against 61 s for 0.005
    // in one quick ladder on 2 jobs, 2026-12-23; the 0.005 rows and the
    // self-convergence are the full ladder's).
    let ladder: &[f64] = match (D, quick) {
        (2, true) => &[0.01],
        (2, false) => &[0.01, 0.005, 0.0025],
        _ => &[0.02, 0.01],
    };
    let mut fronts = Vec::new();
    let mut rows = Vec::new();
    for &dx in ladder {
        match simulate::<D>(dx) {
            Ok(f) => fronts.push((dx, f)),
            Err(e) => rows.push(failed(
                name,
                dx,
                "mean |dZ*| vs Martin & Moyce, unshifted",
                TOL_UNSHIFTED,
                e,
            )),
        }
    }
    let finest = fronts
        .last()
        .map(|(_, f)| (f.t_star.clone(), f.z_star.clone()));
    for (dx, f) in &fronts {
        let z3 = util::interp(&f.t_star, &f.z_star, 3.0);
        let note = format!(
            "Z*(T*=3) = {z3:.3}; c0 = {} m/s = {:.1} x max speed {:.2} m/s; max |drho/rho0| = {:.4}",
            f.c0,
            f.c0 / f.max_speed,
            f.max_speed,
            f.max_density_deviation
        );
        let mk = |metric: &str, error: f64, tol: f64| {
            row(
                name,
                *dx,
                f.particles,
                f.steps,
                f.wall,
                metric,
                error,
                tol,
                note.clone(),
            )
        };
        rows.push(mk(
            "mean |dZ*| vs Martin & Moyce, unshifted",
            mean_abs(f, 0.0),
            TOL_UNSHIFTED,
        ));
        rows.push(mk(
            "mean |dZ*| vs Martin & Moyce, clock delayed dT* = 0.175",
            mean_abs(f, SHIFT),
            TOL_SHIFTED,
        ));
        rows.push(mk(
            "max density deviation |rho/rho0 - 1|",
            f.max_density_deviation,
            TOL_DENSITY,
        ));
        rows.push(mk("Mach number max|v| / c0", f.max_speed / f.c0, TOL_MACH));
        if let Some((ft, fz)) = &finest
            && ft.as_ptr() != f.t_star.as_ptr()
            && Some(*dx) != ladder.last().copied()
        {
            let grid: Vec<f64> = (1..=30).map(|i| i as f64 * 0.1).collect();
            let e = grid
                .iter()
                .map(|&t| (util::interp(&f.t_star, &f.z_star, t) - util::interp(ft, fz, t)).abs())
                .sum::<f64>()
                / grid.len() as f64;
            rows.push(mk(
                "mean |dZ*| vs finest resolution (T* = 0.1..3)",
                e,
                TOL_SELF,
            ));
        }
    }
    rows
}
