//! Start-up of plane Poiseuille and Couette flow (docs/references.md series),
//! periodic along the channel, walls of boundary particles across it. The
//! velocity profile is compared with the series solution at
//! nu t / L^2 = 0.05, 0.1, 0.2, 0.5, 1 (L2 error relative to the profile's
//! norm). The default viscous factor is the lattice calibration at this h/dx
//! (4.62 at h = 1.3 dx). That it is the right one was measured on the full
//! ladder's rungs (10, 20, 40 across), L2 errors: the default 1.1 %, 0.18 %,
//! 0.20 %; the continuum xi = D + 2 = 4: 14 %, 13 %, 13 %; Cleary's 4.96333:
//! 4.9 %, 5.6 %, 5.8 %. The isotropic Cleary operator (`cleary_isotropic`,
//! xi = D + 2, exact for shear at every angle to the lattice) is held to the
//! same bound on the same rungs (`poiseuille_2d_isotropic`). The lower
//! half of the Poiseuille channel under a flat free-slip lid on the
//! centreline (`poiseuille_2d_free_slip_lid`, a `[[wall]]` with
//! `wall_condition = "free_slip"`) must follow the whole channel's series
//! by symmetry: the lid takes part in the pressure term and in none of
//! the viscous one, so the bath's shear stress vanishes there.

use crate::harness::{Case, Order, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::f64::consts::PI;
use std::time::Instant;

/// The channel flows' claim: order 2 on the two coarsest rungs (10 and 20
/// across; quick ladder: 2.2-2.7 measured); finer rungs reach a floor
/// (~2e-3, see `run`), which the claim does not cover.
const CHANNEL_ORDER: Option<Order> = Order::over_coarsest(2.0, 0.5, 2);

/// Start-up of plane Poiseuille flow with the default viscous factor.
pub const POISEUILLE: Case = Case {
    name: "poiseuille_2d",
    order: CHANNEL_ORDER,
    full_only: false,
    run: |quick| run(Flow::Poiseuille, quick),
};

/// Start-up of plane Couette flow with the default viscous factor.
pub const COUETTE: Case = Case {
    name: "couette_2d",
    order: CHANNEL_ORDER,
    full_only: false,
    run: |quick| run(Flow::Couette, quick),
};

/// Start-up of plane Poiseuille flow with the isotropic Cleary operator.
pub const POISEUILLE_ISOTROPIC: Case = Case {
    name: "poiseuille_2d_isotropic",
    order: CHANNEL_ORDER,
    full_only: false,
    run: |quick| {
        let ladder: &[usize] = if quick { &[10, 20] } else { &[10, 20, 40, 80] };
        ladder_of(
            &MORRIS,
            Flow::Poiseuille,
            POISEUILLE_ISOTROPIC.name,
            ladder,
            "cleary_isotropic",
        )
    },
};

/// Start-up of half a Poiseuille channel: the lower half, under a flat
/// free-slip lid on the centreline (`wall_condition = "free_slip"` on that
/// `[[wall]]`), which by symmetry must follow the whole channel's series.
/// Its claim is first order on the two coarsest rungs (0.82 measured,
/// 2026-12-25): the lid, as Adami et al. (2012) treat a free-slip wall,
/// takes no part in the viscous term, so within a kernel of it the viscous
/// sum misses the mirrored half of its neighbourhood. L2 errors 1.13e-2,
/// 6.38e-3, 5.85e-3 and 9.46e-3 at 10, 20, 40 and 80 across (the no-slip
/// channel's: a floor of ~2e-3); with a no-slip lid on the centreline the
/// half channel would run at a quarter of the series' speed.
pub const POISEUILLE_FREE_SLIP_LID: Case = Case {
    name: "poiseuille_2d_free_slip_lid",
    order: Order::over_coarsest(1.0, 0.5, 2),
    full_only: false,
    run: |quick| {
        let ladder: &[usize] = if quick { &[10, 20] } else { &[10, 20, 40, 80] };
        ladder_of(
            &MORRIS,
            Flow::HalfPoiseuille,
            POISEUILLE_FREE_SLIP_LID.name,
            ladder,
            "cleary",
        )
    },
};

#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Flow {
    Poiseuille,
    Couette,
    /// The lower half of the Poiseuille channel under a free-slip lid.
    HalfPoiseuille,
}

const METRIC: &str = "L2 rel. velocity error over 5 times";
/// 3 %: the coarsest rung (10 particles across) must already capture the
/// profile to within a few per cent; finer rungs land far below.
const TOLERANCE: f64 = 0.03;

/// A channel: width L, m; kinematic viscosity nu, m^2/s; Poiseuille body
/// force F, m/s^2 (v_max = F L^2 / (8 nu)); Couette wall speed V0, m/s;
/// sound speed c0, m/s.
#[derive(Clone, Copy)]
pub(crate) struct Channel {
    pub l: f64,
    pub nu: f64,
    pub f: f64,
    pub v0: f64,
    pub c0: f64,
}

/// Morris et al. (1997): L = 1 mm, nu = 1e-6, v_max = 2.5e-5 m/s. c0 = 400
/// v_max. Mach alone would allow less, but the wall pressure (Adami) carries
/// rho F . r_wf along the channel: rho c0^2 must dwarf rho F L (here 1e-1
/// against 2e-4 Pa) or the density varies by ~10 %. The step stays
/// viscous-limited on every rung.
pub(crate) const MORRIS: Channel = Channel {
    l: 1e-3,
    nu: 1e-6,
    f: 2e-4,
    v0: 2.5e-5,
    c0: 1e-2,
};

/// Series solutions of docs/references.md.
fn exact(ch: &Channel, flow: Flow, y: f64, t: f64) -> f64 {
    let Channel { l, nu, f, v0, .. } = *ch;
    let mut v = match flow {
        Flow::Poiseuille | Flow::HalfPoiseuille => f / (2.0 * nu) * y * (l - y),
        Flow::Couette => v0 * y / l,
    };
    for n in 0..200 {
        match flow {
            Flow::Poiseuille | Flow::HalfPoiseuille => {
                let k = (2 * n + 1) as f64;
                v -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
                    * (k * PI * y / l).sin()
                    * (-k * k * PI * PI * nu * t / (l * l)).exp();
            }
            Flow::Couette => {
                let k = (n + 1) as f64;
                let sign = if (n + 1) % 2 == 0 { 1.0 } else { -1.0 };
                v += 2.0 * v0 * sign / (k * PI)
                    * (k * PI * y / l).sin()
                    * (-k * k * PI * PI * nu * t / (l * l)).exp();
            }
        }
    }
    v
}

fn scene(ch: &Channel, flow: Flow, dx: f64, operator: &str) -> String {
    let Channel { l, nu, f, v0, c0 } = *ch;
    let layers = 3.0 * dx;
    let lx = 10.0 * dx;
    let (gravity, top_velocity) = match flow {
        Flow::Poiseuille | Flow::HalfPoiseuille => (format!("[{f}, 0.0]"), "[0.0, 0.0]".to_owned()),
        Flow::Couette => ("[0.0, 0.0]".to_owned(), format!("[{v0}, 0.0]")),
    };
    // The half channel ends at the centreline, under its free-slip lid.
    let (top, condition) = match flow {
        Flow::HalfPoiseuille => (0.5 * l, "wall_condition = \"free_slip\"\n"),
        _ => (l, ""),
    };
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
viscous_operator = "{operator}"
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
hi = [{lx}, {top}]
hydrostatic = false
[[wall]]
lo = [0.0, {wlo}]
hi = [{lx}, 0.0]
[[wall]]
lo = [0.0, {top}]
hi = [{lx}, {whi}]
velocity = {top_velocity}
{condition}"#,
        ylo = -layers - dx,
        yhi = top + layers + dx,
        wlo = -layers,
        whi = top + layers,
        mu = 1000.0 * nu,
    )
}

fn run(flow: Flow, quick: bool) -> Vec<Row> {
    let name = match flow {
        Flow::Poiseuille => POISEUILLE.name,
        Flow::Couette => COUETTE.name,
        Flow::HalfPoiseuille => POISEUILLE_FREE_SLIP_LID.name,
    };
    // The quick ladder's two coarse rungs (at 40 across the error has
    // levelled off at ~2e-3, measured; a 23 % shorter step left it
    // unchanged to four digits, so the step is not its cause).
    let ladder: &[usize] = if quick { &[10, 20] } else { &[10, 20, 40, 80] };
    ladder_of(&MORRIS, flow, name, ladder, "cleary")
}

/// The channel `ch` at `ladder` particles across with the viscous
/// `operator` (the scene format's name), rows named `name`.
pub(crate) fn ladder_of(
    ch: &Channel,
    flow: Flow,
    name: &str,
    ladder: &[usize],
    operator: &str,
) -> Vec<Row> {
    let Channel { l, nu, f, v0, .. } = *ch;
    let samples = [0.05, 0.1, 0.2, 0.5, 1.0].map(|s| s * l * l / nu);
    ladder
        .iter()
        .map(|&n| {
            let dx = l / n as f64;
            let started = Instant::now();
            let mut sim = match util::composition::<2>(
                &util::plain_continuity(&scene(ch, flow, dx, operator)),
                "channel.toml",
            ) {
                Ok(s) => s,
                Err(e) => return failed(name, dx, METRIC, TOLERANCE, e),
            };
            if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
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
                    let v = exact(ch, flow, y, t);
                    num += (p.velocity[a][0] - v).powi(2) + p.velocity[a][1].powi(2);
                    den += v * v;
                    if (y - 0.5 * l).abs() < 0.6 * dx {
                        mid.0 += p.velocity[a][0];
                        mid.1 += 1;
                    }
                }
                let scale = match flow {
                    Flow::Poiseuille | Flow::HalfPoiseuille => f * l * l / (8.0 * nu),
                    Flow::Couette => v0,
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
                    "{n} particles across; mid-channel v/v_ref at nu t/l^2 = 0.05..1: {}",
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
        // docs/references.md: centreline v/v_max and mid-channel v/V0 at nu t/L^2 = 0.01, 0.05, 0.1, 0.2, 0.5, 1.
        let Channel { l, nu, f, v0, .. } = MORRIS;
        let vmax = f * l * l / (8.0 * nu);
        let pois = [0.0800, 0.3704, 0.6154, 0.8566, 0.9926, 0.99995];
        let cou = [0.0004, 0.1138, 0.2628, 0.4116, 0.4954, 0.49997];
        for (i, s) in [0.01, 0.05, 0.1, 0.2, 0.5, 1.0].iter().enumerate() {
            let t = s * l * l / nu;
            assert!((exact(&MORRIS, Flow::Poiseuille, 0.5 * l, t) / vmax - pois[i]).abs() < 1e-4);
            assert!((exact(&MORRIS, Flow::Couette, 0.5 * l, t) / v0 - cou[i]).abs() < 1e-4);
        }
    }
}
