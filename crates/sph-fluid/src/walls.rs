//! Walls of boundary particles, after Adami, Hu & Adams (2012), J. Comput.
//! Phys. 231:7057. Each wall particle w (a boundary or rigid-body particle)
//! takes the pressure that keeps the fluid next to it in balance,
//!   p_w = (sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf,
//! its density from eq 5 inverted, and (no-slip) the ghost velocity
//! 2 v_wall - sum_f v_f W_wf / sum_f W_wf for the viscous term.
//! The pressure is clamped at zero so a wall repels but never pulls: fluid
//! neither leaks through (pressure rises as it approaches) nor sticks.
//! Walls must be at least `ceil(2h/dx)` particles thick so a fluid particle's
//! kernel never reaches past them. A wall's flow mass is the bath's
//! rho0 dx^D and its EOS that of the fluid next to it, whatever solid it is
//! made of; the solid's own density and thermal properties only enter heat
//! conduction.

use crate::{ParticleKind, Particles, Real, StepContext, TaitEos5, Vector};
use rayon::prelude::*;

/// The wall boundary condition of Adami, Hu & Adams (2012).
#[derive(Clone, Copy, Debug, Default)]
pub struct AdamiWalls;

/// The extrapolated state of one wall particle.
#[derive(Clone, Copy, Debug)]
struct WallState<const D: usize> {
    pressure: Real,
    density: Real,
    ghost_velocity: Vector<D>,
}

impl AdamiWalls {
    /// Sets pressure, density and ghost velocity of every boundary particle
    /// from its fluid neighbours. Needs the fluid pressures to be current.
    pub fn update<const D: usize>(
        &self,
        ctx: &StepContext<D>,
        eos: &[TaitEos5],
    ) -> Vec<(usize, [Real; 2], Vector<D>)> {
        // Computed into a side list then applied, since the context is read-only.
        let p: &Particles<D> = ctx.particles;
        let nl = ctx.neighbours;
        let g = ctx.config.gravity;
        let noclamp = std::env::var("PYRO_EXP_NOCLAMP_WALL").is_ok();
        (0..p.len())
            .into_par_iter()
            .filter(|&w| p.kind[w].is_solid())
            .map(|w| {
                let mut sum_w = 0.0;
                let mut sum_p = 0.0;
                let mut sum_rho_r = Vector::<D>::zeros();
                let mut sum_v = Vector::<D>::zeros();
                // The wall takes the EOS of the fluid it holds (its first fluid
                // neighbour's): a wall of another material (a solid block)
                // must still balance the bath's pressure.
                let mut fluid_material: Option<u16> = None;
                let pairs = nl.of(w);
                for k in 0..pairs.len() {
                    let f = pairs.index[k] as usize;
                    if p.kind[f] != ParticleKind::Fluid {
                        continue;
                    }
                    fluid_material.get_or_insert(p.material[f]);
                    let wk = pairs.w[k];
                    sum_w += wk;
                    sum_p += p.pressure[f] * wk;
                    sum_rho_r += ctx.r_ab(w, f) * (p.density[f] * wk);
                    sum_v += p.velocity[f] * wk;
                }
                let eos_w = &eos[fluid_material.unwrap_or(p.material[w]) as usize];
                let state = if sum_w > 0.0 {
                    // (g - a_w): an accelerating wall (a rigid pellet) presses
                    // on the fluid as if gravity were g - a_w in its frame.
                    let g_rel = g - p.wall_acceleration[w];
                    let raw = (sum_p + g_rel.dot(&sum_rho_r)) / sum_w;
                    let pressure = if noclamp {
                        raw
                    } else {
                        raw.max(eos_w.background_pressure())
                    };
                    WallState {
                        pressure,
                        density: eos_w.density(pressure),
                        ghost_velocity: p.wall_velocity[w] * 2.0 - sum_v / sum_w,
                    }
                } else {
                    WallState {
                        pressure: eos_w.background_pressure(),
                        density: eos_w.reference_density(),
                        ghost_velocity: p.wall_velocity[w],
                    }
                };
                (w, [state.pressure, state.density], state.ghost_velocity)
            })
            .collect()
    }

    /// Writes an `update` result into the particles.
    pub fn apply<const D: usize>(
        particles: &mut Particles<D>,
        states: &[(usize, [Real; 2], Vector<D>)],
    ) {
        for &(w, [pressure, density], ghost) in states {
            particles.pressure[w] = pressure;
            particles.density[w] = density;
            particles.velocity[w] = ghost;
        }
    }
}
