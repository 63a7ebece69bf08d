//! Contacts keep solids apart: heavy pellets sink and pile up on the floor,
//! light ones rise and crowd at the surface, all in one tank. The soft
//! contacts act between particles of different solids closer than 2 dx
//! (contact.rs); the sampled volumes (a cell of side dx per particle)
//! interpenetrate if two particles of different solids come closer than
//! dx. Metric: the closest approach over the run, in dx; it must stay at or
//! above 1 (no interpenetration).

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// Sinking and rising pellets kept apart by their contacts.
pub const CASE: Case = Case {
    name: "pellet_pile_contacts_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "1 - closest approach of two solids' particles / dx (> 0: overlap)";

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let t_end = 1.0;
    let src = format!(
        r#"name = "pellet_pile"
dimension = 2
[particles]
spacing = {dx}
[physics]
gravity = [0.0, -9.81]
density_diffusion = {{ kind = "fourtakas", delta = 0.1 }}
[time]
end = {t_end}
cfl = 0.4
[[material]]
name = "bath"
density = 2800.0
viscosity = 0.5
sound_speed = 15.0
cavitation_pressure = 0.0
[[material]]
name = "heavy"
density = 7800.0
sound_speed = 15.0
[[material]]
name = "light"
density = 1000.0
sound_speed = 15.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [0.1, 0.12]
[tank]
lo = [0.0, 0.0]
hi = [0.1, 0.17]
[[pellet_packing]]
shape = {{ kind = "ball", radius = 0.0075 }}
count = 4
lo = [0.005, 0.03]
hi = [0.095, 0.08]
seed = 11
material = "heavy"
[[pellet_packing]]
shape = {{ kind = "cuboid", half_extents = [0.0075, 0.005] }}
count = 4
lo = [0.005, 0.085]
hi = [0.095, 0.115]
seed = 5
random_rotation = true
material = "light"
"#
    );
    let started = Instant::now();
    let mut sim = match util::composition::<2>(&src, "pellet_pile.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, METRIC, 0.0, e)],
    };
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(CASE.name, dx, METRIC, 0.0, e.to_string())];
    }
    let body = |s: &pyro_driver::Scheme<2>| -> Vec<f64> {
        s.fluid
            .particles
            .scalar(pyro_driver::pellets::BODY_FIELD)
            .map(|b| b.to_vec())
            .unwrap_or_default()
    };
    let mut closest = f64::INFINITY;
    let mut k = 0u64;
    let r = util::run_until(&mut sim, t_end, |s| {
        k += 1;
        if !k.is_multiple_of(5) {
            return;
        }
        let p = &s.fluid.particles;
        let b = body(s);
        let nl = s.fluid.neighbours();
        for a in 0..p.len() {
            if p.kind[a] != ParticleKind::Rigid {
                continue;
            }
            let pairs = nl.of(a);
            for j in 0..pairs.len() {
                let o = pairs.index[j] as usize;
                let other = match p.kind[o] {
                    ParticleKind::Boundary => true,
                    ParticleKind::Rigid => b[o] != b[a],
                    ParticleKind::Fluid => false,
                };
                if other {
                    closest = closest.min((p.position[a] - p.position[o]).norm());
                }
            }
        }
    });
    if let Err(e) = r {
        return vec![failed(CASE.name, dx, METRIC, 0.0, e)];
    }
    // Where the pellets ended: the heavy ones on the floor, the light at the top.
    let heights: Vec<String> = (0..8)
        .filter_map(|i| util::pellet_body(&sim, i).map(|b| format!("{:.3}", b.position[1])))
        .collect();
    vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        1.0 - closest / dx,
        0.0,
        format!(
            "4 steel-dense balls and 4 light rotated slabs in slag, 1 s; closest approach {:.3} dx \
             (contacts start at 2 dx); centre heights at the end {} m (bath 0.12 m)",
            closest / dx,
            heights.join(", ")
        ),
    )]
}
