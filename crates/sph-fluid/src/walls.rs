//! Walls of boundary particles, after Adami, Hu & Adams (2012), J. Comput.
//! Phys. 231:7057. Each wall particle w (a boundary or rigid-body particle)
//! takes the pressure that keeps the fluid next to it in balance,
//!   p_w = (sum_f p_f W_wf + sum_f (rho_w,f g - rho_f a_w) . r_wf W_wf) / sum_f W_wf,
//! with rho_w,f the density of f that weighs (`weight_density`: the bath's
//! hydrostatic gradient is rho0 g),
//! its density from eq 5 inverted, and (no-slip) the ghost velocity
//! 2 v_wall - sum_f v_f W_wf / sum_f W_wf for the viscous term.
//! The pressure is clamped at zero so a wall repels but never pulls: fluid
//! neither leaks through (pressure rises as it approaches) nor sticks.
//! Walls must hold every layer a fluid particle's kernel reaches from where
//! the fluid keeps, about dx/2 from the face: ceil(2h/dx + 1/4) - 1 layers
//! (2 at h = 1.3 dx, 4 at 2 dx; the driver's tank default). A wall's flow mass is rho_w dx^D (its
//! volume is its cell) and its EOS that of the fluid next to it, whatever
//! solid it is made of; the solid's own density and thermal properties only enter heat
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
        let eps = p.scalar(crate::GAS_FRACTION_FIELD);
        let materials = &ctx.config.materials;
        (0..p.len())
            .into_par_iter()
            .filter(|&w| p.kind[w].is_solid())
            .map(|w| {
                let mut sum_w = 0.0;
                let mut sum_p = 0.0;
                let mut sum_rho_r = Vector::<D>::zeros();
                let mut sum_weight_r = Vector::<D>::zeros();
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
                    let r = ctx.r_ab(w, f);
                    let rho0 = materials[p.material[f] as usize].density;
                    sum_rho_r += r * (p.density[f] * wk);
                    sum_weight_r += r * (crate::weight_density(p.density[f], eps, f, rho0) * wk);
                    sum_v += p.velocity[f] * wk;
                }
                let eos_w = &eos[fluid_material.unwrap_or(p.material[w]) as usize];
                let state = if sum_w > 0.0 {
                    // - a_w: an accelerating wall (a rigid pellet) presses on
                    // the fluid as if gravity were g - a_w in its frame.
                    let a_w = p.wall_acceleration[w];
                    let raw = (sum_p + g.dot(&sum_weight_r) - a_w.dot(&sum_rho_r)) / sum_w;
                    let pressure = raw.max(eos_w.background_pressure());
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

    /// Writes an `update` result into the particles. Each wall particle's
    /// flow mass becomes rho_w `cell` (cell = dx^D), so that its volume
    /// m / rho is its lattice cell, as a fluid particle's is (setup.rs):
    /// with the fixed rho0 dx^D, a pellet particle under a head of bath had
    /// less volume than the bath beside it (1 % at the floor of a slag bath
    /// at c0 = 10 sqrt(g H)), its buoyancy with it, and the neutral ball of
    /// the `pellet_neutral` case drifted 0.42 dx in 1 s (0.08 dx with its
    /// volume its cell).
    pub fn apply<const D: usize>(
        particles: &mut Particles<D>,
        states: &[(usize, [Real; 2], Vector<D>)],
        cell: Real,
    ) {
        for &(w, [pressure, density], ghost) in states {
            particles.pressure[w] = pressure;
            particles.density[w] = density;
            particles.mass[w] = density * cell;
            particles.velocity[w] = ghost;
        }
    }
}
