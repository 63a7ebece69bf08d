//! Start-up of plane Poiseuille and Couette flow (REFERENCE.md series),
//! periodic along the channel, walls of boundary particles across it. The
//! velocity profile is compared with the series solution at
//! nu t / L^2 = 0.05, 0.1, 0.2, 0.5, 1 (L2 error relative to the profile's
//! norm). The default viscous factor is the lattice calibration at this h/dx
//! (4.62 at h = 1.3 dx). That it is the right one was measured on the full
//! ladder's rungs (10, 20, 40 across), L2 errors: the default 1.1 %, 0.18 %,
//! 0.20 %; the continuum xi = D + 2 = 4: 14 %, 13 %, 13 %; Cleary's 4.96333:
//! 4.9 %, 5.6 %, 5.8 %.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::f64::consts::PI;
use std::time::Instant;

/// Start-up of plane Poiseuille flow with the default viscous factor.
pub const POISEUILLE: Case = Case {
    name: "poiseuille_2d",
    order: true,
    full_only: false,
    run: |quick| run(Flow::Poiseuille, quick),
};

/// Start-up of plane Couette flow with the default viscous factor.
pub const COUETTE: Case = Case {
    name: "couette_2d",
    order: true,
    full_only: false,
    run: |quick| run(Flow::Couette, quick),
};

#[derive(Clone, Copy, PartialEq)]
enum Flow {
    Poiseuille,
    Couette,
}

const METRIC: &str = "L2 rel. velocity error over 5 times";
/// 3 %: the coarsest rung (10 particles across) must already capture the
/// profile to within a few per cent; finer rungs land far below.
const TOLERANCE: f64 = 0.03;

/// Channel width L, m; kinematic viscosity nu, m^2/s (Morris et al. 1997).
const L: f64 = 1e-3;
const NU: f64 = 1e-6;
/// Poiseuille body force, m/s^2 (v_max = F L^2 / (8 nu) = 2.5e-5 m/s).
const F: f64 = 2e-4;
/// Couette wall speed, m/s.
const V0: f64 = 2.5e-5;

/// Series solutions of REFERENCE.md.
fn exact(flow: Flow, y: f64, t: f64) -> f64 {
    let mut v = match flow {
        Flow::Poiseuille => F / (2.0 * NU) * y * (L - y),
        Flow::Couette => V0 * y / L,
    };
    for n in 0..200 {
        match flow {
            Flow::Poiseuille => {
                let k = (2 * n + 1) as f64;
                v -= 4.0 * F * L * L / (NU * PI.powi(3) * k.powi(3))
                    * (k * PI * y / L).sin()
                    * (-k * k * PI * PI * NU * t / (L * L)).exp();
            }
            Flow::Couette => {
                let k = (n + 1) as f64;
                let sign = if (n + 1) % 2 == 0 { 1.0 } else { -1.0 };
                v += 2.0 * V0 * sign / (k * PI)
                    * (k * PI * y / L).sin()
                    * (-k * k * PI * PI * NU * t / (L * L)).exp();
            }
        }
    }
    v
}

fn scene(flow: Flow, dx: f64, xi: Option<f64>) -> String {
    let layers = 3.0 * dx;
    let lx = 10.0 * dx;
    // c0 = 400 v_max. Mach alone would allow less, but the wall pressure
    // (Adami) carries rho F . r_wf along the channel: rho c0^2 must dwarf
    // rho F L (here 1e-1 against 2e-4 Pa) or the density varies by ~10 %.
    // The step stays viscous-limited on every rung.
    let c0 = 1e-2;
    let (gravity, top_velocity) = match flow {
        Flow::Poiseuille => (format!("[{F}, 0.0]"), "[0.0, 0.0]".to_owned()),
        Flow::Couette => ("[0.0, 0.0]".to_owned(), format!("[{V0}, 0.0]")),
    };
    let xi = xi
        .map(|x| format!("viscous_factor = {x}"))
        .unwrap_or_default();
    format!(
        r#"name = "channel"
dimension = 2
[domain]
lo = [0.0, {ylo}]
hi = [{lx}, {yhi}]
periodic = [true, false]
[particles]
spacing = {dx}
[physics]
gravity = {gravity}
{xi}
[time]
end = 1.0
[output]
frames = false
[[material]]
name = "fluid"
density = 1000.0
viscosity = {mu}
sound_speed = {c0}
[[fluid_block]]
material = "fluid"
lo = [0.0, 0.0]
hi = [{lx}, {L}]
hydrostatic = false
[[wall]]
lo = [0.0, {wlo}]
hi = [{lx}, 0.0]
[[wall]]
lo = [0.0, {L}]
hi = [{lx}, {whi}]
velocity = {top_velocity}
"#,
        ylo = -layers - dx,
        yhi = L + layers + dx,
        wlo = -layers,
        whi = L + layers,
        mu = 1000.0 * NU,
    )
}

fn run(flow: Flow, quick: bool) -> Vec<Row> {
    let xi = None;
    let name = match flow {
        Flow::Poiseuille => POISEUILLE.name,
        Flow::Couette => COUETTE.name,
    };
    // The quick ladder's two coarse rungs (at 40 across the error has
    // levelled off at ~2e-3, the time step's share, measured).
    let ladder: &[usize] = if quick { &[10, 20] } else { &[10, 20, 40, 80] };
    let samples = [0.05, 0.1, 0.2, 0.5, 1.0].map(|s| s * L * L / NU);
    ladder
        .iter()
        .map(|&n| {
            let dx = L / n as f64;
            let started = Instant::now();
            let mut sim = match util::composition::<2>(
                &util::plain_continuity(&scene(flow, dx, xi)),
                "channel.toml",
            ) {
                Ok(s) => s,
                Err(e) => return failed(name, dx, METRIC, TOLERANCE, e),
            };
            if let Err(e) = sim.initialise() {
                return failed(name, dx, METRIC, TOLERANCE, e.to_string());
            }
            let (mut num, mut den) = (0.0, 0.0);
            let mut centre = Vec::new();
            for &ts in &samples {
                if let Err(e) = util::run_until(&mut sim, ts, |_| {}) {
                    return failed(name, dx, METRIC, TOLERANCE, e);
                }
                let p = &sim.fluid.particles;
                let t = sim.fluid.time;
                let mut mid = (0.0, 0usize);
                for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
                    let y = p.position[a][1];
                    let v = exact(flow, y, t);
                    num += (p.velocity[a][0] - v).powi(2) + p.velocity[a][1].powi(2);
                    den += v * v;
                    if (y - 0.5 * L).abs() < 0.6 * dx {
                        mid.0 += p.velocity[a][0];
                        mid.1 += 1;
                    }
                }
                let scale = match flow {
                    Flow::Poiseuille => F * L * L / (8.0 * NU),
                    Flow::Couette => V0,
                };
                centre.push(format!("{:.4}", mid.0 / mid.1.max(1) as f64 / scale));
            }
            let error = (num / den).sqrt();
            let (metric, tolerance) = (METRIC, TOLERANCE);
            row(
                name,
                dx,
                sim.fluid.particles.len(),
                sim.fluid.step,
                started.elapsed().as_secs_f64(),
                metric,
                error,
                tolerance,
                format!(
                    "{n} particles across; mid-channel v/v_ref at nu t/L^2 = 0.05..1: {}",
                    centre.join(" ")
                ),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_match_reference_table() {
        // REFERENCE.md: centreline v/v_max and mid-channel v/V0 at nu t/L^2 = 0.01, 0.05, 0.1, 0.2, 0.5, 1.
        let vmax = F * L * L / (8.0 * NU);
        let pois = [0.0800, 0.3704, 0.6154, 0.8566, 0.9926, 0.99995];
        let cou = [0.0004, 0.1138, 0.2628, 0.4116, 0.4954, 0.49997];
        for (i, s) in [0.01, 0.05, 0.1, 0.2, 0.5, 1.0].iter().enumerate() {
            let t = s * L * L / NU;
            assert!((exact(Flow::Poiseuille, 0.5 * L, t) / vmax - pois[i]).abs() < 1e-4);
            assert!((exact(Flow::Couette, 0.5 * L, t) / V0 - cou[i]).abs() < 1e-4);
        }
    }
}
