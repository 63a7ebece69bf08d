//! The frozen shell: bath that has frozen onto a pellet moves with it.
//!
//! A cold pellet in a bath with a melting range freezes a shell of bath
//! onto itself, which remelts as the pellet heats. Frozen bath particles
//! are still fluid particles to the SPH (they keep their enthalpy, their
//! pressure and their near-rigid viscosity, `solid_viscosity_ratio`), but
//! viscosity alone does not carry them with a moving pellet. So a bath
//! particle that is frozen (solid fraction at least `FROZEN`) or stiff (a
//! viscous number nu dt / h^2 above `STIFF` of the step's limit
//! `time.viscous_number`: a mushy particle whose viscosity the explicit
//! step could not follow) and that is joined to a pellet through a chain of
//! such particles, each within the kernel support of the next, belongs to
//! that pellet's shell, and the pellet and its shell move as one rigid
//! body. The support, not the lattice's first shell: the pellet feels the
//! viscous pair force of every particle in its support, and a frozen
//! particle two spacings away left out of the shell spun a remelting
//! pellet up unstably (doubling every 5 ms; measured with a reach of
//! 1.5 dx). So a crust separated from the pellet by less than a support of
//! melt still moves with it.
//!
//! Why the stiff ones too, and why a shell particle's viscosity is capped
//! at `STIFF` of the explicit limit while it is in the shell: the fluid
//! updates a stiff particle's viscous term implicitly, but the pellet
//! feels the pair's viscous force explicitly, and a light pellet beside
//! particles 1e4 times the melt's viscosity flipped its spin with a growth
//! of ~4.5 a step (measured: a 4 mm disc of 1860 kg/m^3 in a freezing bath
//! of 5860, dx 0.5 mm, blew up in 20 steps once its neighbours froze; with
//! the shell's stiff particles moved rigidly but left implicit, the growth
//! was ~3 a step, since the pellet's explicit pair force and the shell's
//! implicit update are not equal and opposite). With the cap, every pair
//! force between pellet and shell is explicit and antisymmetric, so the
//! projection cancels it exactly, and the shell's pairs with the bath
//! outside stay within the explicit limit. A stiff particle's velocity
//! relaxes to its neighbours' within a step anyway, so beside a pellet it
//! moves with it; the cap changes the harmonic-mean pair viscosity with
//! the bath outside (itself below the cap) by at most a factor 2.
//!
//! How, each step (`PelletPhase::drift`, after the body's first half kick):
//! the pellet and its shell particles, each with its own half-kicked
//! velocity, are replaced by the one rigid motion with the same linear
//! momentum and the same angular momentum about their common centre of
//! mass (the impulses between them are internal, so momentum is conserved
//! to round-off); the body takes that motion, and the shell particles the
//! rigid velocity at their points and their places at the body's new pose.
//! Forces on the shell (pressure, viscosity, weight) reach the body through
//! this projection, a step later, as the impulse they gave the particles.
//! A prescribed pellet carries its shell kinematically; a pinned one
//! conserves its angular momentum about the pin.
//!
//! Which particles form the shell is decided at the end of each step
//! (`PelletPhase::advance`, from the solid fractions the heat model has just
//! updated): a particle keeps the body-frame place it had while it stays
//! in the shell, and one that joins takes its current place.

use crate::{RigidBody, RigidDim};
use serde::{Deserialize, Serialize};
use sph_fluid::{ParticleKind, Particles, Real, StepContext, Vector};
use sph_kernels::{Domain, Space};

/// Solid fraction from which a bath particle can join a shell.
pub const FROZEN: Real = 0.5;
/// The fraction of `time.viscous_number` above which a particle's viscous
/// number makes it stiff for the shell (the diffusion number itself, not
/// the fluid's explicit step, which Cleary's stability bound may hold
/// lower: `ClearyViscosityEq4::explicit_kappa`). A quarter: the pellet, lighter than
/// the bath (1860 against 5860 kg/m^3 in the paper's scenes), is that much
/// more easily driven by a stiff neighbour than a bath particle is.
pub const STIFF: Real = 0.25;

/// One bath particle of a pellet's shell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct ShellParticle<const D: usize> {
    /// The particle's stable id.
    pub id: u64,
    /// Its place in the body frame, from the body's centre of mass, m.
    pub offset: Vector<D>,
    /// The most viscosity it has while in the shell, Pa s (module docs).
    pub viscosity_cap: Real,
}

/// Storage index by particle id (u32::MAX: none) for the ids in the sets
/// of `shells`; empty when no shell has a particle.
pub(crate) fn index_by_id<const D: usize>(
    shells: &[&[Vec<ShellParticle<D>>]],
    p: &Particles<D>,
) -> Vec<u32> {
    let ids = shells.iter().flat_map(|set| set.iter().flatten());
    let Some(max_id) = ids.map(|s| s.id).max() else {
        return Vec::new();
    };
    let mut index = vec![u32::MAX; max_id as usize + 1];
    for a in 0..p.len() {
        if let Some(slot) = index.get_mut(p.id[a] as usize) {
            *slot = a as u32;
        }
    }
    index
}

/// The shells at the end of a step: per body, the frozen bath chained to
/// its particles (`body_index`: their storage indices), each keeping its
/// old body-frame offset when it had one. `None` when the run has no
/// solid fraction.
pub(crate) fn find_shells<const D: usize>(
    bodies: &[RigidBody<D>],
    body_index: &[Vec<usize>],
    old: &[Vec<ShellParticle<D>>],
    ctx: &StepContext<D>,
) -> Option<Vec<Vec<ShellParticle<D>>>>
where
    Space<D>: RigidDim<D>,
{
    let p = ctx.particles;
    let solid = p.scalar(sph_fluid::heat::SOLID_FRACTION)?;
    let nl = ctx.neighbours;
    let mu = ctx.viscosities();
    let h = ctx.h();
    let stiff_nu = if ctx.dt > 0.0 {
        STIFF * ctx.config.limits.viscous_number * h * h / ctx.dt
    } else {
        Real::INFINITY
    };
    // A bath with no latent heat never freezes and has no stiff particles:
    // the shells stay empty without the per-step tables below.
    if !mu.varies() && !solid.iter().any(|&f| f >= FROZEN) {
        return Some(vec![Vec::new(); bodies.len()]);
    }
    let joins = |c: usize| {
        let rho0 = ctx.config.materials[p.material[c] as usize].density;
        solid[c] >= FROZEN || (mu.varies() && mu.get(c) / rho0 > stiff_nu)
    };
    // Old offsets by id.
    let old_index = index_by_id(&[old], p);
    let mut kept: Vec<Option<Vector<D>>> = vec![None; p.len()];
    for s in old.iter().flatten() {
        if let Some(&a) = old_index.get(s.id as usize)
            && a != u32::MAX
        {
            kept[a as usize] = Some(s.offset);
        }
    }
    let mut owner = vec![u32::MAX; p.len()];
    let mut shells = Vec::with_capacity(bodies.len());
    for (bi, b) in bodies.iter().enumerate() {
        let mut shell = Vec::new();
        let mut frontier: Vec<usize> = body_index[bi].clone();
        while let Some(a) = frontier.pop() {
            let pairs = nl.of(a);
            for k in 0..pairs.len() {
                let c = pairs.index[k] as usize;
                if p.kind[c] != ParticleKind::Fluid || owner[c] != u32::MAX || !joins(c) {
                    continue;
                }
                owner[c] = bi as u32;
                frontier.push(c);
                let offset = kept[c].unwrap_or_else(|| {
                    let arm = ctx.domain().displacement(&p.position[c], &b.position);
                    <Space<D>>::rotate_back(&b.orientation, &arm)
                });
                let rho0 = ctx.config.materials[p.material[c] as usize].density;
                shell.push(ShellParticle {
                    id: p.id[c],
                    offset,
                    viscosity_cap: rho0 * stiff_nu,
                });
            }
        }
        shells.push(shell);
    }
    Some(shells)
}

/// Moves one body and its shell as one rigid body over a step of `dt`
/// (module docs): the projection at the body's half-kicked state, the
/// body's drift, and the shell placed at the new pose. `index`: storage
/// index by id (`index_by_id`).
///
/// `previous`: the shell of the last step. Its pair forces with the body
/// are in the loads both half kicks used, so the projection takes in the
/// particles that have just left the shell too (their share of those
/// internal forces cancels, and they leave at the rigid velocity); only the
/// current shell is placed at the new pose. (Without them, a pellet whose
/// last shell particles remelted kicked itself down and them up, measured.)
pub(crate) fn drift_with_shell<const D: usize>(
    b: &mut RigidBody<D>,
    (shell, previous): (&[ShellParticle<D>], &[ShellParticle<D>]),
    index: &[u32],
    (p, half_velocity): (&mut Particles<D>, &mut [Vector<D>]),
    domain: &Domain<D>,
    dt: Real,
) where
    Space<D>: RigidDim<D>,
{
    let find = |s: &ShellParticle<D>| {
        let a = *index.get(s.id as usize)?;
        (a != u32::MAX).then_some((a as usize, s.offset))
    };
    let placed = shell.iter().filter_map(find).count();
    // The current shell first; then those that left it (the ids are few).
    let members: Vec<(usize, Vector<D>)> = shell
        .iter()
        .filter_map(find)
        .chain(
            previous
                .iter()
                .filter(|s| !shell.iter().any(|c| c.id == s.id))
                .filter_map(find),
        )
        .collect();
    // World arms from the body's centre at the start of the step.
    let arms: Vec<Vector<D>> = members
        .iter()
        .map(|(_, s)| <Space<D>>::rotate(&b.orientation, s))
        .collect();
    if b.prescribed.is_none() && !members.is_empty() {
        project(b, &members, &arms, &p.mass, half_velocity);
    }
    // The rigid velocity is both the half-step velocity the closing kick
    // starts from and the one the rates see (the body's own particles are
    // placed at its velocity too).
    let (v, w) = (b.velocity, b.angular_velocity());
    for ((a, _), arm) in members.iter().zip(&arms) {
        let rigid = v + <Space<D>>::cross(&w, arm);
        half_velocity[*a] = rigid;
        p.velocity[*a] = rigid;
    }
    b.drift(dt);
    domain.wrap(&mut b.position);
    for (a, s) in &members[..placed] {
        let mut x = b.position + <Space<D>>::rotate(&b.orientation, s);
        domain.wrap(&mut x);
        p.position[*a] = x;
    }
    if let Some(viscosity) = p.scalar_mut(sph_fluid::VISCOSITY_FIELD) {
        for (s, (a, _)) in shell
            .iter()
            .filter(|s| index.get(s.id as usize).is_some_and(|&a| a != u32::MAX))
            .zip(&members[..placed])
        {
            viscosity[*a] = viscosity[*a].min(s.viscosity_cap);
        }
    }
}

/// The rigid motion of body plus shell with their linear momentum (kept
/// for a pinned body: its centre does not move) and their angular momentum
/// about the common centre of mass (about the body's centre when pinned).
fn project<const D: usize>(
    b: &mut RigidBody<D>,
    members: &[(usize, Vector<D>)],
    arms: &[Vector<D>],
    mass: &[Real],
    velocity: &[Vector<D>],
) where
    Space<D>: RigidDim<D>,
{
    let shell_mass: Real = members.iter().map(|(a, _)| mass[*a]).sum();
    let total = b.mass + shell_mass;
    // Common centre, from the body's: c (zero for a pinned body, which
    // turns about its own centre).
    let c = if b.pinned {
        Vector::<D>::zeros()
    } else {
        members
            .iter()
            .zip(arms)
            .map(|((a, _), r)| r * mass[*a])
            .sum::<Vector<D>>()
            / total
    };
    let momentum = members
        .iter()
        .map(|(a, _)| velocity[*a] * mass[*a])
        .sum::<Vector<D>>()
        + b.velocity * b.mass;
    let v_c = if b.pinned {
        b.velocity
    } else {
        momentum / total
    };
    // About the common centre the frame's velocity drops out (the masses'
    // moment about it is zero); about a pin it does not, so a pinned body's
    // shell enters with its velocity relative to the pin.
    let frame = if b.pinned {
        b.velocity
    } else {
        Vector::<D>::zeros()
    };
    let mut spin = b.angular_momentum + <Space<D>>::moment(&(-c), &(b.velocity * b.mass));
    let back = |r: &Vector<D>| <Space<D>>::rotate_back(&b.orientation, r);
    let mut inertia = b.inertia + <Space<D>>::lattice_inertia(&[back(&(-c))], b.mass, 0.0);
    for ((a, _), r) in members.iter().zip(arms) {
        let d = r - c;
        spin = spin + <Space<D>>::moment(&d, &((velocity[*a] - frame) * mass[*a]));
        inertia = inertia + <Space<D>>::lattice_inertia(&[back(&d)], mass[*a], 0.0);
    }
    let w = <Space<D>>::angular_velocity(&b.orientation, &inertia, &spin);
    b.velocity = v_c + <Space<D>>::cross(&w, &(-c));
    b.angular_momentum = <Space<D>>::angular_momentum(&b.orientation, &b.inertia, &w);
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_fluid::Particles;

    fn open_box() -> Domain<2> {
        Domain::new(
            Vector::<2>::new(-10.0, -10.0),
            Vector::<2>::new(10.0, 10.0),
            [false; 2],
        )
        .expect("a box")
    }

    fn body_2d() -> RigidBody<2> {
        RigidBody {
            mass: 3.0,
            exact_mass: 3.0,
            inertia: 0.5,
            position: Vector::<2>::new(0.0, 0.0),
            orientation: 0.3,
            velocity: Vector::<2>::new(0.2, -0.1),
            angular_momentum: 0.5 * 1.5,
            force: Vector::<2>::zeros(),
            torque: 0.0,
            fluid_force: Vector::<2>::zeros(),
            contact_force: Vector::<2>::zeros(),
            fluid_torque: 0.0,
            prescribed: None,
            pinned: false,
            offsets: vec![],
            particle_ids: vec![],
        }
    }

    /// Two shell particles with velocities of their own: after the
    /// projection body plus shell have the linear momentum and the angular
    /// momentum (about the origin) they had, to round-off, and the shell
    /// moves rigidly with the body.
    #[test]
    fn the_projection_conserves_momentum_and_moves_the_shell_rigidly() {
        let mut b = body_2d();
        let mut p = Particles::<2>::default();
        let at = [Vector::<2>::new(0.3, 0.1), Vector::<2>::new(-0.2, 0.35)];
        let vel = [Vector::<2>::new(1.0, 0.5), Vector::<2>::new(-0.4, 0.2)];
        for (k, (x, v)) in at.iter().zip(&vel).enumerate() {
            p.push(
                ParticleKind::Fluid,
                0,
                0.7 + 0.1 * k as Real,
                *x,
                *v,
                1000.0,
                Vector::<2>::zeros(),
            );
        }
        let shell: Vec<ShellParticle<2>> = at
            .iter()
            .enumerate()
            .map(|(k, x)| ShellParticle {
                id: k as u64,
                offset: <Space<2>>::rotate_back(&b.orientation, &(x - b.position)),
                viscosity_cap: 1.0,
            })
            .collect();
        let moments = |b: &RigidBody<2>, p: &Particles<2>, arms: &[Vector<2>]| {
            let mut lin = b.velocity * b.mass;
            let mut ang =
                b.angular_momentum + <Space<2>>::moment(&b.position, &(b.velocity * b.mass));
            for (k, arm) in arms.iter().enumerate().take(p.len()) {
                lin += p.velocity[k] * p.mass[k];
                ang += <Space<2>>::moment(&(b.position + arm), &(p.velocity[k] * p.mass[k]));
            }
            (lin, ang)
        };
        let arms0: Vec<Vector<2>> = at.to_vec();
        let (lin0, ang0) = moments(&b, &p, &arms0);
        let index = index_by_id(&[std::slice::from_ref(&shell)], &p);
        let domain = open_box();
        let mut half = p.velocity.clone();
        drift_with_shell(
            &mut b,
            (&shell, &[]),
            &index,
            (&mut p, &mut half),
            &domain,
            0.0,
        );
        let (lin1, ang1) = moments(&b, &p, &arms0);
        assert!((lin1 - lin0).norm() < 1e-14, "{lin0} {lin1}");
        assert!((ang1 - ang0).abs() < 1e-14, "{ang0} {ang1}");
        let w = b.angular_velocity();
        for (k, arm) in arms0.iter().enumerate() {
            let rigid = b.velocity + <Space<2>>::cross(&w, arm);
            assert!((p.velocity[k] - rigid).norm() < 1e-14);
            assert_eq!(half[k], p.velocity[k]);
        }
    }

    /// A pinned body keeps its centre's velocity and conserves body plus
    /// shell angular momentum about its centre.
    #[test]
    fn a_pinned_body_and_its_shell_keep_their_spin() {
        let mut b = body_2d();
        b.pinned = true;
        let mut p = Particles::<2>::default();
        let x = Vector::<2>::new(0.0, 0.4);
        p.push(
            ParticleKind::Fluid,
            0,
            1.0,
            x,
            Vector::<2>::new(-2.0, 0.0),
            1000.0,
            Vector::<2>::zeros(),
        );
        let shell = vec![ShellParticle {
            id: 0,
            offset: <Space<2>>::rotate_back(&b.orientation, &x),
            viscosity_cap: 1.0,
        }];
        let v0 = b.velocity;
        let l0 = b.angular_momentum + <Space<2>>::moment(&x, &((p.velocity[0] - v0) * p.mass[0]));
        let index = index_by_id(&[std::slice::from_ref(&shell)], &p);
        let mut half = p.velocity.clone();
        drift_with_shell(
            &mut b,
            (&shell, &[]),
            &index,
            (&mut p, &mut half),
            &open_box(),
            0.0,
        );
        assert_eq!(b.velocity, v0);
        let l1 = b.angular_momentum + <Space<2>>::moment(&x, &((p.velocity[0] - v0) * p.mass[0]));
        assert!((l1 - l0).abs() < 1e-14, "{l0} {l1}");
    }
}
