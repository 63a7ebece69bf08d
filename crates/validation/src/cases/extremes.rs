//! The stiff and extreme matrix: settings far from the defaults that must
//! either run stably and within the tolerance of their reference, or stop
//! with a diagnosis that names the limit they break.
//!
//! Rows that must run (each reuses its reference case's set-up and bound):
//! - conductivity contrast k2/k1 = 1e4 (rho c2 = 1e3, alpha2 = 10): the
//!   two-slab erf solution (`heat_slabs`);
//! - viscosity 1e3 Pa s: body-force Poiseuille flow in a 0.1 m channel
//!   (nu = 1 m^2/s; the step is viscous-limited, 0.044 h^2 / nu since the
//!   operator's stability bound, `sph_fluid::viscosity::VISCOUS_STABILITY`), against
//!   the series solution (`channel`);
//! - pellet density ratios 1:10 (the floating fraction, `pellet_float`)
//!   and 10:1 (a ball sinks to the floor: no particle of it comes closer
//!   than dx to a wall particle, and it ends within the contact range 2 dx
//!   of the floor);
//! - gas fraction held near its maximum: the closed gassy box at eps0 =
//!   0.28 of `gas.max_fraction` = 0.3, the ledger to round-off
//!   (`gas_transport`);
//! - sound speed 100 sqrt(g H), ten times the usual, in the still bath
//!   (`still_bath`: rms speed, no growth, floor pressure within 2 %);
//! - latent heat 100x the sensible heat c (Tw - Tm), St = 0.01: the
//!   Stefan front (`stefan`, full ladder).
//!
//! Rows that must stop or warn:
//! - `time.cfl = 1.0`, twice the measured stable limit `STABLE_CFL`: the
//!   still bath must stop with an error that names `time.cfl`;
//! - a sound speed about 2.5 x the flow speed (a dam break with c0 = 5 m/s):
//!   `run.json` must carry the Mach warning (past 0.3) with the particle,
//!   the time and the step.
//!
//! `docs/robustness.md` tabulates the outcome of each row.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// The stiff and extreme matrix.
pub const CASE: Case = Case {
    name: "extreme_matrix",
    order: None,
    full_only: false,
    run,
};

/// Prefixes each row's metric with the matrix row it belongs to.
fn labelled(label: &str, rows: Vec<Row>) -> Vec<Row> {
    rows.into_iter()
        .map(|mut r| {
            r.case = CASE.name.to_owned();
            r.metric = format!("{label}: {}", r.metric);
            r
        })
        .collect()
}

fn run(quick: bool) -> Vec<Row> {
    let mut rows = Vec::new();
    rows.extend(cfl_past_the_limit());
    rows.extend(mach_warning());
    rows.extend(labelled(
        "k2/k1 = 1e4",
        super::heat_slabs::contrast(
            CASE.name,
            if quick { &[0.02] } else { &[0.02, 0.01] },
            1e4,
            1e3,
        ),
    ));
    rows.extend(labelled(
        "mu = 1e3 Pa s",
        super::channel::ladder_of(
            &super::channel::Channel {
                l: 0.1,
                nu: 1.0,
                f: 9.81,
                v0: 0.0,
                // rho c0^2 = 500 rho F L, as in the Morris channel.
                c0: 22.0,
            },
            super::channel::Flow::Poiseuille,
            CASE.name,
            if quick { &[10] } else { &[10, 20] },
            "cleary",
        ),
    ));
    if quick {
        return rows;
    }
    rows.extend(labelled(
        "c0 = 100 sqrt(gH)",
        super::still_bath::held(
            CASE.name,
            &super::still_bath::Bath {
                label: "water, c0 = 100 sqrt(g H)",
                dimension: 2,
                dx: 0.01,
                width: 0.2,
                depth: 0.1,
                density: 1000.0,
                viscosity: 1e-3,
                sound_speed: 100.0 * (9.81f64 * 0.1).sqrt(),
                end: 3.0,
            },
        ),
    ));
    rows.extend(labelled(
        "rho_p / rho_f = 0.1",
        super::pellet_float::floating(CASE.name, 586.0, 0.015, (0.9, 1.2)),
    ));
    rows.extend(sinking_pellet());
    rows.extend(labelled(
        "eps0 = 0.28 (max 0.3)",
        super::gas_transport::closed_box(CASE.name, 0.28),
    ));
    rows.extend(labelled(
        "St = 0.01",
        super::stefan::melting(CASE.name, &[0.02], 0.01, super::stefan::lambda_of(0.01)),
    ));
    rows
}

const METRIC_CFL: &str = "cfl = 1.0: 0 if the run stops naming `time.cfl`, else 1";

fn cfl_past_the_limit() -> Vec<Row> {
    let dx = 0.01;
    let started = Instant::now();
    let bath = super::still_bath::Bath {
        label: "the docs' minimal example",
        dimension: 2,
        dx,
        width: 0.2,
        depth: 0.1,
        density: 1000.0,
        viscosity: 1e-3,
        sound_speed: 20.0,
        end: 1.0,
    };
    let src = super::still_bath::scene(&bath).replacen("[time]\n", "[time]\ncfl = 1.0\n", 1);
    let mut sim = match util::initialised::<2>(&src, "cfl.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, METRIC_CFL, 0.5, e)],
    };
    let outcome = util::run_until(&mut sim, 1.0, |_| {});
    let (error, note) = match outcome {
        Ok(()) => (1.0, "ran to 1 s without stopping".to_owned()),
        Err(e) if e.contains("`time.cfl`") => (0.0, format!("stopped: {e}")),
        Err(e) => (1.0, format!("stopped without naming the limit: {e}")),
    };
    vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_CFL,
        error,
        0.5,
        note,
    )]
}

const METRIC_MACH: &str =
    "c0 = 5 m/s dam break: 0 if run.json warns of Mach > 0.3 (particle, time, step), else 1";

/// A 0.1 m water column collapsing with c0 = 5 m/s; the front runs at
/// ~2 sqrt(g a) = 2 m/s. (At c0 = 2 m/s the column's own hydrostatic
/// compression is 24 %, past the density guard, before anything flows.)
fn mach_warning() -> Vec<Row> {
    let dx = 0.01;
    let src = r#"name = "mach"
dimension = 2
[particles]
spacing = 0.01
[physics]
gravity = [0.0, -9.81]
[time]
end = 0.3
[output]
frames = false
[[material]]
name = "water"
density = 1000.0
viscosity = 1.0e-3
sound_speed = 5.0
[[fluid_block]]
material = "water"
lo = [0.0, 0.0]
hi = [0.1, 0.1]
[tank]
lo = [0.0, 0.0]
hi = [0.4, 0.2]
"#;
    let started = Instant::now();
    let out = std::env::temp_dir().join(format!("pyro-validate-mach-{}", std::process::id()));
    let loaded = match pyro_driver::LoadedScene::from_str(src, std::path::Path::new("mach.toml")) {
        Ok(l) => l,
        Err(e) => return vec![failed(CASE.name, dx, METRIC_MACH, 0.5, e.to_string())],
    };
    let opts = pyro_driver::run::RunOptions {
        out: out.clone(),
        progress: false,
        max_steps: None,
    };
    let outcome = pyro_driver::run::run_scene(&loaded, &opts);
    let record = std::fs::read_to_string(out.join("run.json")).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&out);
    let warning = serde_json::from_str::<serde_json::Value>(&record)
        .ok()
        .and_then(|v| {
            v["warnings"]
                .as_array()
                .and_then(|w| w.iter().find_map(|x| x.as_str().map(str::to_owned)))
        })
        .filter(|w| w.contains("Mach") && w.contains("particle") && w.contains("step"));
    let (steps, particles) = match &outcome {
        Ok(s) => (s.steps, s.particles),
        Err(_) => (0, 0),
    };
    let ended = match &outcome {
        Ok(_) => "the run finished".to_owned(),
        Err(e) => format!("the run stopped: {e}"),
    };
    let (error, note) = match warning {
        Some(w) => (0.0, format!("{ended}; warned: {w}")),
        None => (1.0, format!("{ended}; no Mach warning in run.json")),
    };
    vec![row(
        CASE.name,
        dx,
        particles,
        steps,
        started.elapsed().as_secs_f64(),
        METRIC_MACH,
        error,
        0.5,
        note,
    )]
}

const METRIC_OVERLAP: &str =
    "rho_p / rho_f = 10: 1 - closest approach of pellet and wall particles / dx (> 0: through)";
const METRIC_FLOOR: &str = "rho_p / rho_f = 10: gap under the ball at the end / dx";
/// The contacts act within 2 dx (contact.rs): a ball resting on the floor
/// sits within that range.
const TOL_FLOOR: f64 = 2.0;

/// A ball ten times as dense as the slag it is dropped into sinks to the
/// floor and rests on it.
fn sinking_pellet() -> Vec<Row> {
    let dx = 0.0025;
    let (radius, t_end) = (0.0075, 0.8);
    let src = format!(
        r#"name = "sinking"
dimension = 2
[particles]
spacing = {dx}
[physics]
gravity = [0.0, -9.81]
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
name = "dense"
density = 28000.0
sound_speed = 15.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [0.1, 0.1]
[tank]
lo = [0.0, 0.0]
hi = [0.1, 0.15]
[[pellet]]
material = "dense"
shape = {{ kind = "ball", radius = {radius} }}
position = [0.05, 0.07]
"#
    );
    let started = Instant::now();
    let fail = |e: String| {
        vec![
            failed(CASE.name, dx, METRIC_OVERLAP, 0.0, e.clone()),
            failed(CASE.name, dx, METRIC_FLOOR, TOL_FLOOR, e),
        ]
    };
    let mut sim = match util::initialised::<2>(&src, "sinking.toml") {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let mut closest = f64::INFINITY;
    let r = util::run_until(&mut sim, t_end, |s| {
        let p = &s.fluid.particles;
        let nl = s.fluid.neighbours();
        for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Rigid) {
            let pairs = nl.of(a);
            for j in 0..pairs.len() {
                let o = pairs.index[j] as usize;
                if p.kind[o] == ParticleKind::Boundary {
                    closest = closest.min((p.position[a] - p.position[o]).norm());
                }
            }
        }
    });
    if let Err(e) = r {
        return fail(e);
    }
    let p = &sim.fluid.particles;
    // The sampled volume's lowest edge: the lowest pellet particle less dx/2.
    let bottom = (0..p.len())
        .filter(|&a| p.kind[a] == ParticleKind::Rigid)
        .map(|a| p.position[a][1])
        .fold(f64::INFINITY, f64::min)
        - 0.5 * dx;
    let speed = util::pellet_body(&sim, 0).map_or(f64::NAN, |b| b.velocity.norm());
    let note = format!(
        "ball r = {radius} m, 28000 kg/m^3 in slag (2800), released 0.07 m up, {t_end} s; closest \
         approach to a wall particle {:.3} dx; its lowest edge {bottom:.4} m above the floor, speed {speed:.2e} m/s at the end",
        closest / dx
    );
    let (n, steps, wall) = (p.len(), sim.fluid.step, started.elapsed().as_secs_f64());
    vec![
        row(
            CASE.name,
            dx,
            n,
            steps,
            wall,
            METRIC_OVERLAP,
            1.0 - closest / dx,
            0.0,
            note.clone(),
        ),
        row(
            CASE.name,
            dx,
            n,
            steps,
            wall,
            METRIC_FLOOR,
            bottom / dx,
            TOL_FLOOR,
            note,
        ),
    ]
}
