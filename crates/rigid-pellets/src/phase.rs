//! The pellets as a `DiscretePhase`: each step their bodies drift and place
//! their particles, read the fluid's force on them (the pressure and viscous
//! terms evaluated on their particles: `ParticleKind::Rigid`), add weight
//! and contacts, and kick (body.rs).
//!
//! Buoyancy with no drag law: a pellet particle is, to the fluid, a wall
//! particle (Adami et al. 2012) of flow mass rho_w dx^D (its volume is its
//! cell), whose pressure is extrapolated from the fluid including the
//! hydrostatic gradient of the bath's weighing density
//! (`sph_fluid::weight_density`). In a hydrostatic bath that extrapolation is exact for the
//! linear pressure field, so each pellet particle has the pressure and
//! density a bath particle would have there, the fluid around it stays in
//! balance, and the pressure forces on the pellet's particles sum to
//! -rho_0 V g with V = N dx^D, the sampled volume: exactly the weight of the
//! displaced bath. The body's own weight uses its real density over the same
//! volume, so a neutrally buoyant pellet feels no net force at all. (Treating
//! pellet particles as fluid of density 1860 in a bath of 5860 instead would
//! put the density ratio into the symmetric pressure term, whose pair force
//! then scales as rho_a/rho_b + rho_b/rho_a: 3.5 instead of 2 at this ratio.)
//! With the hydrostatic split (sph_fluid::hydrostatic) part of that weight
//! reaches the pellet as the analytic -grad p_ref term on its particles and
//! the rest through the pair term on p - p_ref; the sum is the same.
//!
//! A one-sided "consistent" body force (the symmetric term plus
//! 2 p_a / rho_a^2 m_a sum_b m_b grad W_ab over fluid and own-body
//! neighbours, exact for a uniform pressure) was tried and reverted: in a
//! bath at rest the symmetric term's reaction is exact by the fluid's own
//! force balance, and the correction broke it (neutral drift 0.08 -> 1.9
//! dx, floating fraction error 0.001 -> 0.19, measured).

use crate::shell::{self, ShellParticle};
use crate::{RigidBody, RigidDim, SoftContact};
use serde::{Deserialize, Serialize};
use sph_fluid::heat::conduction::TEMPERATURE;
use sph_fluid::{
    DiscretePhase, Exchange, ParticleKind, Particles, PhaseError, PhaseTable, Real, StepContext,
    Vector,
};
use sph_kernels::{Domain, Space};

type Ang<const D: usize> = <Space<D> as RigidDim<D>>::Angular;

/// One body's loads at an evaluation.
struct Loads<const D: usize>
where
    Space<D>: RigidDim<D>,
{
    /// From the fluid (pressure and viscous), N.
    fluid: Vector<D>,
    /// From contacts, N.
    contact: Vector<D>,
    /// The fluid's part of `torque`, N m.
    fluid_torque: Ang<D>,
    /// Fluid and contacts, about the centre of mass, N m.
    torque: Ang<D>,
    /// Another solid's particle within a kernel support.
    near: bool,
}

/// The rigid pellets as a discrete phase coupled to the fluid.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct PelletPhase<const D: usize>
where
    Space<D>: RigidDim<D>,
{
    /// One rigid body per pellet.
    pub bodies: Vec<RigidBody<D>>,
    /// m/s^2
    pub gravity: Vector<D>,
    /// The soft contact between pellets, and between pellets and walls.
    pub contact: SoftContact,
    /// Lattice spacing, m.
    pub spacing: Real,
    /// Whether some pellet particle had another solid's particle within the
    /// kernel support at the last evaluation (the contact limit applies).
    #[serde(default)]
    pub near_contact: bool,
    /// The surface reaction, if the scene has one (reaction.rs).
    #[serde(default)]
    pub reaction: Option<crate::PelletReaction>,
    /// Share of the reaction's gas that dissolves in the bath (the rest is
    /// released as gas), 1. From the scene, so not in the checkpoint.
    #[serde(skip)]
    pub dissolved_fraction: Real,
    /// Per body: the frozen bath that moves with it (shell.rs); empty
    /// without a solid fraction.
    #[serde(default)]
    pub shells: Vec<Vec<ShellParticle<D>>>,
    /// The shells of the step before (shell.rs, `drift_with_shell`).
    #[serde(default)]
    pub previous_shells: Vec<Vec<ShellParticle<D>>>,
    /// Per body: body-local particles within the lattice's first shell.
    #[serde(skip)]
    adjacency: Vec<Vec<Vec<u32>>>,
    /// (body, particle within body) by particle id; u32::MAX: not a pellet's.
    #[serde(skip)]
    lookup: Vec<(u32, u32)>,
    /// Current storage index of every body particle (refreshed each use).
    #[serde(skip)]
    index: Vec<Vec<usize>>,
    /// A particle found missing in `drift` or `exchange`, for `advance` to report.
    #[serde(skip)]
    lost: Option<PhaseError>,
}

impl<const D: usize> PelletPhase<D>
where
    Space<D>: RigidDim<D>,
{
    /// `restitution`: of pellet-pellet and pellet-wall contacts.
    pub fn new(
        bodies: Vec<RigidBody<D>>,
        gravity: Vector<D>,
        spacing: Real,
        restitution: Real,
    ) -> Self {
        let counts: Vec<usize> = bodies.iter().map(|b| b.offsets.len()).collect();
        let contact = SoftContact::for_bodies::<D>(spacing, &counts, gravity.norm(), restitution);
        let mut s = Self {
            bodies,
            gravity,
            contact,
            spacing,
            near_contact: false,
            dissolved_fraction: 0.0,
            reaction: None,
            shells: Vec::new(),
            previous_shells: Vec::new(),
            adjacency: Vec::new(),
            lookup: Vec::new(),
            index: Vec::new(),
            lost: None,
        };
        s.build_lookup();
        s
    }

    /// The phase as `save_state` wrote it (a checkpoint).
    pub fn from_state(bytes: &[u8]) -> Result<Self, PhaseError> {
        let (mut phase, _): (Self, usize) =
            bincode::serde::decode_from_slice(bytes, bincode::config::standard()).map_err(|e| {
                PhaseError {
                    phase: "pellets",
                    reason: format!("checkpoint state unreadable: {e}"),
                }
            })?;
        phase.build_lookup();
        Ok(phase)
    }

    fn build_lookup(&mut self) {
        let max_id = self
            .bodies
            .iter()
            .flat_map(|b| b.particle_ids.iter().copied())
            .max()
            .map_or(0, |m| m as usize + 1);
        self.lookup = vec![(u32::MAX, u32::MAX); max_id];
        for (bi, b) in self.bodies.iter().enumerate() {
            for (k, &id) in b.particle_ids.iter().enumerate() {
                self.lookup[id as usize] = (bi as u32, k as u32);
            }
        }
        self.index = self
            .bodies
            .iter()
            .map(|b| vec![usize::MAX; b.offsets.len()])
            .collect();
        if self.reaction.is_some() {
            self.adjacency = self
                .bodies
                .iter()
                .map(|b| crate::reaction::lattice_adjacency(&b.offsets, self.spacing))
                .collect();
        }
    }

    /// Adds a surface reaction to every pellet whose entry in `reactive` is true.
    pub fn with_reaction<K: sph_kernels::KernelShape>(
        mut self,
        reaction: crate::Reaction,
        reactive: Vec<bool>,
        h_over_dx: Real,
    ) -> Self {
        let counts: Vec<usize> = self.bodies.iter().map(|b| b.offsets.len()).collect();
        let flat = crate::reaction::flat_face_colour_integral::<K, D>(h_over_dx);
        let cell = self.spacing.powi(D as i32);
        self.reaction = Some(crate::PelletReaction::new(
            reaction, reactive, &counts, cell, flat,
        ));
        self.build_lookup();
        self
    }

    /// Dissolves `fraction` of the reaction's gas in the bath (the
    /// `DISSOLVED_GAS` field) and releases the rest.
    pub fn with_dissolved_fraction(mut self, fraction: Real) -> Self {
        self.dissolved_fraction = fraction;
        self
    }

    /// Gives the reaction the materials' conductivities k(T), `(T, k)`
    /// nodes in the fluid's material order, so its rate takes the
    /// interface temperature (reaction.rs); without them, the particle's.
    pub fn with_conductivity(mut self, conductivity: Vec<Vec<(Real, Real)>>) -> Self {
        if let Some(r) = &mut self.reaction {
            r.conductivity = conductivity;
        }
        self
    }

    /// Body of the particle at storage index `a`, if it is a pellet's.
    fn body_of(&self, p: &Particles<D>, a: usize) -> Option<usize> {
        if p.kind[a] != ParticleKind::Rigid {
            return None;
        }
        self.lookup
            .get(p.id[a] as usize)
            .and_then(|&(b, _)| (b != u32::MAX).then_some(b as usize))
    }

    /// Finds every body particle's storage index (storage is re-sorted by
    /// the fluid from time to time).
    fn refresh(&mut self, p: &Particles<D>) -> Result<(), PhaseError> {
        if self.lookup.is_empty() {
            self.build_lookup();
        }
        // Storage changes only when the fluid re-sorts: a check over the
        // pellets' own particles spares the scan of every particle.
        let current = self.bodies.iter().zip(&self.index).all(|(b, idx)| {
            idx.len() == b.particle_ids.len()
                && idx.iter().zip(&b.particle_ids).all(|(&a, &id)| {
                    a < p.len() && p.kind[a] == ParticleKind::Rigid && p.id[a] == id
                })
        });
        if current {
            return Ok(());
        }
        self.index = self.scan(p);
        for (bi, idx) in self.index.iter().enumerate() {
            if let Some(k) = idx.iter().position(|&a| a == usize::MAX) {
                return Err(PhaseError {
                    phase: "pellets",
                    reason: format!(
                        "pellet {} lost its particle id {} from the particle set",
                        bi + 1,
                        self.bodies[bi].particle_ids[k]
                    ),
                });
            }
        }
        Ok(())
    }

    /// Storage index of every body particle in `p` (usize::MAX: missing).
    fn scan(&self, p: &Particles<D>) -> Vec<Vec<usize>> {
        let mut index: Vec<Vec<usize>> = self
            .bodies
            .iter()
            .map(|b| vec![usize::MAX; b.offsets.len()])
            .collect();
        for a in 0..p.len() {
            if p.kind[a] != ParticleKind::Rigid {
                continue;
            }
            if let Some(&(b, k)) = self.lookup.get(p.id[a] as usize)
                && b != u32::MAX
            {
                index[b as usize][k as usize] = a;
            }
        }
        index
    }

    /// Velocity of the body's material point at world offset `arm`, m/s,
    /// with the body's velocity and angular velocity predicted to the end of
    /// the step (as the fluid's rates see its own).
    fn place(&self, bi: usize, dt: Real, p: &mut Particles<D>, domain: &Domain<D>) {
        let b = &self.bodies[bi];
        // Rigid acceleration of a material point: A + alpha x r + w x (w x r),
        // with alpha = I_world^-1 tau (the gyroscopic -w x L part left out:
        // second order in the slow spin of a pellet); A = alpha = 0 for a
        // prescribed body.
        // A body with a frozen shell (shell.rs) is placed at its current
        // velocity: its own loads include the shell's internal pair forces,
        // which the shell's projection cancels, and predicting with them
        // fed them back (the spin of a remelting pellet doubled every 5 ms,
        // measured).
        let shelled = |s: &Vec<Vec<ShellParticle<D>>>| s.get(bi).is_some_and(|s| !s.is_empty());
        let (acc, alpha) = if shelled(&self.shells) || shelled(&self.previous_shells) {
            (Vector::<D>::zeros(), <Space<D>>::zero_angular())
        } else {
            b.accelerations()
        };
        let v = b.velocity + acc * (0.5 * dt);
        let w = b.angular_velocity() + alpha * (0.5 * dt);
        for (k, &a) in self.index[bi].iter().enumerate() {
            let arm = b.arm(k);
            let mut x = b.position + arm;
            domain.wrap(&mut x);
            p.position[a] = x;
            let spin = <Space<D>>::cross(&w, &arm);
            p.wall_velocity[a] = v + spin;
            p.velocity[a] = p.wall_velocity[a];
            p.wall_acceleration[a] =
                acc + <Space<D>>::cross(&alpha, &arm) + <Space<D>>::cross(&w, &spin);
        }
    }

    /// Places every particle at its body's current pose (at set-up and
    /// after a restart), with the bodies' current velocities.
    pub fn place_all(
        &mut self,
        p: &mut Particles<D>,
        domain: &Domain<D>,
    ) -> Result<(), PhaseError> {
        self.refresh(p)?;
        for bi in 0..self.bodies.len() {
            self.place(bi, 0.0, p, domain);
        }
        Ok(())
    }

    /// Force from the fluid, force from contacts (N), their torque about
    /// the centre of mass (N m) on body `bi`, and whether another solid's
    /// particle is within a kernel support of one of its particles.
    fn loads_with_torque(&self, bi: usize, ctx: &StepContext<D>, acc: &[Vector<D>]) -> Loads<D> {
        let p = ctx.particles;
        let b = &self.bodies[bi];
        let domain = ctx.domain();
        let mut fluid = Vector::<D>::zeros();
        let mut contact = Vector::<D>::zeros();
        let mut fluid_torque: Ang<D> = <Space<D>>::zero_angular();
        let mut torque: Ang<D> = <Space<D>>::zero_angular();
        let mut near = false;
        for &a in &self.index[bi] {
            let arm = domain.displacement(&p.position[a], &b.position);
            // m_a times the pressure and viscous rates over fluid neighbours:
            // minus what this particle gives the fluid.
            let f = acc[a] * p.mass[a];
            let mut fc = Vector::<D>::zeros();
            let pairs = ctx.neighbours.of(a);
            for k in 0..pairs.len() {
                let o = pairs.index[k] as usize;
                // The lighter body of the pair sets the spring (a wall: this one).
                let pair_mass = match p.kind[o] {
                    ParticleKind::Fluid => continue,
                    ParticleKind::Boundary => b.mass,
                    ParticleKind::Rigid => match self.body_of(p, o) {
                        Some(other) if other != bi => b.mass.min(self.bodies[other].mass),
                        _ => continue,
                    },
                };
                near = true;
                let v_ab = p.wall_velocity[a] - p.wall_velocity[o];
                fc += self.contact.pair_force(&ctx.r_ab(a, o), &v_ab, pair_mass);
            }
            fluid += f;
            contact += fc;
            fluid_torque = fluid_torque + <Space<D>>::moment(&arm, &f);
            torque = torque + <Space<D>>::moment(&arm, &(f + fc));
        }
        Loads {
            fluid,
            contact,
            fluid_torque,
            torque,
            near,
        }
    }
}

/// Each reacting pellet's mass falls by the mass of the gas it released
/// (`Reaction::gas_molar_mass`), so its weight, and with the bath's
/// unchanged buoyancy its rise, follow the reaction. The product is porous
/// and keeps the pellet's volume: the density falls uniformly, so the
/// inertia scales with the mass. The gas leaves with the local velocity of
/// the body, carrying its share of momentum: the velocity and angular
/// velocity are unchanged (the angular momentum scales with the inertia).
fn lose_mass<const D: usize>(
    r: &crate::PelletReaction,
    bodies: &mut [RigidBody<D>],
    dt: Real,
    time: Real,
) -> Result<(), PhaseError>
where
    Space<D>: RigidDim<D>,
{
    if r.reaction.gas_molar_mass == 0.0 {
        return Ok(());
    }
    for (bi, b) in bodies.iter_mut().enumerate() {
        let lost = r.gas_rate[bi] * dt * r.reaction.gas_molar_mass;
        if lost == 0.0 {
            continue;
        }
        let mass = b.mass - lost;
        // The mass before any reaction: what is left plus all that left.
        let initial = b.mass + r.mass_lost(bi) - lost;
        if mass <= 0.01 * initial {
            return Err(PhaseError {
                phase: "pellets",
                reason: format!(
                    "pellet {} has lost {:.1} % of its mass to its gas at t = {time:.6} s: \
                     gas_molar_mass x gas_yield x reactant_density exceeds the pellet's density",
                    bi + 1,
                    100.0 * (1.0 - mass / initial)
                ),
            });
        }
        let ratio = mass / b.mass;
        b.mass = mass;
        b.inertia = b.inertia * ratio;
        b.angular_momentum = b.angular_momentum * ratio;
    }
    Ok(())
}

impl<const D: usize> DiscretePhase<D> for PelletPhase<D>
where
    Space<D>: RigidDim<D>,
{
    fn name(&self) -> &'static str {
        "pellets"
    }

    /// Reads wall particles only as neighbours of a pellet's own particles.
    fn reads_wall_wall_pairs(&self, _: &sph_fluid::Particles<D>) -> bool {
        false
    }

    fn drift(
        &mut self,
        p: &mut Particles<D>,
        half_velocity: &mut [Vector<D>],
        domain: &Domain<D>,
        dt: Real,
    ) {
        // A lost particle is reported by `advance`, which can fail.
        if let Err(e) = self.refresh(p) {
            self.lost = Some(e);
            return;
        }
        let index = shell::index_by_id(&[&self.shells, &self.previous_shells], p);
        for bi in 0..self.bodies.len() {
            let b = &mut self.bodies[bi];
            let none = Vec::new();
            let now = self.shells.get(bi).unwrap_or(&none);
            let before = self.previous_shells.get(bi).unwrap_or(&none);
            match (now.is_empty(), before.is_empty()) {
                (true, true) => {
                    b.kick_drift(dt);
                    domain.wrap(&mut b.position);
                }
                _ => {
                    b.half_kick(dt);
                    shell::drift_with_shell(
                        b,
                        (now, before),
                        &index,
                        (p, half_velocity),
                        domain,
                        dt,
                    );
                }
            }
            self.place(bi, dt, p, domain);
        }
    }

    fn exchange(&mut self, ctx: &StepContext<D>, acc: &[Vector<D>], out: &mut Exchange<D>) {
        if let Err(e) = self.refresh(ctx.particles) {
            self.lost = Some(e);
            return;
        }
        self.near_contact = false;
        for bi in 0..self.bodies.len() {
            let l = self.loads_with_torque(bi, ctx, acc);
            self.near_contact |= l.near;
            let b = &mut self.bodies[bi];
            b.fluid_force = l.fluid;
            b.contact_force = l.contact;
            b.force = l.fluid + l.contact + self.gravity * b.mass;
            b.fluid_torque = l.fluid_torque;
            b.torque = l.torque;
        }
        self.react(ctx, out);
    }

    fn advance(&mut self, ctx: &StepContext<D>, dt: Real) -> Result<(), PhaseError> {
        if let Some(e) = self.lost.take() {
            return Err(e);
        }
        if let Some(r) = &mut self.reaction {
            r.advance(dt);
            lose_mass(r, &mut self.bodies, dt, ctx.time)?;
        }
        for (bi, b) in self.bodies.iter_mut().enumerate() {
            b.half_kick(dt);
            let ok = b.position.iter().all(|x| x.is_finite())
                && b.velocity.iter().all(|x| x.is_finite())
                && <Space<D>>::angular_norm(&b.angular_momentum).is_finite();
            if !ok {
                return Err(PhaseError {
                    phase: "pellets",
                    reason: format!(
                        "pellet {} has a non-finite state at t = {:.6} s (force {:?})",
                        bi + 1,
                        ctx.time,
                        b.force.as_slice()
                    ),
                });
            }
            if !ctx.domain().contains(&b.position) {
                return Err(PhaseError {
                    phase: "pellets",
                    reason: format!(
                        "pellet {} left the domain at t = {:.6} s, centre {:?} m",
                        bi + 1,
                        ctx.time,
                        b.position.as_slice()
                    ),
                });
            }
        }
        if let Some(shells) = shell::find_shells(&self.bodies, &self.index, &self.shells, ctx) {
            self.previous_shells = std::mem::replace(&mut self.shells, shells);
        }
        Ok(())
    }

    fn max_stable_dt(&self) -> Option<Real> {
        // Contacts need their step only once solids are within a kernel
        // support of each other (no solid crosses 2h - dx in one step under
        // the acoustic limit).
        let mut dt = if self.near_contact {
            self.contact.max_dt
        } else {
            Real::INFINITY
        };
        // A body turns by at most 0.05 rad per step (the drift's accuracy).
        for b in &self.bodies {
            let w = <Space<D>>::angular_norm(&b.angular_velocity());
            if w > 0.0 {
                dt = dt.min(0.05 / w);
            }
        }
        dt.is_finite().then_some(dt)
    }

    fn save_state(&self) -> Result<Vec<u8>, PhaseError> {
        bincode::serde::encode_to_vec(self, bincode::config::standard()).map_err(|e| PhaseError {
            phase: "pellets",
            reason: format!("state not encodable: {e}"),
        })
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), PhaseError> {
        let restored = Self::from_state(bytes)?;
        let same = restored.bodies.len() == self.bodies.len()
            && restored
                .bodies
                .iter()
                .zip(&self.bodies)
                .all(|(a, b)| a.particle_ids == b.particle_ids);
        if !same {
            return Err(PhaseError {
                phase: "pellets",
                reason: format!(
                    "the checkpoint has {} pellets whose particles do not match these {}",
                    restored.bodies.len(),
                    self.bodies.len()
                ),
            });
        }
        let dissolved_fraction = self.dissolved_fraction;
        *self = restored;
        self.dissolved_fraction = dissolved_fraction;
        Ok(())
    }

    fn table(&self, ctx: &StepContext<D>) -> Option<PhaseTable> {
        let axes = ["x", "y", "z"];
        let mut columns = vec!["pellet".to_owned()];
        columns.extend(axes[..D].iter().map(|a| format!("{a} [m]")));
        columns.extend(
            <Space<D>>::orientation_names()
                .iter()
                .map(|s| s.to_string()),
        );
        columns.extend(axes[..D].iter().map(|a| format!("v{a} [m/s]")));
        let n_ang = <Space<D>>::angular_components(&<Space<D>>::zero_angular()).len();
        if n_ang == 1 {
            columns.push("omega [rad/s]".into());
        } else {
            columns.extend(axes.iter().map(|a| format!("omega_{a} [rad/s]")));
        }
        columns.extend(axes[..D].iter().map(|a| format!("fluid_force_{a} [N]")));
        if n_ang == 1 {
            columns.push("fluid_torque [N m]".into());
        } else {
            columns.extend(axes.iter().map(|a| format!("fluid_torque_{a} [N m]")));
        }
        columns.push("contact_force [N]".into());
        let temperature = ctx.particles.scalar(TEMPERATURE);
        if temperature.is_some() {
            columns.push("mean_temperature [K]".into());
        }
        columns.push("mass [kg]".into());
        let frozen = ctx
            .particles
            .scalar(sph_fluid::heat::SOLID_FRACTION)
            .is_some();
        let shell_mass = if frozen {
            columns.push("shell_mass [kg]".into());
            self.shell_masses(ctx.particles)
        } else {
            Vec::new()
        };
        if self.reaction.is_some() {
            columns.push("gas_rate [mol/s]".into());
            columns.push("gas_generated [mol]".into());
            columns.push("reacted_fraction".into());
        }
        // Indices as of the context's storage order.
        let index = self.scan(ctx.particles);
        let rows = self
            .bodies
            .iter()
            .enumerate()
            .map(|(bi, b)| {
                let mut row = vec![(bi + 1) as Real];
                row.extend(b.position.iter());
                row.extend(<Space<D>>::orientation_components(&b.orientation));
                row.extend(b.velocity.iter());
                row.extend(<Space<D>>::angular_components(&b.angular_velocity()));
                row.extend(b.fluid_force.iter());
                row.extend(<Space<D>>::angular_components(&b.fluid_torque));
                row.push(b.contact_force.norm());
                if let Some(t) = temperature {
                    let idx = &index[bi];
                    let sum: Real = idx
                        .iter()
                        .filter(|&&a| a != usize::MAX)
                        .map(|&a| t[a])
                        .sum();
                    row.push(sum / idx.len().max(1) as Real);
                }
                row.push(b.mass);
                if frozen {
                    row.push(shell_mass.get(bi).copied().unwrap_or(0.0));
                }
                if let Some(r) = &self.reaction {
                    row.push(r.gas_rate[bi]);
                    row.push(r.gas_generated[bi]);
                    row.push(r.reacted_fraction(bi));
                }
                row
            })
            .collect();
        Some(PhaseTable { columns, rows })
    }

    fn diagnostics(&self, ctx: &StepContext<D>) -> Vec<(String, Real)> {
        let mut out = Vec::new();
        if let Some(r) = &self.reaction {
            // This process's pellets' gas, combined by the reduction.
            let gas: Real = r.gas_generated.iter().sum();
            out.push(("reaction_gas [mol]".into(), ctx.reduction.sum(&[gas])));
        }
        if ctx
            .particles
            .scalar(sph_fluid::heat::SOLID_FRACTION)
            .is_some()
        {
            let masses = self.shell_masses(ctx.particles);
            out.push(("shell_mass [kg]".into(), ctx.reduction.sum(&masses)));
        }
        out
    }
}

impl<const D: usize> PelletPhase<D>
where
    Space<D>: RigidDim<D>,
{
    /// Mass of each body's frozen shell, kg (per metre in 2D).
    fn shell_masses(&self, p: &Particles<D>) -> Vec<Real> {
        let index = shell::index_by_id(&[&self.shells], p);
        self.shells
            .iter()
            .map(|s| {
                s.iter()
                    .filter_map(|m| index.get(m.id as usize).filter(|&&a| a != u32::MAX))
                    .map(|&a| p.mass[a as usize])
                    .sum()
            })
            .collect()
    }

    /// The reaction's rates at the current state and its sources (heat
    /// sink on the pellets' particles, gas on the bath beside them): the
    /// gas is only counted when the scene carries no gas field.
    fn react(&mut self, ctx: &StepContext<D>, out: &mut Exchange<D>) {
        let Some(reaction) = &mut self.reaction else {
            return;
        };
        let p = ctx.particles;
        let n = p.len();
        let mut heat = p.scalar(crate::reaction::HEAT_FIELD).map(|_| vec![0.0; n]);
        let dissolved = sph_fluid::fields::DISSOLVED_GAS;
        let split = self.dissolved_fraction > 0.0 && p.scalar(dissolved).is_some();
        let released = p.scalar(crate::reaction::GAS_FIELD).is_some();
        let mut gas = (released || split).then(|| vec![0.0; n]);
        let lookup = &self.lookup;
        for bi in 0..self.bodies.len() {
            let local_of = |a: usize| -> Option<usize> {
                if p.kind[a] != ParticleKind::Rigid {
                    return None;
                }
                lookup
                    .get(p.id[a] as usize)
                    .and_then(|&(b, k)| (b as usize == bi).then_some(k as usize))
            };
            reaction.evaluate(
                bi,
                ctx,
                &self.index[bi],
                &self.adjacency[bi],
                local_of,
                heat.as_deref_mut(),
                gas.as_deref_mut(),
            );
        }
        if let Some(h) = heat {
            out.scalar_sources.push((crate::reaction::HEAT_FIELD, h));
        }
        if let Some(mut g) = gas {
            if split {
                let f = self.dissolved_fraction;
                let into_liquid: Vec<Real> = g.iter().map(|&r| f * r).collect();
                out.scalar_sources.push((dissolved, into_liquid));
                g.iter_mut().for_each(|r| *r *= 1.0 - f);
            }
            if released {
                out.scalar_sources.push((crate::reaction::GAS_FIELD, g));
            }
        }
    }
}
