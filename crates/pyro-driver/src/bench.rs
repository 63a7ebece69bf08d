//! Throughput benchmark: particle-steps per second (fluid and wall particles
//! counted) on dam-break set-ups of a given size, on a given thread count,
//! with peak memory per particle. Each measurement runs in its own process so
//! its peak RSS is its own.

use crate::scene::LoadedScene;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// One benchmark result: one scene size on one thread count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Measurement {
    /// Spatial dimension, 2 or 3.
    pub dim: usize,
    /// Particles built, fluid and wall.
    pub particles: usize,
    /// Worker threads of the rayon pool.
    pub threads: usize,
    /// Timed steps (after the warm-up steps).
    pub steps: u64,
    /// Wall-clock time of the timed steps, s.
    pub seconds: f64,
    /// Throughput: particles times steps over `seconds`, 1/s.
    pub particle_steps_per_second: f64,
    /// Peak resident set size of the process, bytes (0 if unknown).
    pub peak_rss_bytes: u64,
    /// Peak resident set size per particle, bytes.
    pub bytes_per_particle: f64,
}

/// A dam-break scene (column a x 2a, tank 6.4a x 3.2a) scaled so it holds about `particles`.
pub fn dam_break_scene(dim: usize, particles: usize) -> String {
    let a: f64 = 0.25;
    // Count as a function of u = a/dx: the fluid column (2 u^2 in 2D,
    // 2 u^3 in 3D) plus 3-layer walls of the open tank (floor and two ends
    // in 2D: 3 x 12.8 u; in 3D also the two long side walls: 3 x 54 u^2),
    // kept at 3 layers (the default before 2026-12-24) so the series in
    // docs/performance.md stays comparable.
    let count = |u: f64| {
        if dim == 2 {
            2.0 * u * u + 38.4 * u
        } else {
            2.0 * u * u * u + 161.0 * u * u
        }
    };
    let (mut lo, mut hi) = (1.0f64, 1e5f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if count(mid) < particles as f64 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let dx = a / lo;
    let (lo, col, tank) = if dim == 2 {
        (
            "[0.0, 0.0]".to_owned(),
            format!("[{a}, {}]", 2.0 * a),
            format!("[{}, {}]", 6.4 * a, 3.2 * a),
        )
    } else {
        (
            "[0.0, 0.0, 0.0]".to_owned(),
            format!("[{a}, {}, {}]", 2.0 * a, a),
            format!("[{}, {}, {}]", 6.4 * a, 3.2 * a, a),
        )
    };
    let g = if dim == 2 {
        "[0.0, -9.81]"
    } else {
        "[0.0, -9.81, 0.0]"
    };
    format!(
        r#"name = "bench"
dimension = {dim}
[particles]
spacing = {dx}
[physics]
gravity = {g}
[time]
end = 1.0
[output]
frames = false
[[material]]
name = "water"
density = 1000.0
viscosity = 1.0e-3
sound_speed = 40.0
[[fluid_block]]
material = "water"
lo = {lo}
hi = {col}
[tank]
lo = {lo}
hi = {tank}
layers = 3
"#
    )
}

fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<u64>().ok())
            })
        })
        .map(|kb| kb * 1024)
        .unwrap_or(0)
}

/// One measurement in this process.
pub fn measure(
    dim: usize,
    particles: usize,
    threads: usize,
    steps: u64,
) -> Result<Measurement, String> {
    let src = dam_break_scene(dim, particles);
    let loaded = LoadedScene::from_str(&src, Path::new("bench.toml")).map_err(|e| e.to_string())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        fn go<const D: usize>(l: &LoadedScene, steps: u64) -> Result<(usize, f64), String>
        where
            sph_kernels::Space<D>: crate::SceneDim<D>,
        {
            let mut sim = crate::assemble::scheme::<D>(l).map_err(|e| e.to_string())?;
            sim.initialise().map_err(|e| e.to_string())?;
            // Warm-up: first steps allocate scratch.
            for _ in 0..3 {
                sim.step().map_err(|e| e.to_string())?;
            }
            let t0 = Instant::now();
            for _ in 0..steps {
                sim.step().map_err(|e| e.to_string())?;
            }
            Ok((sim.fluid.particles.len(), t0.elapsed().as_secs_f64()))
        }
        let (n, seconds) = crate::dimension::dispatch!(dim, D => go::<D>(&loaded, steps))?;
        let rss = peak_rss();
        Ok(Measurement {
            dim,
            particles: n,
            threads,
            steps,
            seconds,
            particle_steps_per_second: n as f64 * steps as f64 / seconds,
            peak_rss_bytes: rss,
            bytes_per_particle: rss as f64 / n as f64,
        })
    })
}

/// Every size on 1 and 2 threads, each in a child process; a Markdown table.
pub fn run_all(quick: bool, steps: u64) -> Result<String, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let sizes: &[(usize, usize)] = if quick {
        &[(2, 5_000), (2, 50_000), (3, 100_000)]
    } else {
        &[
            (2, 5_000),
            (2, 50_000),
            (2, 1_000_000),
            (3, 100_000),
            (3, 1_000_000),
        ]
    };
    let mut table = String::from(
        "| dim | particles | threads | steps | seconds | particle-steps/s | peak RSS (MB) | bytes/particle |\n|---|---|---|---|---|---|---|---|\n",
    );
    for &(dim, n) in sizes {
        for threads in [1, 2] {
            // Fewer steps on the largest sizes keep the run short; rates are per step.
            let s = if n >= 1_000_000 {
                (steps / 4).max(5)
            } else {
                steps
            };
            let out = std::process::Command::new(&exe)
                .args([
                    "bench-case",
                    "--dim",
                    &dim.to_string(),
                    "--particles",
                    &n.to_string(),
                ])
                .args(["--threads", &threads.to_string(), "--steps", &s.to_string()])
                .output()
                .map_err(|e| e.to_string())?;
            if !out.status.success() {
                return Err(String::from_utf8_lossy(&out.stderr).into_owned());
            }
            let m: Measurement = serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())?;
            eprintln!(
                "{dim}D {} particles, {threads} thread(s): {:.3e} particle-steps/s",
                m.particles, m.particle_steps_per_second
            );
            table.push_str(&format!(
                "| {} | {} | {} | {} | {:.2} | {:.3e} | {:.0} | {:.0} |\n",
                m.dim,
                m.particles,
                m.threads,
                m.steps,
                m.seconds,
                m.particle_steps_per_second,
                m.peak_rss_bytes as f64 / 1e6,
                m.bytes_per_particle
            ));
        }
    }
    Ok(table)
}

/// Wall time of each phase of a step, ms, averaged over `steps` steps
/// after `warm` untimed ones (a developed flow), on the current thread
/// pool; a table. The scene is `scene`'s file, or with `None` the
/// benchmark dam break of about `particles` in `dim` dimensions. Each
/// force's own time is measured apart from the step (so the step's
/// `compute_rates` is timed once more, whole).
pub fn phases(
    scene: Option<&Path>,
    (dim, particles): (usize, usize),
    warm: u64,
    steps: u64,
) -> Result<String, String> {
    let loaded = match scene {
        Some(path) => LoadedScene::from_file(path).map_err(|e| e.to_string())?,
        None => {
            let src = dam_break_scene(dim, particles);
            LoadedScene::from_str(&src, Path::new("bench.toml")).map_err(|e| e.to_string())?
        }
    };
    fn go<const D: usize>(l: &LoadedScene, warm: u64, steps: u64) -> Result<String, String>
    where
        sph_kernels::Space<D>: crate::SceneDim<D>,
    {
        let mut sim = crate::assemble::scheme::<D>(l).map_err(|e| e.to_string())?;
        sim.initialise().map_err(|e| e.to_string())?;
        for _ in 0..warm {
            sim.step().map_err(|e| e.to_string())?;
        }
        let f = &mut sim.fluid;
        let forces = &sim.forces;
        let mut names: Vec<String> = vec!["kick_drift".into(), "prepare (list, EOS, walls)".into()];
        names.extend(
            forces
                .iter()
                .map(|force| format!("force: {}", force.name())),
        );
        names.extend([
            "compute_rates (all forces)".into(),
            "kick + finish_step".into(),
        ]);
        let mut t = vec![0.0f64; names.len()];
        let k = forces.len();
        let n = f.particles.len();
        let searches_before = f.neighbours().searches();
        let mut drho = vec![0.0; n];
        let mut acc = vec![sph_fluid::Vector::<D>::zeros(); n];
        for _ in 0..steps {
            let c = Instant::now();
            f.kick_drift();
            t[0] += c.elapsed().as_secs_f64();
            let c = Instant::now();
            f.prepare();
            t[1] += c.elapsed().as_secs_f64();
            drho.resize(f.particles.len(), 0.0);
            acc.resize(f.particles.len(), sph_fluid::Vector::<D>::zeros());
            for (i, force) in forces.iter().enumerate() {
                let c = Instant::now();
                force.add_rates(&f.context(), &mut acc, &mut drho);
                t[2 + i] += c.elapsed().as_secs_f64();
            }
            let c = Instant::now();
            f.compute_rates(forces);
            t[2 + k] += c.elapsed().as_secs_f64();
            let c = Instant::now();
            f.kick();
            f.finish_step(forces, &[]).map_err(|e| e.to_string())?;
            t[3 + k] += c.elapsed().as_secs_f64();
        }
        let mut table = format!(
            "{} particles, {:.1} pairs a particle, {} timed steps after {}, {} candidate searches in them (the fluid's phases; a scene's transports and phases, if it has any, in as many whole steps after them)\n| phase | ms a step |\n|---|---|\n",
            f.particles.len(),
            f.neighbours().pairs() as f64 / f.particles.len().max(1) as f64,
            steps,
            warm,
            f.neighbours().searches() - searches_before
        );
        for (name, x) in names.iter().zip(t) {
            table.push_str(&format!("| {name} | {:.3} |\n", 1e3 * x / steps as f64));
        }
        // Then as many whole steps of the scheme, with what its transports
        // and phases took of them (the fluid's phases above leave them out).
        if sim.transports.is_empty() && sim.phases.is_empty() {
            return Ok(table);
        }
        let before = sim.model_seconds();
        let c = Instant::now();
        for _ in 0..steps {
            sim.step().map_err(|e| e.to_string())?;
        }
        let whole = c.elapsed().as_secs_f64();
        let per_step = |x: f64| 1e3 * x / steps as f64;
        table.push_str(&format!(
            "\n{steps} whole steps after those\n| part | ms a step |\n|---|---|\n| whole step | {:.3} |\n",
            per_step(whole)
        ));
        let mut models = 0.0;
        for ((name, now), (_, then)) in sim.model_seconds().into_iter().zip(before) {
            models += now - then;
            table.push_str(&format!("| {name} | {:.3} |\n", per_step(now - then)));
        }
        table.push_str(&format!(
            "| the fluid's step and the rest | {:.3} |\n",
            per_step(whole - models)
        ));
        Ok(table)
    }
    crate::dimension::dispatch!(loaded.scene.dimension, D => go::<D>(&loaded, warm, steps))
}
