//! Energy conservation: an insulated closed box holding two materials, one
//! with a phase change (a cold heavy block freezing the hot bath around it
//! while it sinks and the bath sloshes). Conduction (eq 7) is pairwise
//! antisymmetric and insulated walls exchange nothing, so total enthalpy
//! sum m H is constant to round-off however the particles move.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// Total enthalpy of an insulated closed box constant to round-off.
pub const CASE: Case = Case {
    name: "heat_energy_closed_box",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "|E(t) - E(0)| / sum m |H| over 400 steps";
/// Round-off of ~20-term pair sums over 400 steps.
const TOLERANCE: f64 = 1e-12;

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.01;
    let src = format!(
        r#"name = "energy"
dimension = 2
[particles]
spacing = {dx}
[physics]
gravity = [0.0, -9.81]
[heat]
[time]
end = 1.0
[[material]]
name = "slag"
density = 2800.0
viscosity = 0.3
sound_speed = 20.0
conductivity = 1.5
heat_capacity = [[300.0, 800.0], [1500.0, 1300.0]]
latent_heat = 4.0e5
solidus = 1550.0
liquidus = 1650.0
[[material]]
name = "pellet"
density = 5860.0
viscosity = 0.3
sound_speed = 20.0
conductivity = 19.0
heat_capacity = 1434.0
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.3, 0.15]
temperature = 1700.0
[[fluid_block]]
material = "pellet"
lo = [0.1, 0.15]
hi = [0.2, 0.22]
temperature = 300.0
[tank]
lo = [0.0, 0.0]
hi = [0.3, 0.3]
open_top = false
"#
    );
    let started = Instant::now();
    let mut sim = match util::composition::<2>(&util::plain_continuity(&src), "energy.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e)],
    };
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e.to_string())];
    }
    let totals = |s: &pyro_driver::Scheme<2>| {
        let p = &s.fluid.particles;
        let h = p.scalar(sph_fluid::fields::ENTHALPY).unwrap_or(&[]);
        let fs = p.scalar(sph_fluid::fields::SOLID_FRACTION).unwrap_or(&[]);
        let mut e = 0.0;
        let mut scale = 0.0;
        let mut frozen = 0.0;
        for a in 0..p.len() {
            if p.kind[a] == sph_fluid::ParticleKind::Fluid {
                e += p.mass[a] * h[a];
                scale += p.mass[a] * h[a].abs();
                if p.material[a] == 0 {
                    frozen += p.mass[a] * fs[a];
                }
            }
        }
        (e, scale, frozen)
    };
    let (e0, scale, _) = totals(&sim);
    for _ in 0..400 {
        if let Err(e) = pyro_driver::compiled::step(&mut sim) {
            return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e.to_string())];
        }
    }
    let (e1, _, frozen) = totals(&sim);
    let moved = sim.fluid.diagnostics().max_speed;
    vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        (e1 - e0).abs() / scale,
        TOLERANCE,
        format!(
            "E = {e0:.6e} -> {e1:.6e} J/m; frozen slag {frozen:.3} kg/m; max speed {moved:.3} m/s at t = {:.3} s",
            sim.fluid.time
        ),
    )]
}
