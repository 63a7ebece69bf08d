//! One rigid body: Newton-Euler motion in kick-drift-kick form, matching
//! the fluid's integrator (system.rs). With force F and torque tau at the
//! start and end of a step of size dt:
//!   V' = V + dt/2 F/M,  L' = L + dt/2 tau,  X += dt V',  q drifts at L'
//!   (forces at the new positions)  V += dt/2 F/M,  L += dt/2 tau.
//! The angular momentum L is kept in the world frame, so with no torque it
//! is conserved exactly and the 3D body precesses by the drift alone
//! (`RigidDim::drift_orientation`).
//!
//! A prescribed (kinematic) body keeps the velocity and angular velocity it
//! was given whatever its loads: a stirrer, a lance, or the turning disc of
//! a torque measurement. Its loads are still evaluated and reported.
//! A pinned body keeps its velocity but turns freely under its torque: a
//! body on an axle, such as a paddle the bath turns.

use crate::RigidDim;
use serde::{Deserialize, Serialize};
use sph_fluid::{Real, Vector};
use sph_kernels::Space;

type Ori<const D: usize> = <Space<D> as RigidDim<D>>::Orientation;
type Ang<const D: usize> = <Space<D> as RigidDim<D>>::Angular;
type Inertia<const D: usize> = <Space<D> as RigidDim<D>>::Inertia;

/// A pellet as a rigid body: its mass properties, state and the particles it carries.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct RigidBody<const D: usize>
where
    Space<D>: RigidDim<D>,
{
    /// kg (per metre in 2D): that of the sampled particles.
    pub mass: Real,
    /// parry's mass of the exact shape at the same density, kg (a check on
    /// the sampling; not used by the dynamics).
    pub exact_mass: Real,
    /// About the centre of mass, body frame, kg m^2 (per metre in 2D).
    pub inertia: Inertia<D>,
    /// Centre of mass, m.
    pub position: Vector<D>,
    /// Body-to-world rotation (an angle in 2D, a unit quaternion in 3D).
    pub orientation: Ori<D>,
    /// m/s
    pub velocity: Vector<D>,
    /// World frame, kg m^2/s (per metre in 2D).
    pub angular_momentum: Ang<D>,
    /// Net force at the last evaluation, N (per metre in 2D).
    pub force: Vector<D>,
    /// Net torque about the centre of mass at the last evaluation, N m.
    pub torque: Ang<D>,
    /// The part of `force` from the fluid (pressure and viscous), N.
    pub fluid_force: Vector<D>,
    /// The part of `force` from contacts, N.
    pub contact_force: Vector<D>,
    /// The fluid's torque about the centre of mass at the last evaluation,
    /// N m (per metre in 2D): the part of `torque` from the bath.
    #[serde(default = "zero_angular::<D>")]
    pub fluid_torque: Ang<D>,
    /// `Some(omega)`: the body is prescribed, moving at its `velocity` and
    /// this angular velocity (rad/s) for the whole run; `None`: free.
    #[serde(default)]
    pub prescribed: Option<Ang<D>>,
    /// The centre of mass keeps `velocity` whatever the force (an axle);
    /// the body turns under its torque. Ignored when `prescribed`.
    #[serde(default)]
    pub pinned: bool,
    /// Body-frame offsets of its particles from the centre of mass, m.
    pub offsets: Vec<Vector<D>>,
    /// Stable ids of its SPH particles, in the order of `offsets`.
    pub particle_ids: Vec<u64>,
}

fn zero_angular<const D: usize>() -> Ang<D>
where
    Space<D>: RigidDim<D>,
{
    <Space<D>>::zero_angular()
}

impl<const D: usize> RigidBody<D>
where
    Space<D>: RigidDim<D>,
{
    /// Angular velocity omega = R I^-1 R^T L, rad/s.
    pub fn angular_velocity(&self) -> Ang<D> {
        match self.prescribed {
            Some(w) => w,
            None => <Space<D>>::angular_velocity(
                &self.orientation,
                &self.inertia,
                &self.angular_momentum,
            ),
        }
    }

    /// First half kick and drift (see the module comment).
    pub fn kick_drift(&mut self, dt: Real) {
        self.half_kick(dt);
        self.drift(dt);
    }

    /// The drift alone: X += dt V, q turns at L (a prescribed body's L
    /// follows its fixed omega).
    pub fn drift(&mut self, dt: Real) {
        self.position += self.velocity * dt;
        self.orientation = <Space<D>>::drift_orientation(
            &self.orientation,
            &self.inertia,
            &self.angular_momentum,
            dt,
        );
        if let Some(w) = self.prescribed {
            // A 3D body at constant L turns its omega as it rotates; a
            // prescribed one keeps omega, so L follows the new orientation.
            self.angular_momentum =
                <Space<D>>::angular_momentum(&self.orientation, &self.inertia, &w);
        }
    }

    /// V += dt/2 F/M, L += dt/2 tau (nothing for a prescribed body, L only
    /// for a pinned one).
    pub fn half_kick(&mut self, dt: Real) {
        if self.prescribed.is_some() {
            return;
        }
        if !self.pinned {
            self.velocity += self.force * (0.5 * dt / self.mass);
        }
        self.angular_momentum = self.angular_momentum + self.torque * (0.5 * dt);
    }

    /// The body's linear and angular acceleration under its loads, m/s^2
    /// and rad/s^2 (world frame; zero for a prescribed body, the linear
    /// part zero for a pinned one).
    pub fn accelerations(&self) -> (Vector<D>, Ang<D>) {
        if self.prescribed.is_some() {
            return (Vector::<D>::zeros(), <Space<D>>::zero_angular());
        }
        (
            if self.pinned {
                Vector::<D>::zeros()
            } else {
                self.force / self.mass
            },
            <Space<D>>::angular_velocity(&self.orientation, &self.inertia, &self.torque),
        )
    }

    /// World-frame offset of particle k from the centre of mass, m.
    pub fn arm(&self, k: usize) -> Vector<D> {
        <Space<D>>::rotate(&self.orientation, &self.offsets[k])
    }

    /// Kinetic energy, J (per metre in 2D).
    pub fn kinetic_energy(&self) -> Real {
        0.5 * self.mass * self.velocity.norm_squared()
            + <Space<D>>::rotational_energy(&self.angular_velocity(), &self.angular_momentum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, UnitQuaternion, Vector3};

    fn free_body_3d(inertia: Matrix3<Real>, omega: Vector3<Real>) -> RigidBody<3> {
        let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.3));
        RigidBody {
            mass: 2.0,
            exact_mass: 2.0,
            inertia,
            position: Vector::<3>::new(0.1, 0.2, 0.3),
            orientation: q,
            velocity: Vector::<3>::new(0.5, -0.25, 0.125),
            angular_momentum: <Space<3>>::angular_momentum(&q, &inertia, &omega),
            force: Vector::<3>::zeros(),
            torque: Vector3::zeros(),
            fluid_force: Vector::<3>::zeros(),
            contact_force: Vector::<3>::zeros(),
            fluid_torque: Vector3::zeros(),
            prescribed: None,
            pinned: false,
            offsets: vec![],
            particle_ids: vec![],
        }
    }

    /// A symmetric top (I1 = I2 = A, I3 = C) with no torque: its symmetry
    /// axis precesses about the fixed L at the rate |L| / A (Landau &
    /// Lifshitz, Mechanics, section 33), while L and the energy stay constant.
    #[test]
    fn torque_free_symmetric_top_precesses_at_l_over_a() {
        let (a, c) = (2.0, 5.0);
        let inertia = Matrix3::from_diagonal(&Vector3::new(a, a, c));
        let mut body = free_body_3d(inertia, Vector3::new(1.0, 0.0, 3.0));
        let l0 = body.angular_momentum;
        let e0 = body.kinetic_energy();
        let axis0 = body.orientation * Vector3::z();
        let x0 = body.position;
        let t_end = 2.0;
        let mut errors = Vec::new();
        for steps in [200usize, 400] {
            let mut b = body.clone();
            let dt = t_end / steps as Real;
            for _ in 0..steps {
                b.kick_drift(dt);
                b.half_kick(dt);
            }
            let rate = l0.norm() / a;
            let expect = UnitQuaternion::from_scaled_axis(l0.normalize() * rate * t_end) * axis0;
            errors.push((b.orientation * Vector3::z() - expect).norm());
            assert!((b.angular_momentum - l0).norm() < 1e-14 * l0.norm());
            assert!((b.kinetic_energy() / e0 - 1.0).abs() < 1e-3);
            assert!((b.position - x0 - b.velocity * t_end).norm() < 1e-13);
            if steps == 400 {
                body = b;
            }
        }
        // Second order: halving dt quarters the error (within 20 %).
        let ratio = errors[0] / errors[1];
        assert!(errors[1] < 1e-3 && (ratio - 4.0).abs() < 0.8, "{errors:?}");
        let _ = body;
    }

    /// A general (non-diagonal) inertia: L conserved exactly, |q| = 1.
    #[test]
    fn asymmetric_body_keeps_momentum_and_unit_quaternion() {
        let inertia = Matrix3::new(3.0, 0.4, 0.1, 0.4, 2.0, -0.2, 0.1, -0.2, 1.0);
        let mut b = free_body_3d(inertia, Vector3::new(0.3, 2.0, -1.0));
        let l0 = b.angular_momentum;
        let e0 = b.kinetic_energy();
        for _ in 0..5000 {
            b.kick_drift(1e-3);
            b.half_kick(1e-3);
        }
        assert!((b.angular_momentum - l0).norm() < 1e-13);
        assert!((b.orientation.norm() - 1.0).abs() < 1e-12);
        assert!(
            (b.kinetic_energy() / e0 - 1.0).abs() < 1e-3,
            "{}",
            b.kinetic_energy() / e0
        );
    }

    #[test]
    fn body_under_constant_force_is_exact() {
        // Kick-drift-kick integrates constant acceleration exactly.
        let mut b: RigidBody<2> = RigidBody {
            mass: 4.0,
            exact_mass: 4.0,
            inertia: 1.0,
            position: Vector::<2>::zeros(),
            orientation: 0.0,
            velocity: Vector::<2>::new(1.0, 0.0),
            angular_momentum: 0.5,
            force: Vector::<2>::new(0.0, -8.0),
            torque: 0.0,
            fluid_force: Vector::<2>::zeros(),
            contact_force: Vector::<2>::zeros(),
            fluid_torque: 0.0,
            prescribed: None,
            pinned: false,
            offsets: vec![Vector::<2>::new(0.1, 0.0)],
            particle_ids: vec![0],
        };
        for _ in 0..100 {
            b.kick_drift(0.01);
            b.half_kick(0.01);
        }
        assert!((b.position - Vector::<2>::new(1.0, -1.0)).norm() < 1e-12);
        assert!((b.orientation - 0.5).abs() < 1e-12);
        assert!(
            (b.arm(0) - Vector::<2>::new(0.1 * 0.5f64.cos(), 0.1 * 0.5f64.sin())).norm() < 1e-15
        );
    }

    #[test]
    fn a_prescribed_body_keeps_its_motion_under_load() {
        let inertia = Matrix3::new(3.0, 0.4, 0.1, 0.4, 2.0, -0.2, 0.1, -0.2, 1.0);
        let w = Vector3::new(0.3, 2.0, -1.0);
        let mut b = free_body_3d(inertia, w);
        b.prescribed = Some(w);
        b.force = Vector::<3>::new(1.0, 2.0, 3.0);
        b.torque = Vector3::new(-1.0, 0.5, 2.0);
        let (v0, x0) = (b.velocity, b.position);
        for _ in 0..1000 {
            b.kick_drift(1e-3);
            b.half_kick(1e-3);
        }
        assert_eq!(b.velocity, v0);
        assert!((b.position - x0 - v0).norm() < 1e-13);
        assert!((b.angular_velocity() - w).norm() < 1e-14);
        // L follows the orientation, so the free formula gives omega back.
        let free = <Space<3>>::angular_velocity(&b.orientation, &b.inertia, &b.angular_momentum);
        assert!((free - w).norm() < 1e-12, "{free}");
        assert_eq!(b.accelerations().0, Vector::<3>::zeros());
    }
    /// A pinned body under a constant force and torque: its centre moves at
    /// the constant velocity it was given, and L grows as tau t, exactly
    /// (the free kick of L is untouched).
    #[test]
    fn a_pinned_body_turns_but_keeps_its_velocity() {
        let inertia = Matrix3::from_diagonal(&Vector3::new(2.0, 2.0, 5.0));
        let mut b = free_body_3d(inertia, Vector3::zeros());
        b.pinned = true;
        b.force = Vector::<3>::new(1.0, 2.0, 3.0);
        b.torque = Vector3::new(-1.0, 0.5, 2.0);
        let (v0, x0, l0) = (b.velocity, b.position, b.angular_momentum);
        for _ in 0..1000 {
            b.kick_drift(1e-3);
            b.half_kick(1e-3);
        }
        assert_eq!(b.velocity, v0);
        assert!((b.position - x0 - v0).norm() < 1e-13);
        let l = l0 + b.torque * 1.0;
        assert!(
            (b.angular_momentum - l).norm() < 1e-12,
            "{}",
            b.angular_momentum
        );
        let (acc, alpha) = b.accelerations();
        assert_eq!(acc, Vector::<3>::zeros());
        assert!(alpha.norm() > 0.1);
    }
}
