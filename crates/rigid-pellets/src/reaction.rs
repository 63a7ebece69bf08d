//! The pellets' surface reaction (docs/scenes.md, "[reaction]"): each
//! pellet particle holds reactant (mol); particles on the wetted surface
//! react at a rate set by their own temperature, take the reaction's
//! enthalpy out of their own heat (endothermic), and hand the gas they make
//! to the bath particles next to them.
//!
//! Shrinking core: a particle whose reactant is spent stays in the pellet
//! as inert, porous product, so the pellet keeps its volume. The body's
//! mass falls by the mass of the gas released (`Reaction::gas_molar_mass`,
//! phase.rs), uniformly over its volume. The particle
//! beneath it, now exposed, reacts: "exposed" means next to bath, or next
//! to spent particles connected through spent ones to a wetted spent
//! particle. Gas from a front below the surface leaves through the product
//! layer into the bath around the pellet's wetted particles.
//!
//! Reacting area: the exposed medium's colour function C (bath, or open
//! product) has |grad C| integrating to the interface's area over the
//! volume, so each unspent pellet particle k within a kernel support of it
//! reacts on the area V_k |grad C_k| / I, with grad C_k = sum_b V_b
//! grad W_kb over exposed neighbours b and I the same sum's integral over
//! the pellet side of a flat lattice face (about 1/2: the other half lies on
//! the bath side). The front is thus ~2h thick. Summed over a lattice disc
//! it gives 2 pi R within 2 % at R = 10 dx and 0.4 % at 40 dx (h = 1.3 dx);
//! counting only the outer particles, each with the flat face's area, gave
//! 3-5.5 % too much and did not converge: a diagonal staircase has more
//! outer particles per length, and the shrinking core ran 9 % fast
//! (case `reaction_shrinking_core_2d`). A corner, exposed on two sides,
//! still gets more area and, being hotter, reacts first: the uneven gas
//! release that spins pellets.

use serde::{Deserialize, Serialize};
use sph_fluid::heat::conduction::{ENTHALPY, TEMPERATURE, thermal_mass};
use sph_fluid::{FieldId, GAS_MOLES_FIELD, ParticleKind, Real, StepContext, Vector};
use sph_kernels::{KernelShape, lattice_sum};

/// Molar gas constant, J/(mol K).
const R: Real = sph_fluid::GAS_CONSTANT;

/// How fast a reacting particle consumes its reactant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RateLaw {
    /// r = A exp(-E / (R T)) mol per m^2 of wetted surface per s, with T
    /// the particle's temperature, K; A in mol/(m^2 s), E in J/mol.
    Arrhenius {
        /// Pre-exponential factor A, mol/(m^2 s).
        pre_exponential: Real,
        /// Activation energy E, J/mol.
        activation_energy: Real,
    },
    /// dn/dt = -k n on every particle of the pellet, wetted or not
    /// (isothermal; the source-term test of docs/references.md). k in 1/s.
    FirstOrder {
        /// Rate constant k, 1/s.
        rate_constant: Real,
    },
}

/// The pellets' reaction: its rate law, heat and gas yield.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reaction {
    /// How fast a reacting particle consumes its reactant.
    pub law: RateLaw,
    /// J per mol of reactant (positive: endothermic, a heat sink).
    pub enthalpy: Real,
    /// mol of gas per mol of reactant.
    pub gas_yield: Real,
    /// Reactant per unit pellet volume, mol/m^3.
    pub reactant_density: Real,
    /// Mass that leaves the pellet per mol of gas released, kg/mol (the
    /// gas's molar mass: CO 0.028); 0 keeps the pellet's mass.
    #[serde(default)]
    pub gas_molar_mass: Real,
}

impl Reaction {
    /// FeO + C -> Fe + CO (docs/references.md): Sugata's A = 1.73e5 mol/(m^2 s),
    /// E = 166 kJ/mol (2.2 mol/(m^2 s) at 1773 K), +161 kJ/mol, one CO per
    /// FeO, and the CO's 28 g/mol leave the pellet. The reactant density, 1.2e4 mol/m^3, is our assumption: a
    /// pellet of 1860 kg/m^3 about half FeO (72 g/mol) by mass.
    pub fn carbothermic() -> Self {
        Self {
            law: RateLaw::Arrhenius {
                pre_exponential: 1.73e5,
                activation_energy: 166e3,
            },
            enthalpy: 161e3,
            gas_yield: 1.0,
            reactant_density: 1.2e4,
            gas_molar_mass: 0.028,
        }
    }

    /// Surface rate at temperature `t`, mol/(m^2 s) (Arrhenius only).
    pub fn surface_rate(&self, t: Real) -> Real {
        match self.law {
            RateLaw::Arrhenius {
                pre_exponential,
                activation_energy,
            } if t > 0.0 => pre_exponential * (-activation_energy / (R * t)).exp(),
            _ => 0.0,
        }
    }
}

/// The integral I of |sum_b V_b grad W| over the pellet side of a flat
/// lattice face, the other medium filling the half-space beyond it: the
/// sum over the layers of pellet particles at 1/2, 3/2, ... dx from the
/// face (dx = 1; dimensionless). An area A of face then gives
/// sum_k V_k |grad C_k| = I A.
pub fn flat_face_colour_integral<K: KernelShape, const D: usize>(h_over_dx: Real) -> Real {
    let layers = (2.0 * h_over_dx).ceil() as usize + 1;
    (0..layers)
        .map(|j| {
            let depth = 0.5 + j as Real;
            -lattice_sum::<K, D>(
                h_over_dx,
                |s, f| {
                    if s[D - 1] > depth { s[D - 1] * f } else { 0.0 }
                },
            )
        })
        .sum()
}

/// The reaction's state per pellet, and its rates at the last exchange.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PelletReaction {
    /// The reaction of the reactive pellets.
    pub reaction: Reaction,
    /// Per pellet: whether it reacts (its material's choice).
    pub reactive: Vec<bool>,
    /// Reactant left per pellet particle, mol (per metre in 2D).
    pub inventory: Vec<Vec<Real>>,
    /// Reactant each pellet started with, mol.
    pub initial: Vec<Real>,
    /// Gas each pellet has made, mol.
    pub gas_generated: Vec<Real>,
    /// Gas rate of each pellet over the last step, mol/s.
    pub gas_rate: Vec<Real>,
    /// The flat-face colour integral (see `flat_face_colour_integral`).
    pub flat_integral: Real,
    /// Reactant consumption per particle in the step being taken, mol/s.
    #[serde(skip)]
    pub rates: Vec<Vec<Real>>,
    /// Conductivity k(T) per material, `(T, k)` nodes (W/(m K)), for the
    /// interface temperature; empty: the rate takes the particle's own
    /// temperature.
    #[serde(default)]
    pub conductivity: Vec<Vec<(Real, Real)>>,
}

impl PelletReaction {
    /// `counts`: particles per pellet; `cell`: the particle volume dx^D;
    /// `flat_integral`: `flat_face_colour_integral` at the run's h/dx.
    pub fn new(
        reaction: Reaction,
        reactive: Vec<bool>,
        counts: &[usize],
        cell: Real,
        flat_integral: Real,
    ) -> Self {
        let inventory: Vec<Vec<Real>> = counts
            .iter()
            .zip(&reactive)
            .map(|(&n, &r)| {
                vec![
                    if r {
                        reaction.reactant_density * cell
                    } else {
                        0.0
                    };
                    n
                ]
            })
            .collect();
        let initial = inventory.iter().map(|v| v.iter().sum()).collect();
        Self {
            reaction,
            reactive,
            initial,
            gas_generated: vec![0.0; counts.len()],
            gas_rate: vec![0.0; counts.len()],
            rates: counts.iter().map(|&n| vec![0.0; n]).collect(),
            inventory,
            flat_integral,
            conductivity: Vec::new(),
        }
    }

    /// Mass pellet `bi` has lost with its gas, kg.
    pub fn mass_lost(&self, bi: usize) -> Real {
        self.gas_generated[bi] * self.reaction.gas_molar_mass
    }

    /// Fraction of pellet `bi`'s reactant consumed.
    pub fn reacted_fraction(&self, bi: usize) -> Real {
        let left: Real = self.inventory[bi].iter().sum();
        if self.initial[bi] > 0.0 {
            1.0 - left / self.initial[bi]
        } else {
            0.0
        }
    }

    /// The rates of pellet `bi` at the current state (storage indices
    /// `index`, lattice `adjacency` within the body, `local_of`: the
    /// body-local index of a storage index if it is this body's), and its sources:
    /// enthalpy (J/(kg s)) on its own particles and gas (mol/s) on bath
    /// particles, added into `heat` and `gas` when present.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate<const D: usize>(
        &mut self,
        bi: usize,
        ctx: &StepContext<D>,
        index: &[usize],
        adjacency: &[Vec<u32>],
        local_of: impl Fn(usize) -> Option<usize>,
        heat: Option<&mut [Real]>,
        gas: Option<&mut [Real]>,
    ) where
        sph_kernels::Space<D>: sph_kernels::Dim,
    {
        // (Rates are not checkpointed: a restored state has none yet.)
        self.rates.resize(self.inventory.len(), Vec::new());
        let rates = &mut self.rates[bi];
        rates.resize(index.len(), 0.0);
        rates.iter_mut().for_each(|r| *r = 0.0);
        if !self.reactive[bi] {
            return;
        }
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let dx = ctx.config.spacing;
        let dt = ctx.dt;
        let inventory = &self.inventory[bi];
        let spent = |k: usize| inventory[k] <= 0.0;
        let fluid = |a: usize| p.kind[a] == ParticleKind::Fluid;
        // Wetted: bath within the kernel support. (Not the first shell: a
        // gassy bath swells and stands off ~1.6 dx from the pellet.)
        let wetted: Vec<bool> = index
            .iter()
            .map(|&a| {
                let pairs = nl.of(a);
                (0..pairs.len()).any(|k| fluid(pairs.index[k] as usize))
            })
            .collect();
        if !wetted.iter().any(|&w| w) {
            return; // out of the bath: nothing reacts, nowhere for gas to go
        }
        // Spent particles open to the bath through spent ones (flood fill).
        let mut open = vec![false; index.len()];
        let mut stack: Vec<usize> = (0..index.len())
            .filter(|&k| spent(k) && wetted[k])
            .collect();
        for &k in &stack {
            open[k] = true;
        }
        while let Some(k) = stack.pop() {
            for &j in &adjacency[k] {
                let j = j as usize;
                if spent(j) && !open[j] {
                    open[j] = true;
                    stack.push(j);
                }
            }
        }
        let exposed = |b: usize| {
            fluid(b) || (p.kind[b] == ParticleKind::Rigid && local_of(b).is_some_and(|j| open[j]))
        };
        let cell = dx.powi(D as i32);
        match self.reaction.law {
            RateLaw::FirstOrder { rate_constant } => {
                // Exact over the step: n (1 - e^{-k dt}) / dt.
                let f = if dt > 0.0 {
                    (1.0 - (-rate_constant * dt).exp()) / dt
                } else {
                    rate_constant
                };
                for (k, r) in rates.iter_mut().enumerate() {
                    *r = inventory[k] * f;
                }
            }
            RateLaw::Arrhenius { .. } => {
                let Some(t) = p.scalar(TEMPERATURE) else {
                    return;
                };
                let interface = Interface {
                    conductivity: &self.conductivity,
                    material: &p.material,
                    temperature: t,
                };
                for (k, &a) in index.iter().enumerate() {
                    if spent(k) {
                        continue;
                    }
                    // One pass over the pairs: the colour gradient (the
                    // area) and the rate at each pair's interface
                    // temperature, weighted by |grad W_ab|.
                    let k_a = interface.conductivity_of(a);
                    let pairs = nl.of(a);
                    let mut colour = Vector::<D>::zeros();
                    let (mut rate, mut weight) = (0.0, 0.0);
                    for m in 0..pairs.len() {
                        let b = pairs.index[m] as usize;
                        if !exposed(b) {
                            continue;
                        }
                        let r_ab = ctx.r_ab(a, b);
                        // grad_a W_ab = F r_ab; the exposed medium's volume is a cell.
                        colour += r_ab * (pairs.grad_factor[m] * cell);
                        let w = pairs.grad_factor[m].abs() * r_ab.norm();
                        rate += w * self.reaction.surface_rate(interface.temperature(a, k_a, b));
                        weight += w;
                    }
                    if weight == 0.0 {
                        continue;
                    }
                    let area = colour.norm() * cell / self.flat_integral;
                    let r = rate / weight * area;
                    // Never more than is left.
                    *rates.get_mut(k).unwrap() = if dt > 0.0 {
                        r.min(inventory[k] / dt)
                    } else {
                        r
                    };
                }
            }
        }
        // Heat sink on the reacting particles.
        if let Some(heat) = heat {
            let materials = &ctx.config.materials;
            for (k, &a) in index.iter().enumerate() {
                if rates[k] > 0.0 {
                    heat[a] -=
                        self.reaction.enthalpy * rates[k] / thermal_mass(p, materials, dx, a);
                }
            }
        }
        // Gas to the bath beside each reacting particle, weighted by W;
        // from a front with no bath in reach, to the bath around the
        // pellet's wetted particles.
        if let Some(gas) = gas {
            let mut pooled = 0.0;
            for (k, &a) in index.iter().enumerate() {
                let made = rates[k] * self.reaction.gas_yield;
                if made <= 0.0 {
                    continue;
                }
                let pairs = nl.of(a);
                let total: Real = (0..pairs.len())
                    .filter(|&m| fluid(pairs.index[m] as usize))
                    .map(|m| pairs.w[m])
                    .sum();
                if total > 0.0 {
                    for m in 0..pairs.len() {
                        let b = pairs.index[m] as usize;
                        if fluid(b) {
                            gas[b] += made * pairs.w[m] / total;
                        }
                    }
                } else {
                    pooled += made;
                }
            }
            if pooled > 0.0 {
                let mut targets: Vec<(usize, Real)> = Vec::new();
                for (k, &a) in index.iter().enumerate() {
                    if !wetted[k] {
                        continue;
                    }
                    let pairs = nl.of(a);
                    for m in 0..pairs.len() {
                        let b = pairs.index[m] as usize;
                        if fluid(b) {
                            targets.push((b, pairs.w[m]));
                        }
                    }
                }
                let total: Real = targets.iter().map(|t| t.1).sum();
                for (b, w) in targets {
                    gas[b] += pooled * w / total;
                }
            }
        }
    }

    /// Consumes the rates of the last `evaluate` over `dt`.
    pub fn advance(&mut self, dt: Real) {
        for bi in 0..self.inventory.len() {
            let mut consumed = 0.0;
            let Some(rates) = self.rates.get(bi) else {
                continue;
            };
            for (n, &r) in self.inventory[bi].iter_mut().zip(rates) {
                let c = (r * dt).min(*n);
                *n -= c;
                consumed += c;
            }
            self.gas_generated[bi] += consumed * self.reaction.gas_yield;
            self.gas_rate[bi] = if dt > 0.0 {
                consumed * self.reaction.gas_yield / dt
            } else {
                0.0
            };
        }
    }
}

/// The temperature at which a pellet particle a reacts towards an exposed
/// neighbour b: the interface temperature T_i = (k_a T_a + k_b T_b) /
/// (k_a + k_b) (flux continuity between the two centres, each half a
/// spacing from the interface). The particle's centre lags the interface at
/// a coarse spacing; the interface does not, so the reacted fraction
/// converges with dx (case `reaction_interface_convergence_2d`). Without
/// conductivities, the particle's own temperature.
struct Interface<'a> {
    /// `PelletReaction::conductivity`.
    conductivity: &'a [Vec<(Real, Real)>],
    /// Material of every particle.
    material: &'a [u16],
    /// K
    temperature: &'a [Real],
}

impl Interface<'_> {
    /// k(T_i) of particle i, W/(m K) (0 without conductivities).
    fn conductivity_of(&self, i: usize) -> Real {
        self.conductivity
            .get(self.material[i] as usize)
            .map_or(0.0, |nodes| {
                sph_fluid::heat::enthalpy::table(nodes, self.temperature[i])
            })
    }

    /// T_i between a (conductivity `k_a`) and b, K.
    fn temperature(&self, a: usize, k_a: Real, b: usize) -> Real {
        let t = self.temperature;
        let k_b = self.conductivity_of(b);
        if k_a + k_b > 0.0 {
            (k_a * t[a] + k_b * t[b]) / (k_a + k_b)
        } else {
            t[a]
        }
    }
}

/// Field the reaction writes its heat source to: the enthalpy H, J/kg.
pub const HEAT_FIELD: FieldId = ENTHALPY;
/// Field the reaction writes its gas source to: the gas carried, mol (per metre in 2D).
pub const GAS_FIELD: FieldId = GAS_MOLES_FIELD;

/// Pairs of body-local particles within 1.5 dx of each other (the
/// lattice's first shell), from the body-frame offsets.
pub fn lattice_adjacency<const D: usize>(offsets: &[Vector<D>], dx: Real) -> Vec<Vec<u32>> {
    let near2 = (1.5 * dx) * (1.5 * dx);
    (0..offsets.len())
        .map(|k| {
            (0..offsets.len())
                .filter(|&j| j != k && (offsets[j] - offsets[k]).norm_squared() < near2)
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::CubicSpline;

    #[test]
    fn carbothermic_rate_at_bath_temperature() {
        // docs/references.md: ~2.2 mol/(m^2 s) at 1773 K.
        let r = Reaction::carbothermic().surface_rate(1773.0);
        assert!((r - 2.2).abs() < 0.1, "{r}");
        // Cold pellets do not react.
        assert!(Reaction::carbothermic().surface_rate(298.0) < 1e-20);
    }

    #[test]
    fn flat_face_integral_is_about_one_half() {
        // In the continuum the colour gradient integrates to 1 across the
        // face, half of it on each side.
        for h in [1.3, 2.0] {
            let g2 = flat_face_colour_integral::<CubicSpline, 2>(h);
            let g3 = flat_face_colour_integral::<CubicSpline, 3>(h);
            assert!(
                (g2 - 0.5).abs() < 0.02 && (g3 - 0.5).abs() < 0.03,
                "{h}: {g2} {g3}"
            );
        }
    }

    #[test]
    fn consumption_never_exceeds_inventory() {
        let mut pr = PelletReaction::new(Reaction::carbothermic(), vec![true], &[3], 1e-6, 1.0);
        pr.rates[0] = vec![1.0, 0.0, 1e3];
        let n0 = pr.inventory[0][0];
        pr.advance(1e-3);
        assert!((pr.inventory[0][0] - (n0 - 1e-3)).abs() < 1e-18);
        assert_eq!(pr.inventory[0][2], 0.0);
        assert!((pr.gas_generated[0] - (1e-3 + n0)).abs() < 1e-15);
        assert!(pr.reacted_fraction(0) > 0.0);
    }
}
