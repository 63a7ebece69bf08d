//! Wall time per phase of a step on the benchmark dam break:
//! `cargo run --release -p pyro-driver --example phase_timing -- PARTICLES DIM [SCENE.toml]`.
use std::time::Instant;
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(50000);
    let dim: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    // A third argument names a scene file to time instead of the bench scene.
    let l = match std::env::args().nth(3) {
        Some(path) => pyro_driver::LoadedScene::from_file(std::path::Path::new(&path)).unwrap(),
        None => {
            let src = pyro_driver::bench::dam_break_scene(dim, n);
            pyro_driver::LoadedScene::from_str(&src, std::path::Path::new("b.toml")).unwrap()
        }
    };
    // On a worker of the pool, as `pyro run` does (docs/performance.md).
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    pool.install(|| if dim == 2 { go::<2>(&l) } else { go::<3>(&l) })
}
fn go<const D: usize>(l: &pyro_driver::LoadedScene)
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let mut sim = pyro_driver::assemble::scheme::<D>(l).unwrap();
    sim.initialise().unwrap();
    // A fourth argument: steps to run before timing (a developed flow).
    let warm: usize = std::env::args()
        .nth(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    for _ in 0..warm {
        sim.step().unwrap();
    }
    let f = &mut sim.fluid;
    let forces = &sim.forces;
    let mut t = [0.0f64; 8];
    let steps = 20;
    for _ in 0..steps {
        let c = Instant::now();
        f.kick_drift();
        t[0] += c.elapsed().as_secs_f64();
        let c = Instant::now();
        f.prepare();
        t[1] += c.elapsed().as_secs_f64();
        // Each force on its own: the first is the neighbour loop of
        // continuity, pressure and viscosity (`pair_loop`).
        let mut drho = vec![0.0; f.particles.len()];
        let mut acc = vec![sph_fluid::Vector::<D>::zeros(); f.particles.len()];
        for (i, force) in forces.iter().enumerate() {
            let c = Instant::now();
            force.add_rates(&f.context(), &mut acc, &mut drho);
            t[2 + i.min(3)] += c.elapsed().as_secs_f64();
        }
        let c = Instant::now();
        f.compute_rates(forces);
        t[6] += c.elapsed().as_secs_f64();
        let c = Instant::now();
        f.kick();
        f.finish_step(forces, &[]).unwrap();
        t[7] += c.elapsed().as_secs_f64();
    }
    let names = [
        "kick_drift",
        "prepare(bin+list+eos+walls)",
        "neighbour loop (eq 3, 4)",
        "gravity",
        "third force",
        "further forces",
        "compute_rates(all)",
        "kick+finish",
    ];
    println!(
        "{} particles, {} pairs/particle",
        f.particles.len(),
        f.neighbours().pairs() as f64 / f.particles.len() as f64
    );
    for (n, x) in names.iter().zip(t) {
        println!("{n:>30}: {:.2} ms/step", 1e3 * x / steps as f64);
    }
}
