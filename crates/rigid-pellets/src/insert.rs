//! Pellets into a particle set: the bath particles a pellet covers are
//! removed, pellets that would start in contact with a wall or with each
//! other are refused, and the pellets' particles are appended as rigid-body
//! particles carrying the bath's flow mass (see `phase` for why).

use crate::{PlacedPellet, RigidBody, ShapeDim};
use sph_fluid::{ParticleKind, Particles, Real, Vector};
use sph_kernels::Space;

/// Why a pellet could not go in.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InsertError {
    /// Pellet `pellet` (0-based) lies within the contact distance of a wall.
    #[error("pellet {} overlaps a wall or the tank", .pellet + 1)]
    Wall {
        /// Index of the pellet in the list given.
        pellet: usize,
    },
    /// Pellet `pellet` lies within the contact distance of pellet `other`.
    #[error("pellet {} overlaps pellet {}", .pellet + 1, .other + 1)]
    Pellet {
        /// Index of the pellet in the list given.
        pellet: usize,
        /// The earlier pellet it overlaps.
        other: usize,
    },
}

/// What inserting the pellets did to the particle set.
pub struct Inserted<const D: usize>
where
    Space<D>: ShapeDim<D>,
{
    /// The bodies, with their particles' ids.
    pub bodies: Vec<RigidBody<D>>,
    /// The particles kept (indices before insertion), in order: per-particle
    /// tags the caller holds can follow.
    pub kept: Vec<u32>,
    /// Particles appended per pellet, in order.
    pub added: Vec<usize>,
}

fn bounds<const D: usize>(x: &[Vector<D>]) -> (Vector<D>, Vector<D>) {
    x.iter().fold(
        (
            Vector::<D>::repeat(Real::INFINITY),
            Vector::<D>::repeat(Real::NEG_INFINITY),
        ),
        |(lo, hi), y| (lo.inf(y), hi.sup(y)),
    )
}

/// Inserts `pellets` (each with its material id) into `particles` on a
/// lattice of spacing `dx`: removes the fluid particles closer than 0.9 dx
/// to a pellet particle (on an aligned lattice, exactly those it covers),
/// refuses a pellet closer than the contact distance 2 dx to a wall or an
/// earlier pellet, and appends the pellets' particles (kind `Rigid`, mass
/// `bath_mass`, kg, density `bath_density`, kg/m^3).
pub fn insert_pellets<const D: usize>(
    particles: &mut Particles<D>,
    pellets: Vec<(PlacedPellet<D>, u16)>,
    dx: Real,
    bath_mass: Real,
    bath_density: Real,
) -> Result<Inserted<D>, InsertError>
where
    Space<D>: ShapeDim<D>,
{
    // Overlaps: closer than the contact distance 2 dx between particles
    // (the contacts would start pushed in).
    let near = |a: &[Vector<D>], b: &[Vector<D>], d: Real| -> bool {
        let (lo, hi) = bounds(b);
        a.iter().any(|x| {
            (0..D).all(|k| x[k] > lo[k] - d && x[k] < hi[k] + d)
                && b.iter().any(|y| (x - y).norm() < d)
        })
    };
    let walls: Vec<Vector<D>> = (0..particles.len())
        .filter(|&a| particles.kind[a].is_solid())
        .map(|a| particles.position[a])
        .collect();
    for (i, (p, _)) in pellets.iter().enumerate() {
        if near(&p.positions, &walls, 1.99 * dx) {
            return Err(InsertError::Wall { pellet: i });
        }
        for (j, (q, _)) in pellets[..i].iter().enumerate() {
            if near(&p.positions, &q.positions, 1.99 * dx) {
                return Err(InsertError::Pellet {
                    pellet: i,
                    other: j,
                });
            }
        }
    }
    let mut remove = vec![false; particles.len()];
    for (p, _) in &pellets {
        let (lo, hi) = bounds(&p.positions);
        let fluid = particles.kind.iter().zip(&particles.position);
        for (gone, (kind, x)) in remove.iter_mut().zip(fluid) {
            if *kind == ParticleKind::Fluid
                && (0..D).all(|k| x[k] > lo[k] - dx && x[k] < hi[k] + dx)
                && p.positions.iter().any(|y| (x - y).norm() < 0.9 * dx)
            {
                *gone = true;
            }
        }
    }
    let kept: Vec<u32> = (0..particles.len() as u32)
        .filter(|&a| !remove[a as usize])
        .collect();
    particles.select(&kept);
    let mut added = Vec::with_capacity(pellets.len());
    let mut bodies = Vec::with_capacity(pellets.len());
    for (p, material) in pellets {
        let mut body = p.body;
        for (x, v) in p.positions.iter().zip(&p.velocities) {
            body.particle_ids.push(particles.len() as u64);
            particles.push(
                ParticleKind::Rigid,
                material,
                bath_mass,
                *x,
                *v,
                bath_density,
                *v,
            );
        }
        added.push(body.particle_ids.len());
        bodies.push(body);
    }
    Ok(Inserted {
        bodies,
        kept,
        added,
    })
}
