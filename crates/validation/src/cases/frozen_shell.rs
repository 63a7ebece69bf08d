//! The frozen shell: `scenes/freezing_blocks_2d.toml` (cold Table 1 pellet
//! blocks held in a hot Table 1 bath with a latent heat). Checks, on one
//! run: the bath freezes onto the blocks and remelts (frozen mass rises,
//! then returns to zero); the implicit viscous update of the solidifying
//! particles (viscosity up to 1e5 times the melt's) keeps the acoustic step,
//! taking at least 100x fewer steps than the explicit viscous limit of
//! every particle would; the enthalpy of bath plus blocks in the insulated
//! tank is conserved to round-off.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::heat::{ENTHALPY, SOLID_FRACTION, thermal_mass};
use std::time::Instant;

/// The bath freezing onto cold blocks and remelting, with enthalpy conserved.
pub const CASE: Case = Case {
    name: "frozen_shell_2d",
    order: None,
    full_only: false,
    run,
};

const SCENE: &str = include_str!("../../../../scenes/freezing_blocks_2d.toml");

fn run(quick: bool) -> Vec<Row> {
    let dx = 0.001;
    let started = Instant::now();
    let metric_remelt = "frozen mass at the end / its peak";
    let mut sim = match util::composition::<2>(SCENE, "freezing_blocks_2d.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, metric_remelt, 1e-3, e)],
    };
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(CASE.name, dx, metric_remelt, 1e-3, e.to_string())];
    }
    let totals = |s: &pyro_driver::Scheme<2>| {
        let f = &s.fluid;
        let p = &f.particles;
        let (h, fs) = (
            p.scalar(ENTHALPY).unwrap_or(&[]),
            p.scalar(SOLID_FRACTION).unwrap_or(&[]),
        );
        let (mut e, mut scale, mut frozen) = (0.0, 0.0, 0.0);
        for a in 0..p.len() {
            if h[a].is_finite() {
                let m = thermal_mass(p, &f.config.materials, f.config.spacing, a);
                e += m * h[a];
                scale += m * h[a].abs();
                if p.kind[a] == sph_fluid::ParticleKind::Fluid && p.material[a] == 0 {
                    frozen += p.mass[a] * fs[a];
                }
            }
        }
        (e, scale, frozen)
    };
    let (e0, scale, _) = totals(&sim);
    let mut peak: f64 = 0.0;
    let mut peak_stiff = 0usize;
    // The scene's own end (remelted by ~1 s) in the full ladder; the quick
    // one stops at 0.3 s, after the shell's peak (~0.1 s), and checks the
    // shell, the implicit step and the energy, not the remelting.
    let end = if quick { 0.3 } else { 1.2 };
    if let Err(e) = util::run_until(&mut sim, end, |s| {
        if s.fluid.step % 20 == 0 {
            peak = peak.max(totals(s).2);
        }
        peak_stiff = peak_stiff.max(s.fluid.stiff_particles);
    }) {
        return vec![failed(CASE.name, dx, metric_remelt, 1e-3, e)];
    }
    let (e1, _, frozen_end) = totals(&sim);
    let steps = sim.fluid.step;
    let ratio = sim.fluid.explicit_viscous_steps / steps as f64;
    let wall = started.elapsed().as_secs_f64();
    let n = sim.fluid.particles.len();
    let note = format!(
        "peak frozen mass {peak:.4} kg/m, {frozen_end:.2e} at t = {:.2} s; {steps} steps against {:.3e} for explicit viscosity ({ratio:.0}x); up to {peak_stiff} particles implicit",
        sim.fluid.time, sim.fluid.explicit_viscous_steps
    );
    let remelt = if peak > 0.0 {
        frozen_end / peak
    } else {
        f64::INFINITY
    };
    let mut rows = Vec::new();
    if !quick {
        // Remelted: at most 0.1 % of the peak shell left.
        rows.push(row(
            CASE.name,
            dx,
            n,
            steps,
            wall,
            metric_remelt,
            remelt,
            1e-3,
            note.clone(),
        ));
    }
    rows.extend([
        // A shell worth the name formed: more than 10 % of the blocks' own mass (0.0595 kg/m).
        row(
            CASE.name,
            dx,
            n,
            steps,
            wall,
            "0.0595 kg/m / peak frozen mass",
            0.0595 / peak.max(1e-300),
            10.0,
            note.clone(),
        ),
        // The step is not collapsed: >= 100x fewer steps than explicit viscosity.
        row(
            CASE.name,
            dx,
            n,
            steps,
            wall,
            "100 / (explicit-viscous steps / steps taken)",
            100.0 / ratio,
            1.0,
            note.clone(),
        ),
        row(
            CASE.name,
            dx,
            n,
            steps,
            wall,
            "|E(t) - E(0)| / sum thermal mass |H|",
            (e1 - e0).abs() / scale,
            1e-12,
            note,
        ),
    ]);
    rows
}
