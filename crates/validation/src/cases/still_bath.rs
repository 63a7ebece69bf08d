//! A bath at rest stays at rest, at the documented defaults (no
//! `density_diffusion` key: the default Fourtakas diffusion). Without
//! diffusion the square lattice under the hydrostatic pressure is unstable
//! (`sph_fluid::continuity`), and the minimal example of `docs/scenes.md`
//! stopped at 1.5 s.
//!
//! Each bath passes when, over the last second of the run,
//! - its rms speed sqrt(2 KE / M) is below 1 % of sqrt(g H);
//! - its rms speed is no higher than over 1-2 s (no energy is created);
//! - the interior bottom-row pressure is within 2 % of rho0 g (H - z), the
//!   weight of the column above it (the bath weighs rho0:
//!   `sph_fluid::weight_density`);
//!
//! and nothing aborts. Baths: the minimal example (water, 0.1 m deep,
//! dx = 10 mm), a slag bath 0.3 m deep at dx = 5 mm (mu = 0.5 Pa s), and a
//! 3D water bath. The quick ladder holds the minimal example for 3 s
//! (windows 1-2 s and 2-3 s), the full one each bath for 20 s (3D: 5 s).

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// The still baths at the defaults.
pub const CASE: Case = Case {
    name: "still_bath",
    order: None,
    full_only: false,
    run,
};

const G: f64 = 9.81;
const METRIC_RMS: &str = "rms speed over the last second / (1 % of sqrt(g H))";
const METRIC_GROWTH: &str = "rms speed over the last second / over 1-2 s";
const METRIC_P: &str = "rel. error of interior bottom-row pressure vs rho0 g (H - z), last second";
/// The criteria: 1 % of sqrt(g H) (as a ratio), no growth, 2 %.
const TOL_RMS: f64 = 1.0;
const TOL_GROWTH: f64 = 1.0;
const TOL_P: f64 = 0.02;

/// One bath: its material, geometry and how long it is held.
pub(crate) struct Bath {
    pub label: &'static str,
    pub dimension: usize,
    pub dx: f64,
    /// Width (and depth across in 3D) and fluid depth H, m.
    pub width: f64,
    pub depth: f64,
    pub density: f64,
    pub viscosity: f64,
    pub sound_speed: f64,
    pub end: f64,
}

/// The bath `b` as a scene at the defaults.
pub(crate) fn scene(b: &Bath) -> String {
    let v = |x: f64, y: f64| {
        if b.dimension == 2 {
            format!("[{x}, {y}]")
        } else {
            format!("[{x}, {y}, {x}]")
        }
    };
    format!(
        "name = \"still_bath\"\ndimension = {d}\n[particles]\nspacing = {dx}\n[physics]\ngravity = {g}\n\
         [time]\nend = {end}\n[output]\nframes = false\n[[material]]\nname = \"bath\"\ndensity = {rho}\n\
         viscosity = {mu}\nsound_speed = {c0}\n[[fluid_block]]\nmaterial = \"bath\"\nlo = {lo}\nhi = {hi}\n\
         [tank]\nlo = {lo}\nhi = {top}\n",
        d = b.dimension,
        dx = b.dx,
        g = if b.dimension == 2 {
            format!("[0.0, {}]", -G)
        } else {
            format!("[0.0, {}, 0.0]", -G)
        },
        end = b.end,
        rho = b.density,
        mu = b.viscosity,
        c0 = b.sound_speed,
        lo = v(0.0, 0.0),
        hi = v(b.width, b.depth),
        top = v(b.width, 2.0 * b.depth),
    )
}

/// Sums over a time window: rms speed squared, and the interior bottom
/// row's pressure and height.
#[derive(Default)]
struct Window {
    v2: f64,
    p: f64,
    z: f64,
    samples: usize,
}

impl Window {
    fn rms(&self) -> f64 {
        (self.v2 / self.samples.max(1) as f64).sqrt()
    }
}

fn hold<const D: usize>(b: &Bath) -> Result<(Window, Window, usize, u64), String>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let mut sim = util::initialised::<D>(&scene(b), "still_bath.toml")?;
    let (dx, width) = (b.dx, b.width);
    let support = 2.6 * dx;
    let (mut early, mut late) = (Window::default(), Window::default());
    util::run_until(&mut sim, b.end, |s| {
        let t = s.fluid.time;
        let w = if (1.0..2.0).contains(&t) {
            &mut early
        } else if t >= b.end - 1.0 {
            &mut late
        } else {
            return;
        };
        let d = s.fluid.diagnostics();
        w.v2 += 2.0 * d.kinetic_energy / d.mass;
        let p = &s.fluid.particles;
        // The bottom row one support away from the side walls.
        let interior = |a: usize| {
            (0..D)
                .filter(|&ax| ax != 1)
                .all(|ax| p.position[a][ax] > support && p.position[a][ax] < width - support)
        };
        let bottom: Vec<usize> = (0..p.len())
            .filter(|&a| p.kind[a] == ParticleKind::Fluid && p.position[a][1] < dx && interior(a))
            .collect();
        let n = bottom.len().max(1) as f64;
        w.p += bottom.iter().map(|&a| p.pressure[a]).sum::<f64>() / n;
        w.z += bottom.iter().map(|&a| p.position[a][1]).sum::<f64>() / n;
        w.samples += 1;
    })?;
    Ok((early, late, sim.fluid.particles.len(), sim.fluid.step))
}

fn rows_for(b: &Bath) -> Vec<Row> {
    held(CASE.name, b)
}

/// The bath `b` held at rest, rows named `name`.
pub(crate) fn held(name: &str, b: &Bath) -> Vec<Row> {
    let started = Instant::now();
    let held = sph_kernels::with_dimension!(b.dimension, D => hold::<D>(b));
    let (early, late, n, steps) = match held {
        Ok(h) => h,
        Err(e) => {
            return [
                (METRIC_RMS, TOL_RMS),
                (METRIC_GROWTH, TOL_GROWTH),
                (METRIC_P, TOL_P),
            ]
            .iter()
            .map(|&(m, tol)| failed(name, b.dx, &format!("{m} ({})", b.label), tol, e.clone()))
            .collect();
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let scale = 0.01 * (G * b.depth).sqrt();
    let z = late.z / late.samples.max(1) as f64;
    let p = late.p / late.samples.max(1) as f64;
    let expect = b.density * G * (b.depth - z);
    let note = format!(
        "{}: {}D, dx = {} m, H = {} m, rho {} kg/m^3, mu {} Pa s, c0 {} m/s, held {} s; rms speed \
         {:.2e} m/s over 1-2 s, {:.2e} m/s over the last second (1 % of sqrt(gH) = {scale:.2e}); \
         p_bottom {p:.1} Pa vs {expect:.1} Pa at z = {z:.4} m",
        b.label,
        b.dimension,
        b.dx,
        b.depth,
        b.density,
        b.viscosity,
        b.sound_speed,
        b.end,
        early.rms(),
        late.rms()
    );
    let at = |metric: &str, error: f64, tol: f64| {
        row(
            name,
            b.dx,
            n,
            steps,
            wall,
            &format!("{metric} ({})", b.label),
            error,
            tol,
            note.clone(),
        )
    };
    vec![
        at(METRIC_RMS, late.rms() / scale, TOL_RMS),
        at(
            METRIC_GROWTH,
            late.rms() / early.rms().max(1e-300),
            TOL_GROWTH,
        ),
        at(METRIC_P, (p / expect - 1.0).abs(), TOL_P),
    ]
}

fn run(quick: bool) -> Vec<Row> {
    // The minimal example of docs/scenes.md.
    let water = |end: f64| Bath {
        label: "water, the docs' minimal example",
        dimension: 2,
        dx: 0.01,
        width: 0.2,
        depth: 0.1,
        density: 1000.0,
        viscosity: 1e-3,
        sound_speed: 20.0,
        end,
    };
    if quick {
        return rows_for(&water(3.0));
    }
    let slag = Bath {
        label: "slag",
        dimension: 2,
        dx: 0.005,
        width: 0.3,
        depth: 0.3,
        density: 2800.0,
        viscosity: 0.5,
        // 10 sqrt(g H).
        sound_speed: 17.0,
        end: 20.0,
    };
    let water_3d = Bath {
        label: "water, 3D",
        dimension: 3,
        dx: 0.01,
        width: 0.1,
        depth: 0.05,
        density: 1000.0,
        viscosity: 1e-3,
        sound_speed: 20.0,
        end: 5.0,
    };
    [water(20.0), slag, water_3d]
        .iter()
        .flat_map(rows_for)
        .collect()
}
