//! Spin from uneven gas release (issue: "spin from uneven gas release").
//!
//! A neutrally buoyant disc on an axle (`motion = "pinned"`: its centre
//! stays, it turns freely) in a still slag bath, with gas released into the
//! bath along its right-hand face only. The gassy mixture there is lighter,
//! so the bath rises past the right face and falls past the left: the shear
//! on the disc's surface turns it counter-clockwise, omega_z > 0 (the
//! point of the surface at +x moves along +y). The same disc without the gas
//! (the control) turns only by the bath's residual noise.
//!
//! Criterion (the issue's): the mean angular velocity over the settled part
//! of the run has the predicted sign and exceeds the control's mean by more
//! than three of the control's standard deviations. The metric is
//! 3 sd_control / (mean_gas - mean_control), which must stay under 1
//! (infinite when the sign is wrong).
//!
//! The disc is pinned so that its spin is measured on its own: a free
//! neutral disc would also be drawn up and into the plume, and its spin
//! would then mix the release's torque with that of the plume's edge.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// A pinned disc turned by gas released along one face.
pub const CASE: Case = Case {
    name: "gas_release_spins_pellet_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "3 sd(omega, gas off) / (mean omega with gas - gas off)";
/// The three standard deviations, as a ratio that must stay under 1.
const TOLERANCE: f64 = 1.0;

/// Mean and standard deviation of the samples.
fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

fn run(quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    // The quick ladder's bath is smaller and its run shorter; the full
    // ladder's is the plume case's tank, run for 2 s so the mean is over
    // more of the settled circulation. The quick run ended at 0.6 s until
    // 2026-12-24. Its spin is still growing (with gas 4.03 rad/s, sd 0.86,
    // over 0.2-0.6 s; 3.27, sd 0.51, over 0.2-0.4 s), but the quick
    // sentinel checks a sign and a margin: the mirror-symmetric control
    // turns by round-off alone (~1e-14 rad/s), so 0.2 s of spin decide
    // both, and the full ladder measures the mean.
    let (width, depth, t_end, settle) = if quick {
        (0.12, 0.08, 0.4, 0.2)
    } else {
        (0.2, 0.12, 2.0, 0.3)
    };
    let (xc, yc, r) = (0.5 * width, 0.4 * depth, 0.01);
    let base = util::pellet_tank_2d(
        "gas_release_spin",
        dx,
        width,
        depth,
        (5860.0, 0.5, 15.0),
        5860.0,
        &format!(
            "shape = {{ kind = \"ball\", radius = {r} }}\nposition = [{xc}, {yc}]\nmotion = \"pinned\""
        ),
        t_end,
        2.0,
    );
    // 0.01 mol/(s m) into the two columns of bath along the disc's right
    // face, over its lower half and a little above the centre.
    let gas = format!(
        "[gas]\ntemperature = 1773.0\n[[gas_source]]\nlo = [{}, {}]\nhi = [{}, {}]\nrate = 0.01\n",
        xc + r + 0.2 * dx,
        yc - r,
        xc + r + 2.2 * dx,
        yc + 0.5 * r
    );
    let spin = |src: &str| -> Result<(Vec<f64>, usize, u64, f64), String> {
        let mut sim = util::initialised::<2>(src, "gas_release_spin.toml")?;
        let x0 = util::pellet_body(&sim, 0).ok_or("no pellet")?.position;
        let mut omega = Vec::new();
        util::run_until(&mut sim, t_end, |s| {
            if s.fluid.time >= settle
                && let Some(b) = util::pellet_body(s, 0)
            {
                omega.push(b.angular_velocity());
            }
        })?;
        let b = util::pellet_body(&sim, 0).ok_or("no pellet")?;
        Ok((
            omega,
            sim.fluid.particles.len(),
            sim.fluid.step,
            (b.position - x0).norm(),
        ))
    };
    let started = Instant::now();
    match (spin(&format!("{base}{gas}")), spin(&base)) {
        (Ok((with_gas, n, steps, moved)), Ok((control, _, _, _))) => {
            let (mean_g, sd_g) = mean_sd(&with_gas);
            let (mean_c, sd_c) = mean_sd(&control);
            let excess = mean_g - mean_c;
            let ratio = if mean_g > 0.0 && excess > 0.0 {
                3.0 * sd_c / excess
            } else {
                f64::INFINITY
            };
            // A pinned centre that moved would make the case meaningless.
            let ratio = if moved > 1e-12 { f64::INFINITY } else { ratio };
            vec![row(
                CASE.name,
                dx,
                n,
                steps,
                started.elapsed().as_secs_f64(),
                METRIC,
                ratio,
                TOLERANCE,
                format!(
                    "pinned neutral disc D = 20 mm (8 dx, h = 2 dx) in a {width} x {depth} m slag bath (5860 kg/m^3, \
                     0.5 Pa s), 0.01 mol/(s m) released along its right face; omega over {settle}-{t_end} s: with gas \
                     {mean_g:.4} rad/s (sd {sd_g:.4}, predicted sign +), gas off {mean_c:.2e} (sd {sd_c:.2e}); \
                     the centre moved {moved:.1e} m"
                ),
            )]
        }
        (a, b) => vec![failed(
            CASE.name,
            dx,
            METRIC,
            TOLERANCE,
            format!("{:?} / {:?}", a.err(), b.err()),
        )],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sd_of_a_known_sample() {
        let (m, s) = mean_sd(&[1.0, 3.0, 1.0, 3.0]);
        assert_eq!(m, 2.0);
        assert_eq!(s, 1.0);
    }
}
