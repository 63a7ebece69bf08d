//! Viscous heating: a decaying shear wave u = U sin(2 pi y) in a periodic
//! box with heat on (`viscous_heating = true`, no conduction to speak of).
//! Kinetic energy lost to viscosity must reappear as enthalpy: total
//! energy KE + sum m H is constant to the time-integration error (the
//! dissipation is evaluated at each step's start, the kinetic energy at its
//! end: O(dt) per unit of energy moved).

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::f64::consts::PI;
use std::time::Instant;

/// Kinetic energy lost to viscosity reappearing as enthalpy.
pub const CASE: Case = Case {
    name: "viscous_heating_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "|dKE + dE_thermal| / |dKE|";
/// 1 %: the explicit step moves ~1e-3 of the kinetic energy per step.
const TOLERANCE: f64 = 0.01;

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.025;
    let src = format!(
        r#"name = "viscous_heating"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
periodic = [true, true]
[particles]
spacing = {dx}
[heat]
viscous_heating = true
[time]
end = 1.0
[[material]]
name = "oil"
density = 1000.0
viscosity = 10.0
sound_speed = 10.0
conductivity = 1.0e-9
heat_capacity = 1000.0
[[fluid_block]]
material = "oil"
lo = [0.0, 0.0]
hi = [1.0, 1.0]
temperature = 300.0
"#
    );
    let started = Instant::now();
    let mut sim =
        match util::composition::<2>(&util::plain_continuity(&src), "viscous_heating.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e)],
        };
    for a in 0..sim.fluid.particles.len() {
        let y = sim.fluid.particles.position[a][1];
        sim.fluid.particles.velocity[a] = nalgebra::Vector2::new((2.0 * PI * y).sin(), 0.0);
    }
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e.to_string())];
    }
    let energies = |s: &pyro_driver::Scheme<2>| {
        let p = &s.fluid.particles;
        let h = p.scalar(sph_fluid::fields::ENTHALPY).unwrap_or(&[]);
        (
            s.fluid.diagnostics().kinetic_energy,
            (0..p.len()).map(|a| p.mass[a] * h[a]).sum::<f64>(),
        )
    };
    let (k0, e0) = energies(&sim);
    if let Err(e) = util::run_until(&mut sim, 0.2, |_| {}) {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e)];
    }
    let (k1, e1) = energies(&sim);
    let dk = k1 - k0;
    vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        ((dk + (e1 - e0)) / dk).abs(),
        TOLERANCE,
        format!(
            "KE {k0:.4} -> {k1:.4} J/m, enthalpy gain {:.4} J/m by t = {:.2} s",
            e1 - e0,
            sim.fluid.time
        ),
    )]
}
