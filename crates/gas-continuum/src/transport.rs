//! Gas transport on the bath particles (docs/scenes.md, "[gas]"): a
//! `ScalarTransport` of the gas moles n_a per particle.
//!
//! The gas moves relative to the liquid with the slip u (closure.rs). With
//! the molar concentration chi_a = n_a / V_a (V_a = m_a / rho_a, the
//! particle's mixture volume), eq 9 in conservative form is
//! d n_a/dt = -V_a div(chi u)_a, written pairwise as
//!
//!   Q_ab = 2 V_a V_b chi_up s_ab,   s_ab = u_ab . grad_a W_ab / kappa,
//!
//! the moles a hands b per second (u_ab the pair's mean slip; chi_up the
//! donor's concentration reconstructed to the pair's midpoint, limited to
//! lie between the two particles' values: second-order upwind). Q_ba = -Q_ab exactly, so the
//! total changes only by sources and venting, to round-off, however the
//! bath moves. kappa = (1/D) sum_s |s|^2 |F(s)| dx^D over the lattice is
//! the pair sum's lattice factor: with it the flux through any lattice
//! plane is exactly chi u A (the continuum value of the sum is 1). The
//! limiter is the small stabilising diffusion the issue asks for: it acts
//! only at fronts and extrema, where it falls back to first-order upwind
//! (diffusivity ~ u h / 2).
//!
//! Venting: at a free-surface particle (surface.rs) the missing neighbours
//! act as gas-free sinks downstream: the particle vents
//! 2 n_a max(0, u_a . m_a) with m_a = -sum_b V_b grad_a W_ab / kappa. For
//! uniform gas rising through a flat surface that is exactly what the
//! particle receives from below, so the vent rate is chi u A.
//!
//! Which pressure gradient: by default the closure gets the mixture's own
//! hydrostatic gradient rho g, so the drag balance gives the gas a slip
//! (rho / rho_l) rho_l g / H, hindered by (1 - eps) in gassy bath. With
//! `sph_pressure_gradient` it gets the SPH gradient of the bath's
//! pressure instead. That is eq 11 literally, but in the paper's scene it
//! ran away: where gas gathered under the surface the bath swelled, its
//! pressure fell to the cavitation floor, the gradient and so the slip
//! vanished, and more gas gathered (a blob at eps_max with p = 0 under a
//! clear layer, measured at 1.5 s). The surface band always uses rho g.
//!
//! The slip is relaxed in time: a bath particle's slip follows the
//! closure's value at its pressure gradient with a relaxation time tau
//! (default 0.01 s). A weakly-compressible bath's pressure gradient carries
//! acoustic noise several times rho g (delta p ~ rho c delta v over h, with
//! periods ~ 2h/c ~ 0.5 ms); over tau the noise averages out while the
//! flow's own changes (tens of ms) pass. Without it the noisy slip diffuses
//! a plume's gas and vents it ~3x faster than the slip speed allows
//! (measured: residence time 0.038 s against 0.09 s with a constant slip).
//!
//! Swelling lag: the gas fraction the equation of state sees
//! (`GAS_FRACTION_FIELD`) follows the moles' own fraction at a bounded
//! rate, |d eps/dt| <= `swelling_rate` (default 10/s). A weakly-compressible
//! particle cannot expand faster than its sound speed allows: filling it
//! from 0 to eps_max within a step raised its pressure by c^2 rho eps
//! (~1e6 Pa in slag) and blew the bath apart beside a reacting pellet.
//! Expanding at d eps/dt costs an overpressure ~ rho c h d eps/dt, which at
//! 10/s stays below the hydrostatic head of a 0.1 m bath. The moles (and
//! the ledger) are not lagged, only the bath's volume response.
//!
//! Bounds: a donor never gives more than it holds (its outflows scale
//! down), and a receiver never fills past eps_max (inflows to it scale
//! down, and the gas stays with its donors): gas is held, never deleted.
//! With the hand-over (`hand_over`, `[bubbles.from_continuum]`) the held
//! gas is not spilled: `update_derived` publishes it as `GAS_EXCESS`, the
//! bubbles take it as sinks on this field (`accept_sources` books them as
//! `to_bubbles`), and it leaves as discrete bubbles.
//! The explicit update is monotone for dt k_a <= 1 with k_a the
//! particle's outflow coefficient; the transport sub-cycles to keep
//! dt k_a <= 1/2 instead of limiting the flow step (a weak drag or a fast
//! source cannot collapse it).

use crate::ideal_gas::{molar_volume, volume_fraction};
use crate::surface::{DEFAULT_SURFACE_THRESHOLD, is_free_surface};
use crate::{DragClosure, FixedSource};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_fluid::Reduction;
use sph_fluid::fields::GAS_EXCESS;
use sph_fluid::heat::conduction::TEMPERATURE;
use sph_fluid::reduction::chunk_sums;
use sph_fluid::{
    FieldId, GAS_MOLES_FIELD, GasForm, Material, ParticleKind, Particles, Real, ScalarTransport,
    StepContext, Vector, gas_fraction_part, set_gas_fraction_part,
};
use sph_kernels::{Kernel, KernelKind, KernelShape, lattice_sum, with_kernel};

/// The gas ledger, mol (per metre in 2D): each total accumulated on its own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GasLedger {
    /// Sum of every source (reactions, fixed sources) over time.
    pub generated: Real,
    /// Sum of every particle's venting over time.
    pub vented: Real,
    /// Handed to the discrete bubbles (`[bubbles.from_continuum]`): what
    /// their sinks took from the particles, summed.
    pub to_bubbles: Real,
    /// What those sinks asked beyond a particle's moles (0 unless the gas
    /// left the particle between the ask and the take): gas the bubbles
    /// got that the continuum did not give, shown by the ledger across the
    /// forms, reported on its own.
    pub overdrawn: Real,
    /// In the bath at the start of the run (the blocks' `gas_fraction`).
    pub initial: Real,
    /// The part of `generated` the fixed sources (`[[gas_source]]`) made.
    pub fixed: Real,
}

/// Per-particle state of one transport evaluation (fluid particles only).
struct Local<const D: usize> {
    /// Mixture volume m/rho, m^3.
    volume: Vec<Real>,
    /// Slip velocity, m/s.
    slip: Vec<Vector<D>>,
    /// m_a (1/m) where the particle is at the free surface and venting is on, else 0.
    vent_direction: Vec<Vector<D>>,
    /// Moles that fill the particle to eps_max.
    capacity: Vec<Real>,
    /// Unit vector toward the walls and pellets within the support (0: none).
    solid_direction: Vec<Vector<D>>,
}

impl<const D: usize> Local<D> {
    /// Gas cannot enter a wall or pellet: beside one, the slip into it is
    /// removed and the gas slides along the surface (round a pellet,
    /// instead of piling up beneath it).
    fn slide_along_solids(&mut self) {
        for (u, n) in self.slip.iter_mut().zip(&self.solid_direction) {
            let into = u.dot(n);
            if into > 0.0 {
                *u -= n * into;
            }
        }
    }
}

/// Eq 9: the gas moles carried by the bath particles, moved by the slip and
/// vented at the free surface.
pub struct GasTransport<const D: usize> {
    /// The drag law that sets the slip velocity.
    pub closure: Box<dyn DragClosure<D>>,
    /// Pressure above the bath, Pa; the gas's absolute pressure is this plus the bath's gauge pressure.
    pub ambient_pressure: Real,
    /// Gas temperature where the particles carry none (no [heat]), K.
    pub temperature: Real,
    /// Largest gas fraction a particle takes in (0 < eps_max < 1).
    pub max_fraction: Real,
    /// Gas reaching the free surface leaves the bath (off: a closed lid).
    pub vent: bool,
    /// Shepard sum below which a particle is at the free surface (surface.rs).
    pub surface_threshold: Real,
    /// Fixed gas sources (lances, porous plugs).
    pub sources: Vec<FixedSource<D>>,
    /// Gas generated and vented so far, mol (per metre in 2D).
    pub ledger: GasLedger,
    /// Feed the closure the SPH pressure gradient (else the mixture's
    /// hydrostatic rho g: see `GasTransport::new`).
    pub sph_pressure_gradient: bool,
    /// tau of the slip's relaxation, s (0: the instantaneous slip).
    pub slip_relaxation_time: Real,
    /// The relaxed slip by particle id, m/s.
    relaxed_slip: Vec<Vector<D>>,
    /// Largest |d eps/dt| of the swelling, 1/s (infinite: no lag).
    pub swelling_rate: Real,
    /// The gas fraction the equation of state sees after this step, by
    /// storage index (written by `update_derived` in the same step).
    swelling: Vec<Real>,
    /// Sub-steps of the last transport step (0: it waited for its clock).
    pub last_substeps: usize,
    /// Run the transport on its own, longer clock (module docs).
    pub multirate: bool,
    /// Flow time accumulated since the transport last ran, s.
    pending: Real,
    /// The largest outflow coefficient at the last evaluation, 1/s.
    k_max: Real,
    /// Reference density and background pressure by material id.
    reference_density: Vec<Real>,
    background_pressure: Vec<Real>,
    /// kappa (module docs), 1.
    kappa: Real,
    /// W(0) at the run's smoothing length, 1/m^D.
    w_self: Real,
    /// Publish the moles held beyond each particle's capacity
    /// (`GAS_EXCESS`) for the bubbles to take (`[bubbles.from_continuum]`).
    pub hand_over: bool,
}

impl<const D: usize> GasTransport<D> {
    /// The transport with `closure`'s slip for a fluid of these materials,
    /// kernel, spacing dx, m, and smoothing length h, m; the other settings
    /// take their defaults (101325 Pa above the bath, 1773 K, eps_max = 0.3,
    /// venting on).
    pub fn new(
        closure: Box<dyn DragClosure<D>>,
        materials: &[Material],
        kernel: KernelKind,
        spacing: Real,
        smoothing_length: Real,
    ) -> Self {
        let ratio = smoothing_length / spacing;
        let (kappa, w_self) = with_kernel!(kernel, K => (
            lattice_flux_factor::<K, D>(ratio),
            Kernel::<K, D>::new(smoothing_length).w(0.0),
        ));
        Self {
            closure,
            ambient_pressure: crate::config::default_ambient_pressure(),
            temperature: 1773.0,
            max_fraction: 0.3,
            vent: true,
            surface_threshold: DEFAULT_SURFACE_THRESHOLD,
            sources: Vec::new(),
            ledger: GasLedger::default(),
            sph_pressure_gradient: false,
            slip_relaxation_time: 0.01,
            relaxed_slip: Vec::new(),
            swelling_rate: 10.0,
            swelling: Vec::new(),
            last_substeps: 0,
            multirate: true,
            pending: 0.0,
            k_max: 0.0,
            reference_density: materials.iter().map(|m| m.density).collect(),
            background_pressure: materials.iter().map(|m| m.background_pressure).collect(),
            kappa,
            w_self,
            hand_over: false,
        }
    }

    /// Absolute gas pressure at particle a, Pa (kept above a tenth of the
    /// ambient: a splash under tension does not make the gas infinite).
    #[inline(always)]
    fn gas_pressure(&self, p: &Particles<D>, a: usize) -> Real {
        let gauge = p.pressure[a] - self.background_pressure[p.material[a] as usize];
        (self.ambient_pressure + gauge).max(0.1 * self.ambient_pressure)
    }

    /// Molar volume of the gas at particle a, m^3/mol.
    #[inline(always)]
    pub fn molar_volume_at(
        &self,
        p: &Particles<D>,
        temperature: Option<&[Real]>,
        a: usize,
    ) -> Real {
        let t = temperature.map_or(self.temperature, |t| t[a]);
        molar_volume(t, self.gas_pressure(p, a))
    }

    /// Liquid volume m / rho0 of particle a, m^3.
    #[inline(always)]
    fn liquid_volume(&self, p: &Particles<D>, a: usize) -> Real {
        p.mass[a] / self.reference_density[p.material[a] as usize]
    }

    /// eps of every particle (0 off the bath) from the moles `n`, at most
    /// eps_max: moles beyond a particle's capacity (a source into a full
    /// particle with no bath around to spill to) are held in it, counted in
    /// the ledger and passed on by the fluxes, but do not swell it further.
    pub fn fractions(&self, p: &Particles<D>, n: &[Real]) -> Vec<Real> {
        let temperature = p.scalar(TEMPERATURE);
        (0..p.len())
            .into_par_iter()
            .map(|a| {
                if p.kind[a] != ParticleKind::Fluid {
                    return 0.0;
                }
                let vg = n[a] * self.molar_volume_at(p, temperature, a);
                volume_fraction(vg, self.liquid_volume(p, a)).min(self.max_fraction)
            })
            .collect()
    }

    /// Moles that fill particle a to eps_max.
    fn capacity(&self, p: &Particles<D>, temperature: Option<&[Real]>, a: usize) -> Real {
        let e = self.max_fraction;
        e / (1.0 - e) * self.liquid_volume(p, a) / self.molar_volume_at(p, temperature, a)
    }

    /// Slip, vent directions and capacities at the current state.
    fn local(&self, ctx: &StepContext<D>, eps: &[Real]) -> Local<D> {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let g = ctx.config.gravity;
        let kappa = self.kappa;
        let needs_gradient = self.closure.needs_pressure_gradient();
        // The density that weighs (sph_fluid::weight_density), for the
        // hydrostatic gradient.
        let weight = |a: usize| {
            let rho0 = ctx.config.materials[p.material[a] as usize].density;
            sph_fluid::weight_density(p.density[a], Some(eps), a, rho0)
        };
        let temperature = p.scalar(TEMPERATURE);
        let volume: Vec<Real> = (0..p.len()).map(|a| p.mass[a] / p.density[a]).collect();
        let shepard: Vec<Real> = (0..p.len())
            .into_par_iter()
            .map(|a| {
                if p.kind[a] != ParticleKind::Fluid {
                    return 1.0;
                }
                let pairs = nl.of(a);
                let mut s = volume[a] * self.w_self;
                for k in 0..pairs.len() {
                    s += volume[pairs.index[k] as usize] * pairs.w[k];
                }
                s
            })
            .collect();
        let per: Vec<(Vector<D>, Vector<D>, Real, Vector<D>)> = (0..p.len())
            .into_par_iter()
            .map(|a| {
                let zero = Vector::<D>::zeros();
                if p.kind[a] != ParticleKind::Fluid {
                    return (zero, zero, 0.0, zero);
                }
                let pairs = nl.of(a);
                // The band within a support of the surface vents: the rows
                // below the top one also lose pairs to the empty side.
                let mut near_surface = is_free_surface(shepard[a], self.surface_threshold);
                let mut missing = zero;
                let mut towards_solid = zero;
                let mut moment = nalgebra::SMatrix::<Real, D, D>::zeros();
                let mut diff = zero;
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    let r = ctx.r_ab(a, b);
                    let grad = r * pairs.grad_factor[k];
                    near_surface |= p.kind[b] == ParticleKind::Fluid
                        && is_free_surface(shepard[b], self.surface_threshold);
                    missing -= grad * volume[b];
                    if p.kind[b].is_solid() {
                        towards_solid += grad * volume[b];
                    }
                    if needs_gradient {
                        // L = sum V_b (r_b - r_a) (x) grad_a W_ab; g = sum V_b (p_b - p_a) grad_a W_ab.
                        moment -= (r * grad.transpose()) * volume[b];
                        diff += grad * (volume[b] * (p.pressure[b] - p.pressure[a]));
                    }
                }
                let grad_p = if needs_gradient && (near_surface || !self.sph_pressure_gradient) {
                    // In the surface band the SPH gradient is unreliable
                    // (truncated support, pressures at the cavitation
                    // floor): it read near zero there and the gas piled up
                    // under the surface. The band is in hydrostatic
                    // balance with its own weight: grad P = rho_w g.
                    g * weight(a)
                } else if needs_gradient {
                    // First-order consistent (exact for a linear pressure,
                    // also at the free surface); plain where L degenerates.
                    // (A half support at a flat surface doubles |L^-1|; a
                    // splash of a few particles makes it blow up.)
                    let ceiling = 5.0 * (D as Real).sqrt() / kappa;
                    match moment.try_inverse() {
                        Some(inv) if inv.norm() < ceiling => inv.transpose() * diff,
                        _ => diff / kappa,
                    }
                } else {
                    zero
                };
                let slip = self.closure.slip_velocity(&grad_p, &g, eps[a]);
                let norm = towards_solid.norm();
                let solid = if norm > 0.0 {
                    towards_solid / norm
                } else {
                    zero
                };
                let vent = if self.vent && near_surface {
                    missing / kappa
                } else {
                    zero
                };
                (slip, vent, self.capacity(p, temperature, a), solid)
            })
            .collect();
        Local {
            volume,
            slip: per.iter().map(|x| x.0).collect(),
            vent_direction: per.iter().map(|x| x.1).collect(),
            capacity: per.iter().map(|x| x.2).collect(),
            solid_direction: per.iter().map(|x| x.3).collect(),
        }
    }

    /// One explicit sub-step of size dt of the limited upwind fluxes; returns
    /// the moles vented and the largest outflow coefficient k_a (1/s, the
    /// outflow per mole held at a uniform concentration).
    fn flux_step(
        &self,
        ctx: &StepContext<D>,
        loc: &Local<D>,
        n: &mut [Real],
        dt: Real,
    ) -> (Real, Real) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let inv_kappa = 1.0 / self.kappa;
        let fluid = |a: usize| p.kind[a] == ParticleKind::Fluid;
        let chi = |a: usize| n[a] / loc.volume[a];
        let vent_coefficient = |a: usize| 2.0 * loc.slip[a].dot(&loc.vent_direction[a]).max(0.0);
        // Second-order upwind: the donor's concentration extrapolated to the
        // pair's midpoint with its gradient, kept between the two values
        // (a limited linear reconstruction). First-order upwinding smeared
        // the Kynch front over ~sqrt(u h t) and missed the vented curve by
        // 7 % at t = D / u_s.
        let grad: Vec<Vector<D>> = (0..p.len())
            .into_par_iter()
            .map(|a| {
                let mut g = Vector::<D>::zeros();
                if fluid(a) {
                    let pairs = nl.of(a);
                    for k in 0..pairs.len() {
                        let b = pairs.index[k] as usize;
                        if fluid(b) {
                            let w = ctx.r_ab(a, b) * (pairs.grad_factor[k] * inv_kappa);
                            g += w * (loc.volume[b] * (chi(b) - chi(a)));
                        }
                    }
                }
                g
            })
            .collect();
        // Pair a-b (k-th of a): s_ab and the flux it carries, moles/s from
        // a to b (negative: b to a). Antisymmetric bit for bit: r_ba = -r_ab.
        let pair_flux = |a: usize, k: usize, b: usize| -> (Real, Real) {
            let r = ctx.r_ab(a, b);
            let u = (loc.slip[a] + loc.slip[b]) * 0.5;
            let s = u.dot(&r) * (nl.of(a).grad_factor[k] * inv_kappa);
            let vv = 2.0 * (loc.volume[a] * loc.volume[b]);
            let q = if s > 0.0 {
                let (cu, cd) = (chi(a), chi(b));
                let face = (cu - 0.5 * grad[a].dot(&r)).clamp(cu.min(cd), cu.max(cd));
                vv * face * s
            } else if s < 0.0 {
                let (cu, cd) = (chi(b), chi(a));
                // r_a - r_b from b's side is +r: the midpoint lies along it.
                let face = (cu + 0.5 * grad[b].dot(&r)).clamp(cu.min(cd), cu.max(cd));
                vv * face * s
            } else {
                0.0
            };
            (s, q)
        };
        // Raw outflow and inflow of every particle: the donor factor keeps
        // the outflow within the moles held, the receiver factor the inflow
        // within the room left (raw inflow bounds the limited one).
        let factors: Vec<(Real, Real, Real)> = (0..p.len())
            .into_par_iter()
            .map(|a| {
                if !fluid(a) {
                    return (0.0, 0.0, 0.0);
                }
                let pairs = nl.of(a);
                let mut out = n[a] * vent_coefficient(a);
                let mut inflow = 0.0;
                let mut k_a = vent_coefficient(a);
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    if !fluid(b) {
                        continue;
                    }
                    let (s, q) = pair_flux(a, k, b);
                    if q > 0.0 {
                        out += q;
                    } else {
                        inflow -= q;
                    }
                    k_a += 2.0 * loc.volume[b] * s.max(0.0);
                }
                let donor = if out * dt > n[a] {
                    n[a] / (out * dt)
                } else {
                    1.0
                };
                let room = (loc.capacity[a] - n[a]).max(0.0);
                let receiver = if inflow * dt > room {
                    room / (inflow * dt)
                } else {
                    1.0
                };
                (donor, receiver, k_a)
            })
            .collect();
        let donor = |a: usize| factors[a].0;
        let receiver = |a: usize| factors[a].1;
        let changes: Vec<(Real, Real)> = (0..p.len())
            .into_par_iter()
            .map(|a| {
                if !fluid(a) {
                    return (0.0, 0.0);
                }
                let pairs = nl.of(a);
                let mut change = 0.0;
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    if !fluid(b) {
                        continue;
                    }
                    let (_, q) = pair_flux(a, k, b);
                    if q > 0.0 {
                        change -= donor(a) * receiver(b) * q;
                    } else if q < 0.0 {
                        change -= donor(b) * receiver(a) * q;
                    }
                }
                let vented = donor(a) * n[a] * vent_coefficient(a) * dt;
                (change * dt - vented, vented)
            })
            .collect();
        let k_max = factors.iter().map(|f| f.2).fold(0.0, Real::max);
        let mut vented = 0.0;
        for (a, (dn, v)) in changes.into_iter().enumerate() {
            // Round-off can leave -1e-30 in an emptied donor.
            n[a] = (n[a] + dn).max(0.0);
            vented += v;
        }
        (vented, k_max)
    }

    /// Moves gas out of particles over eps_max into bath neighbours with
    /// room, in proportion to W_ab times the room; what finds no room stays
    /// (held). Conservative: each pair's transfer is computed once.
    fn spill(&self, ctx: &StepContext<D>, n: &mut [Real]) {
        if self.hand_over {
            // The held gas becomes bubbles where it is made (handover.rs
            // of bubbles-dem) instead of spreading sideways.
            return;
        }
        let p = ctx.particles;
        let temperature = p.scalar(TEMPERATURE);
        let fluid = |a: usize| p.kind[a] == ParticleKind::Fluid;
        let cap: Vec<Real> = (0..p.len())
            .map(|a| {
                if fluid(a) {
                    self.capacity(p, temperature, a)
                } else {
                    0.0
                }
            })
            .collect();
        if !(0..p.len()).any(|a| fluid(a) && n[a] > cap[a]) {
            return;
        }
        let nl = ctx.neighbours;
        let excess: Vec<Real> = (0..p.len()).map(|a| (n[a] - cap[a]).max(0.0)).collect();
        let room: Vec<Real> = (0..p.len())
            .map(|a| {
                if fluid(a) {
                    (cap[a] - n[a]).max(0.0)
                } else {
                    0.0
                }
            })
            .collect();
        // Offer o_ab = excess_a W_ab room_b / sum_c W_ac room_c.
        let weight: Vec<Real> = (0..p.len())
            .map(|a| {
                if excess[a] <= 0.0 {
                    return 0.0;
                }
                let pairs = nl.of(a);
                let total: Real = (0..pairs.len())
                    .map(|k| pairs.w[k] * room[pairs.index[k] as usize])
                    .sum();
                if total > 0.0 { excess[a] / total } else { 0.0 }
            })
            .collect();
        let offer = |a: usize, k: usize, b: usize| weight[a] * nl.of(a).w[k] * room[b];
        // Each receiver takes the fraction of its offers that fits.
        let take: Vec<Real> = (0..p.len())
            .map(|b| {
                if room[b] <= 0.0 {
                    return 0.0;
                }
                let pairs = nl.of(b);
                let mut offered = 0.0;
                for k in 0..pairs.len() {
                    let a = pairs.index[k] as usize;
                    if weight[a] > 0.0 {
                        offered += weight[a] * pairs.w[k] * room[b];
                    }
                }
                if offered > room[b] {
                    room[b] / offered
                } else {
                    1.0
                }
            })
            .collect();
        let delta: Vec<Real> = (0..p.len())
            .map(|a| {
                let pairs = nl.of(a);
                let mut d = 0.0;
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    if weight[a] > 0.0 && room[b] > 0.0 {
                        d -= offer(a, k, b) * take[b];
                    }
                    if weight[b] > 0.0 && room[a] > 0.0 {
                        // W_ab = W_ba: the offer b makes to a.
                        d += weight[b] * pairs.w[k] * room[a] * take[a];
                    }
                }
                d
            })
            .collect();
        n.iter_mut()
            .zip(delta)
            .for_each(|(v, d)| *v = (*v + d).max(0.0));
    }

    /// Relaxes each particle's slip toward `slip` (the closure's value now)
    /// over tau, and puts the relaxed value in its place. A particle seen
    /// for the first time starts from the closure's hydrostatic slip.
    fn relax_slip(&mut self, ctx: &StepContext<D>, slip: &mut [Vector<D>], dt: Real) {
        if self.slip_relaxation_time <= 0.0 {
            return;
        }
        let p = ctx.particles;
        let g = ctx.config.gravity;
        let max_id = p.id.iter().copied().max().map_or(0, |m| m as usize + 1);
        if self.relaxed_slip.len() < max_id {
            self.relaxed_slip
                .resize(max_id, Vector::<D>::repeat(Real::NAN));
        }
        let alpha = 1.0 - (-dt / self.slip_relaxation_time).exp();
        for (a, u) in slip.iter_mut().enumerate() {
            if p.kind[a] != ParticleKind::Fluid {
                continue;
            }
            let r = &mut self.relaxed_slip[p.id[a] as usize];
            if r[0].is_nan() {
                let rho0 = ctx.config.materials[p.material[a] as usize].density;
                let eps = p.scalar(sph_fluid::GAS_FRACTION_FIELD);
                let weight = sph_fluid::weight_density(p.density[a], eps, a, rho0);
                *r = self.closure.slip_velocity(&(g * weight), &g, 0.0);
            }
            *r += (*u - *r) * alpha;
            *u = *r;
        }
    }

    /// The gas fraction the equation of state is to see after this step:
    /// the current one (the particles' `GAS_FRACTION_FIELD`, which is the
    /// lag's whole state) moved toward the fraction of the moles `n` by at
    /// most `swelling_rate` dt (module docs). `update_derived` writes it.
    fn advance_swelling(&mut self, p: &Particles<D>, n: &[Real], dt: Real) {
        let target = self.fractions(p, n);
        let step = self.swelling_rate * dt;
        self.swelling = match gas_fraction_part(p, GasForm::Continuum) {
            Some(current) if step.is_finite() => target
                .par_iter()
                .zip(current.par_iter())
                .map(|(&t, &c)| c + (t - c).clamp(-step, step))
                .collect(),
            _ => target,
        };
    }

    /// Sum of the moles over the bath particles, its partials combined in
    /// order (the assembly's and the ledgers' single-process total).
    pub fn in_bath(p: &Particles<D>, n: &[Real]) -> Real {
        sph_fluid::SingleProcess.sum(&Self::in_bath_parts(p, n))
    }

    /// The partial sums of the moles over the bath particles
    /// (`sph_fluid::reduction::chunk_sums`), for a `Reduction` to combine.
    pub fn in_bath_parts(p: &Particles<D>, n: &[Real]) -> Vec<Real> {
        sph_fluid::reduction::fluid_chunk_sums(p, n)
    }
}

/// kappa = (1/D) sum_s |s|^2 |F(|s|)| over the unit lattice (dx = 1).
pub fn lattice_flux_factor<K: KernelShape, const D: usize>(h_over_dx: Real) -> Real {
    -lattice_sum::<K, D>(h_over_dx, |s, f| s.norm_squared() * f) / D as Real
}

impl<const D: usize> ScalarTransport<D> for GasTransport<D> {
    fn field(&self) -> FieldId {
        GAS_MOLES_FIELD
    }

    /// Reads wall particles only as neighbours of fluid particles (a wall holds no gas: its spill terms vanish).
    fn reads_wall_wall_pairs(&self, _: &sph_fluid::Particles<D>) -> bool {
        false
    }

    fn rate(&self, ctx: &StepContext<D>, out: &mut [Real]) {
        // The instantaneous rate with no limiting (for inspection; the step uses `integrate`).
        let p = ctx.particles;
        let Some(n) = p.scalar(GAS_MOLES_FIELD) else {
            return;
        };
        let mut m = n.to_vec();
        let eps = self.fractions(p, n);
        let mut loc = self.local(ctx, &eps);
        loc.slide_along_solids();
        let dt = 1e-12;
        let _ = self.flux_step(ctx, &loc, &mut m, dt);
        for a in 0..p.len() {
            out[a] = (m[a] - n[a]) / dt;
        }
    }

    fn max_stable_dt(&self, _ctx: &StepContext<D>) -> Option<Real> {
        // Sub-cycles instead (module docs).
        None
    }

    fn integrate(&mut self, ctx: &StepContext<D>, values: &mut [Real], dt: Real) -> usize {
        let p = ctx.particles;
        // The gas's own clock: the slip moves gas ~u dt / h = 1/40 of a
        // kernel per flow step, so the transport runs once its accumulated
        // step reaches 1/4 of its outflow limit 1/k_max (of the last
        // evaluation), not every flow step.
        self.pending += dt;
        let due = self.k_max <= 0.0 || self.pending * self.k_max >= 0.25 || !self.multirate;
        let mut substeps = 0;
        if due {
            let step = std::mem::take(&mut self.pending);
            let eps = self.fractions(p, values);
            let mut loc = self.local(ctx, &eps);
            self.relax_slip(ctx, &mut loc.slip, step);
            loc.slide_along_solids();
            // dt k <= 1/2 per sub-step (k from the last evaluation); capped
            // so a splash with a wild pressure gradient cannot stall the run
            // (the donor limit keeps it bounded).
            substeps = ((2.0 * step * self.k_max).ceil() as usize).clamp(1, 64);
            let sub = step / substeps as Real;
            for _ in 0..substeps {
                let (vented, k_max) = self.flux_step(ctx, &loc, values, sub);
                self.ledger.vented += vented;
                self.k_max = k_max;
            }
        }
        // Fixed sources, then a spill of what overfills.
        if !self.sources.is_empty() {
            let mut rate = vec![0.0; p.len()];
            let mut placed = 0.0;
            for s in &self.sources {
                placed += s.add_rates(p, ctx.time, &mut rate);
            }
            values.iter_mut().zip(&rate).for_each(|(v, r)| *v += dt * r);
            self.ledger.generated += dt * placed;
            self.ledger.fixed += dt * placed;
            self.spill(ctx, values);
        }
        self.advance_swelling(p, values, dt);
        self.last_substeps = substeps;
        substeps
    }

    fn accept_sources(
        &mut self,
        ctx: &StepContext<D>,
        values: &mut [Real],
        rate: &[Real],
        dt: Real,
    ) {
        let p = ctx.particles;
        // Sinks are the bubbles taking held gas (the hand-over); sources,
        // reactions. Each is accumulated on its own.
        let (mut added, mut taken, mut overdrawn) = (0.0, 0.0, 0.0);
        for a in 0..p.len() {
            if p.kind[a] != ParticleKind::Fluid || rate[a] == 0.0 {
                continue;
            }
            let dn = dt * rate[a];
            if dn > 0.0 {
                added += dn;
            } else {
                // What the particle has to give is what it gives.
                let short = (-dn - values[a]).max(0.0);
                taken -= dn + short;
                overdrawn += short;
            }
            values[a] = (values[a] + dn).max(0.0);
        }
        self.ledger.generated += added;
        self.ledger.to_bubbles += taken;
        self.ledger.overdrawn += overdrawn;
        self.spill(ctx, values);
    }

    fn update_derived(&self, particles: &mut Particles<D>) {
        let Some(n) = particles.scalar(GAS_MOLES_FIELD) else {
            return;
        };
        if self.hand_over {
            let temperature = particles.scalar(TEMPERATURE);
            let excess: Vec<Real> = (0..particles.len())
                .into_par_iter()
                .map(|a| {
                    if particles.kind[a] == ParticleKind::Fluid {
                        (n[a] - self.capacity(particles, temperature, a)).max(0.0)
                    } else {
                        0.0
                    }
                })
                .collect();
            particles.set_scalar(GAS_EXCESS, excess);
        }
        let Some(n) = particles.scalar(GAS_MOLES_FIELD) else {
            return;
        };
        let eps = if self.swelling.len() == particles.len() {
            self.swelling.clone()
        } else if gas_fraction_part(particles, GasForm::Continuum).is_some() {
            // Restored from a checkpoint: the field is the lag's state.
            return;
        } else {
            self.fractions(particles, n)
        };
        set_gas_fraction_part(particles, GasForm::Continuum, eps);
    }

    fn diagnostics(&self, ctx: &StepContext<D>) -> Vec<(String, Real)> {
        let p = ctx.particles;
        let n = p.scalar(GAS_MOLES_FIELD).unwrap_or(&[]);
        let temperature = p.scalar(TEMPERATURE);
        // Every total through the scheme's reduction (sph_fluid::reduction).
        let r = ctx.reduction;
        let fluid = |a: usize| p.kind[a] == ParticleKind::Fluid;
        let in_bath = r.sum(&Self::in_bath_parts(p, n));
        let volume = r.sum(&chunk_sums(p.len(), |a| {
            if fluid(a) {
                n[a] * self.molar_volume_at(p, temperature, a)
            } else {
                0.0
            }
        }));
        let held = r.sum(&chunk_sums(p.len(), |a| {
            if fluid(a) {
                (n[a] - self.capacity(p, temperature, a)).max(0.0)
            } else {
                0.0
            }
        }));
        let eps_max = r.max(gas_fraction_part(p, GasForm::Continuum).map_or(0.0, |e| {
            (0..p.len())
                .into_par_iter()
                .filter(|&a| fluid(a))
                .map(|a| e[a])
                .reduce(|| 0.0, Real::max)
        }));
        // The ledger holds this process's flows: reduced like the stock,
        // so the closure holds over every rank.
        let mut l = self.ledger;
        for flow in [
            &mut l.initial,
            &mut l.generated,
            &mut l.vented,
            &mut l.to_bubbles,
            &mut l.overdrawn,
        ] {
            *flow = r.sum(&[*flow]);
        }
        let mut out = vec![
            ("gas_generated [mol]".into(), l.generated),
            ("gas_in_bath [mol]".into(), in_bath),
            ("gas_vented [mol]".into(), l.vented),
            (
                "gas_ledger_error [mol]".into(),
                l.initial + l.generated - in_bath - l.vented - l.to_bubbles,
            ),
            ("gas_volume [m^3]".into(), volume),
            ("gas_fraction_max".into(), eps_max),
            ("gas_held [mol]".into(), held),
            ("gas_substeps".into(), self.last_substeps as Real),
        ];
        if self.hand_over {
            out.insert(3, ("gas_to_bubbles [mol]".into(), l.to_bubbles));
            out.insert(4, ("gas_overdrawn [mol]".into(), l.overdrawn));
        }
        out
    }

    fn save_state(&self) -> Result<Vec<u8>, String> {
        // Everything that steers the next steps: the gas clock too.
        let state = (self.ledger, &self.relaxed_slip, (self.pending, self.k_max));
        bincode::serde::encode_to_vec(state, bincode::config::standard())
            .map_err(|e| format!("gas state not encodable: {e}"))
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        type State<const D: usize> = (GasLedger, Vec<Vector<D>>, (Real, Real));
        let ((ledger, slip, (pending, k_max)), read): (State<D>, usize) =
            bincode::serde::decode_from_slice(bytes, bincode::config::standard())
                .map_err(|e| format!("gas state unreadable: {e}"))?;
        if read != bytes.len() {
            return Err(format!(
                "gas state is {} bytes, of which a state reads {read}: another version's",
                bytes.len()
            ));
        }
        self.ledger = ledger;
        self.relaxed_slip = slip;
        self.pending = pending;
        self.k_max = k_max;
        Ok(())
    }
}
