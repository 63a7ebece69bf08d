//! Particle bookkeeping: through re-sorting (every 7 steps), periodic
//! wrapping (a drifting flow crosses the box) and a checkpoint/resume cycle
//! (encoded to bytes and decoded mid-run), every particle id is present
//! exactly once and the resumed run is bit for bit the uninterrupted one.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use pyro_driver::Scheme;
use pyro_driver::checkpoint::{self, Checkpoint, Schedule};
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

/// Every particle id exactly once through re-sorting, wrapping and a resume.
pub const CASE: Case = Case {
    name: "particle_bookkeeping",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "lost + duplicated ids + state bits differing after resume";

fn scene(dx: f64) -> String {
    format!(
        r#"name = "bookkeeping"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
periodic = [true, true]
[particles]
spacing = {dx}
resort_interval = 7
[time]
end = 1.0
[[material]]
name = "fluid"
density = 1000.0
viscosity = 10.0
sound_speed = 20.0
[[fluid_block]]
material = "fluid"
lo = [0.0, 0.0]
hi = [1.0, 1.0]
"#
    )
}

fn differing_bits(a: &Scheme<2>, b: &Scheme<2>) -> usize {
    let (p, q) = (&a.fluid.particles, &b.fluid.particles);
    if p.len() != q.len() {
        return p.len().max(q.len());
    }
    let mut diff = 0;
    for i in 0..p.len() {
        let same = p.id[i] == q.id[i]
            && p.density[i].to_bits() == q.density[i].to_bits()
            && p.pressure[i].to_bits() == q.pressure[i].to_bits()
            && (0..2).all(|k| {
                p.position[i][k].to_bits() == q.position[i][k].to_bits()
                    && p.velocity[i][k].to_bits() == q.velocity[i][k].to_bits()
            });
        diff += usize::from(!same);
    }
    diff + usize::from(a.fluid.time.to_bits() != b.fluid.time.to_bits())
        + usize::from(a.fluid.dt.to_bits() != b.fluid.dt.to_bits())
}

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.025;
    let started = Instant::now();
    let make = || -> Result<Scheme<2>, String> {
        let mut sim =
            util::composition::<2>(&util::plain_continuity(&scene(dx)), "bookkeeping.toml")?;
        // A vortex plus a uniform drift of (2, 1) m/s: particles wrap both axes.
        for a in 0..sim.fluid.particles.len() {
            let x = sim.fluid.particles.position[a];
            sim.fluid.particles.velocity[a] = nalgebra::Vector2::new(
                2.0 - (2.0 * PI * x[0]).cos() * (2.0 * PI * x[1]).sin(),
                1.0 + (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1]).cos(),
            );
        }
        pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
        Ok(sim)
    };
    let result = (|| -> Result<(usize, usize, u64, usize), String> {
        let mut straight = make()?;
        let mut interrupted = make()?;
        let (n_total, n_split) = (400u64, 173u64);
        let mut wrapped = 0usize;
        let x0: Vec<f64> = straight
            .fluid
            .particles
            .position
            .iter()
            .map(|x| x[0])
            .collect();
        for _ in 0..n_split {
            pyro_driver::compiled::step(&mut interrupted).map_err(|e| e.to_string())?;
        }
        // Checkpoint through the real encoder and decoder.
        let bytes = checkpoint::encode(&Checkpoint {
            pyro_version: "validation".into(),
            scene_source: scene(dx),
            scene_path: "bookkeeping.toml".into(),
            fluid: interrupted.fluid.clone(),
            phases: Vec::new(),
            transports: Vec::new(),
            schedule: Schedule::default(),
        });
        drop(interrupted);
        let restored =
            checkpoint::decode::<2>(Path::new("memory"), &bytes).map_err(|e| e.to_string())?;
        let forces = sph_fluid::FluidSystem::standard_forces(&restored.fluid.config);
        let mut resumed = Scheme::new(restored.fluid, forces);
        for _ in n_split..n_total {
            pyro_driver::compiled::step(&mut resumed).map_err(|e| e.to_string())?;
        }
        for _ in 0..n_total {
            pyro_driver::compiled::step(&mut straight).map_err(|e| e.to_string())?;
        }
        // Every id once.
        let mut ids = straight.fluid.particles.id.clone();
        ids.sort_unstable();
        let n = ids.len();
        let bad_ids = ids
            .iter()
            .enumerate()
            .filter(|&(i, &id)| id != i as u64)
            .count();
        // Particles that crossed the periodic x boundary at least once (drift 2 m/s over the run).
        for (i, &id) in straight.fluid.particles.id.iter().enumerate() {
            let x = straight.fluid.particles.position[i][0];
            if x < x0[id as usize] {
                wrapped += 1;
            }
        }
        Ok((
            bad_ids + differing_bits(&straight, &resumed),
            wrapped,
            straight.fluid.step,
            n,
        ))
    })();
    match result {
        Ok((error, wrapped, steps, n)) => vec![row(
            CASE.name,
            dx,
            n,
            steps,
            started.elapsed().as_secs_f64(),
            METRIC,
            error as f64,
            0.0,
            format!(
                "{wrapped} of {n} particles are left of their start (wrapped); resort every 7 steps; checkpoint at step 173 of 400"
            ),
        )],
        Err(e) => vec![failed(CASE.name, dx, METRIC, 0.0, e)],
    }
}
