//! Structure-of-arrays particle storage. Every per-particle field is its own
//! `Vec`, indexed by particle; a particle's kind and material select its
//! properties from small tables.

use crate::fields::FieldId;
use crate::scalar_fields::ScalarFields;
use crate::{Real, Vector};
use serde::{Deserialize, Serialize};

/// What a particle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum ParticleKind {
    /// Moves with the flow (eq 3-4).
    Fluid = 0,
    /// A wall particle: prescribed motion, pressure and no-slip velocity
    /// extrapolated from the fluid (`AdamiWalls`).
    Boundary = 1,
    /// A particle of a rigid body (a pellet): a wall to the flow like
    /// `Boundary`, but placed by its body's phase each step rather than
    /// drifted, and the force the fluid exerts on it is evaluated (the
    /// pressure and viscous terms over its fluid neighbours) so the body can
    /// sum it into its net force and torque.
    Rigid = 2,
}

impl ParticleKind {
    /// A wall to the flow: a boundary or a rigid-body particle.
    #[inline(always)]
    pub fn is_solid(self) -> bool {
        !matches!(self, ParticleKind::Fluid)
    }
}

/// Every particle of a run, fluid and solid, one `Vec` per field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles<const D: usize> {
    /// Stable identity, unchanged by re-sorting.
    pub id: Vec<u64>,
    /// Fluid, boundary or rigid-body particle.
    pub kind: Vec<ParticleKind>,
    /// Index into the material table.
    pub material: Vec<u16>,
    /// kg
    pub mass: Vec<Real>,
    /// m
    pub position: Vec<Vector<D>>,
    /// m/s. For boundary particles: the extrapolated no-slip ghost velocity
    /// used by the viscous term (2 v_wall - v_fluid), not their motion.
    pub velocity: Vec<Vector<D>>,
    /// kg/m^3
    pub density: Vec<Real>,
    /// Pa
    pub pressure: Vec<Real>,
    /// m/s: the prescribed velocity of boundary particles (zero for fluid).
    pub wall_velocity: Vec<Vector<D>>,
    /// m/s^2: the acceleration of boundary and rigid particles (zero for
    /// walls at constant velocity; set each step by a rigid body's phase),
    /// for the wall-pressure extrapolation (`AdamiWalls`).
    pub wall_acceleration: Vec<Vector<D>>,
    /// Scalars added by optional models (enthalpy, gas, ...): only scenes
    /// that use a model allocate its field; empty for a pure-fluid scene.
    pub scalars: ScalarFields,
}

impl<const D: usize> Particles<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Appends one particle; pressure starts at zero, scalars at zero.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        kind: ParticleKind,
        material: u16,
        mass: Real,
        position: Vector<D>,
        velocity: Vector<D>,
        density: Real,
        wall_velocity: Vector<D>,
    ) {
        self.id.push(self.id.len() as u64);
        self.kind.push(kind);
        self.material.push(material);
        self.mass.push(mass);
        self.position.push(position);
        self.velocity.push(velocity);
        self.density.push(density);
        self.pressure.push(0.0);
        self.wall_velocity.push(wall_velocity);
        self.wall_acceleration.push(Vector::<D>::zeros());
        for s in self.scalars.values_iter_mut() {
            s.push(0.0);
        }
    }

    /// Adds scalar field `id` (zero-filled) unless it is there; returns its
    /// index in `scalars`.
    pub fn add_scalar(&mut self, id: FieldId) -> usize {
        let n = self.len();
        self.scalars.add(id, || vec![0.0; n])
    }

    /// Sets scalar field `id` to `values` (one per particle), adding it if
    /// needed.
    pub fn set_scalar(&mut self, id: FieldId, values: Vec<Real>) {
        debug_assert_eq!(values.len(), self.len(), "field {id}");
        let i = self.scalars.add(id, Vec::new);
        *self.scalars.values_mut(i) = values;
    }

    /// The values of scalar field `id`, or `None` if no model added it.
    #[inline]
    pub fn scalar(&self, id: FieldId) -> Option<&[Real]> {
        self.scalars.get(id).map(|s| s.values.as_slice())
    }

    /// The values of scalar field `id`, mutable, or `None` if no model added it.
    pub fn scalar_mut(&mut self, id: FieldId) -> Option<&mut [Real]> {
        self.scalars.get_mut(id).map(|v| v.as_mut_slice())
    }

    /// True when particle `a` is a fluid particle.
    pub fn is_fluid(&self, a: usize) -> bool {
        self.kind[a] == ParticleKind::Fluid
    }

    /// Reorders every field so that new slot `i` holds old particle `order[i]`.
    pub fn permute(&mut self, order: &[u32]) {
        debug_assert_eq!(order.len(), self.len());
        permute_vec(&mut self.id, order);
        permute_vec(&mut self.kind, order);
        permute_vec(&mut self.material, order);
        permute_vec(&mut self.mass, order);
        permute_vec(&mut self.position, order);
        permute_vec(&mut self.velocity, order);
        permute_vec(&mut self.density, order);
        permute_vec(&mut self.pressure, order);
        permute_vec(&mut self.wall_velocity, order);
        permute_vec(&mut self.wall_acceleration, order);
        for s in self.scalars.values_iter_mut() {
            permute_vec(s, order);
        }
    }

    /// Keeps only the particles at `keep` (in that order) and renumbers ids 0..n.
    pub fn select(&mut self, keep: &[u32]) {
        self.id = (0..keep.len() as u64).collect();
        permute_vec(&mut self.kind, keep);
        permute_vec(&mut self.material, keep);
        permute_vec(&mut self.mass, keep);
        permute_vec(&mut self.position, keep);
        permute_vec(&mut self.velocity, keep);
        permute_vec(&mut self.density, keep);
        permute_vec(&mut self.pressure, keep);
        permute_vec(&mut self.wall_velocity, keep);
        permute_vec(&mut self.wall_acceleration, keep);
        for s in self.scalars.values_iter_mut() {
            permute_vec(s, keep);
        }
    }

    /// Heap bytes held by the particle fields.
    pub fn heap_bytes(&self) -> usize {
        let v = std::mem::size_of::<Vector<D>>();
        self.id.capacity() * 8
            + self.kind.capacity()
            + self.material.capacity() * 2
            + (self.mass.capacity() + self.density.capacity() + self.pressure.capacity()) * 8
            + (self.position.capacity()
                + self.velocity.capacity()
                + self.wall_velocity.capacity()
                + self.wall_acceleration.capacity())
                * v
            + self
                .scalars
                .iter()
                .map(|s| s.values.capacity() * 8)
                .sum::<usize>()
    }
}

/// new[i] = old[order[i]]
pub fn permute_vec<T: Clone>(v: &mut Vec<T>, order: &[u32]) {
    let permuted: Vec<T> = order.iter().map(|&i| v[i as usize].clone()).collect();
    *v = permuted;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_keeps_every_particle_once() {
        let mut p = Particles::<2>::default();
        p.add_scalar(crate::fields::ENTHALPY);
        for i in 0..10 {
            let x = Vector::<2>::new(i as Real, 0.0);
            p.push(
                ParticleKind::Fluid,
                0,
                1.0,
                x,
                x,
                1000.0 + i as Real,
                Vector::<2>::zeros(),
            );
        }
        p.scalars
            .values_mut(0)
            .iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = i as Real);
        let order: Vec<u32> = (0..10u32).rev().collect();
        p.permute(&order);
        assert_eq!(p.id, (0..10u64).rev().collect::<Vec<_>>());
        for a in 0..10 {
            let id = p.id[a] as Real;
            assert_eq!(p.position[a][0], id);
            assert_eq!(p.density[a], 1000.0 + id);
            assert_eq!(p.scalars[0].values[a], id);
        }
    }
}
