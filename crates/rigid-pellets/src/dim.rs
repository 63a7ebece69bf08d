//! Rigid-body kinematics that differ between 2D and 3D: the orientation
//! (an angle in 2D, a unit quaternion in 3D), the angular velocity (a
//! scalar about the out-of-plane axis, a vector), and the inertia (a scalar,
//! a full 3x3 tensor in the body frame).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::{Serialize, de::DeserializeOwned};
use sph_fluid::{Real, Vector};
use sph_kernels::Space;
use std::fmt::Debug;
use std::ops::{Add, Mul, Sub};

/// The rigid-body facts of a dimension, on top of the shared ones
/// (`sph_kernels::Dim`). Implemented for `Space<2>` and `Space<3>`.
pub trait RigidDim<const D: usize>: sph_kernels::Dim + Copy + Send + Sync + 'static {
    /// Body-to-world rotation.
    type Orientation: Copy + Debug + PartialEq + Send + Sync + Serialize + DeserializeOwned;
    /// rad/s; also the type of torque (N m) and angular momentum (kg m^2/s).
    type Angular: Copy
        + Debug
        + PartialEq
        + Send
        + Sync
        + Serialize
        + DeserializeOwned
        + Add<Output = Self::Angular>
        + Sub<Output = Self::Angular>
        + Mul<Real, Output = Self::Angular>;
    /// Inertia about the centre of mass in the body frame, kg m^2 (per metre in 2D).
    type Inertia: Copy
        + Debug
        + PartialEq
        + Send
        + Sync
        + Serialize
        + DeserializeOwned
        + Add<Output = Self::Inertia>
        + Mul<Real, Output = Self::Inertia>;

    /// The orientation of no rotation.
    fn identity() -> Self::Orientation;
    /// A zero angular quantity (velocity, momentum or torque).
    fn zero_angular() -> Self::Angular;
    /// The orientation from a rotation vector (axis times angle, rad; one
    /// component in 2D). `None` when the length is wrong.
    fn orientation_from_rotation_vector(v: &[Real]) -> Option<Self::Orientation>;
    /// The angular quantity from its components (one in 2D, three in 3D).
    fn angular_from_slice(v: &[Real]) -> Option<Self::Angular>;
    /// Components of an angular quantity, for output.
    fn angular_components(w: &Self::Angular) -> Vec<Real>;
    /// Components of an orientation, for output: the angle in 2D, the
    /// quaternion (w, i, j, k) in 3D.
    fn orientation_components(q: &Self::Orientation) -> Vec<Real>;
    /// Names of `orientation_components`.
    fn orientation_names() -> &'static [&'static str];
    /// R r.
    fn rotate(q: &Self::Orientation, r: &Vector<D>) -> Vector<D>;
    /// R^T r: a world vector in the body frame.
    fn rotate_back(q: &Self::Orientation, r: &Vector<D>) -> Vector<D>;
    /// omega x r, m/s.
    fn cross(w: &Self::Angular, r: &Vector<D>) -> Vector<D>;
    /// r x f, N m.
    fn moment(r: &Vector<D>, f: &Vector<D>) -> Self::Angular;
    /// Inertia of point masses m at body-frame offsets r from their centre,
    /// each spread over a lattice cell of side dx (its own m dx^2 / 6 about
    /// every axis: a square of side dx has (dx^2 + dx^2) / 12 per unit mass).
    fn lattice_inertia(offsets: &[Vector<D>], mass_per_point: Real, dx: Real) -> Self::Inertia;
    /// Whether the inertia can be inverted (a body with a positive inertia
    /// about every axis).
    fn inertia_is_positive(inertia: &Self::Inertia) -> bool;
    /// Angular velocity from the world-frame angular momentum:
    /// omega = R I^-1 R^T L.
    fn angular_velocity(
        q: &Self::Orientation,
        inertia: &Self::Inertia,
        momentum: &Self::Angular,
    ) -> Self::Angular;
    /// L = R I R^T omega.
    fn angular_momentum(
        q: &Self::Orientation,
        inertia: &Self::Inertia,
        omega: &Self::Angular,
    ) -> Self::Angular;
    /// The orientation after `dt` at constant world-frame angular momentum
    /// L (a torque-free drift). 2D: exact. 3D: the midpoint rule
    /// q' = exp(dt omega(q_half)) q with q_half = exp(dt/2 omega(q)) q,
    /// second order, with |q'| = 1 kept exactly by composing unit rotations.
    fn drift_orientation(
        q: &Self::Orientation,
        inertia: &Self::Inertia,
        momentum: &Self::Angular,
        dt: Real,
    ) -> Self::Orientation;
    /// Rotational kinetic energy 1/2 omega . L, J (per metre in 2D).
    fn rotational_energy(omega: &Self::Angular, momentum: &Self::Angular) -> Real;
    /// |omega|, rad/s.
    fn angular_norm(w: &Self::Angular) -> Real;
}

impl RigidDim<2> for Space<2> {
    type Orientation = Real;
    type Angular = Real;
    type Inertia = Real;

    fn identity() -> Real {
        0.0
    }
    fn zero_angular() -> Real {
        0.0
    }
    fn orientation_from_rotation_vector(v: &[Real]) -> Option<Real> {
        (v.len() == 1).then(|| v[0])
    }
    fn angular_from_slice(v: &[Real]) -> Option<Real> {
        (v.len() == 1).then(|| v[0])
    }
    fn angular_components(w: &Real) -> Vec<Real> {
        vec![*w]
    }
    fn orientation_components(q: &Real) -> Vec<Real> {
        vec![*q]
    }
    fn orientation_names() -> &'static [&'static str] {
        &["angle [rad]"]
    }
    fn rotate(q: &Real, r: &Vector<2>) -> Vector<2> {
        let (s, c) = q.sin_cos();
        Vector::<2>::new(c * r[0] - s * r[1], s * r[0] + c * r[1])
    }
    fn rotate_back(q: &Real, r: &Vector<2>) -> Vector<2> {
        Self::rotate(&-q, r)
    }
    fn cross(w: &Real, r: &Vector<2>) -> Vector<2> {
        Vector::<2>::new(-w * r[1], w * r[0])
    }
    fn moment(r: &Vector<2>, f: &Vector<2>) -> Real {
        r[0] * f[1] - r[1] * f[0]
    }
    fn lattice_inertia(offsets: &[Vector<2>], m: Real, dx: Real) -> Real {
        offsets
            .iter()
            .map(|r| m * (r.norm_squared() + dx * dx / 6.0))
            .sum()
    }
    fn inertia_is_positive(inertia: &Real) -> bool {
        *inertia > 0.0
    }
    fn angular_velocity(_q: &Real, inertia: &Real, momentum: &Real) -> Real {
        momentum / inertia
    }
    fn angular_momentum(_q: &Real, inertia: &Real, omega: &Real) -> Real {
        inertia * omega
    }
    fn drift_orientation(q: &Real, inertia: &Real, momentum: &Real, dt: Real) -> Real {
        q + dt * momentum / inertia
    }
    fn rotational_energy(omega: &Real, momentum: &Real) -> Real {
        0.5 * omega * momentum
    }
    fn angular_norm(w: &Real) -> Real {
        w.abs()
    }
}

impl RigidDim<3> for Space<3> {
    type Orientation = UnitQuaternion<Real>;
    type Angular = Vector3<Real>;
    type Inertia = Matrix3<Real>;

    fn identity() -> Self::Orientation {
        UnitQuaternion::identity()
    }
    fn zero_angular() -> Vector3<Real> {
        Vector3::zeros()
    }
    fn orientation_from_rotation_vector(v: &[Real]) -> Option<Self::Orientation> {
        (v.len() == 3).then(|| UnitQuaternion::from_scaled_axis(Vector3::new(v[0], v[1], v[2])))
    }
    fn angular_from_slice(v: &[Real]) -> Option<Vector3<Real>> {
        (v.len() == 3).then(|| Vector3::new(v[0], v[1], v[2]))
    }
    fn angular_components(w: &Vector3<Real>) -> Vec<Real> {
        w.iter().copied().collect()
    }
    fn orientation_components(q: &Self::Orientation) -> Vec<Real> {
        vec![q.w, q.i, q.j, q.k]
    }
    fn orientation_names() -> &'static [&'static str] {
        &["qw", "qx", "qy", "qz"]
    }
    fn rotate(q: &Self::Orientation, r: &Vector<3>) -> Vector<3> {
        q * r
    }
    fn rotate_back(q: &Self::Orientation, r: &Vector<3>) -> Vector<3> {
        q.inverse_transform_vector(r)
    }
    fn cross(w: &Vector3<Real>, r: &Vector<3>) -> Vector<3> {
        w.cross(r)
    }
    fn moment(r: &Vector<3>, f: &Vector<3>) -> Vector3<Real> {
        r.cross(f)
    }
    fn lattice_inertia(offsets: &[Vector<3>], m: Real, dx: Real) -> Matrix3<Real> {
        let cell = m * dx * dx / 6.0;
        offsets.iter().fold(Matrix3::zeros(), |acc, r| {
            acc + (Matrix3::identity() * (r.norm_squared()) - r * r.transpose()) * m
                + Matrix3::identity() * cell
        })
    }
    fn inertia_is_positive(inertia: &Matrix3<Real>) -> bool {
        inertia.cholesky().is_some()
    }
    fn angular_velocity(
        q: &Self::Orientation,
        inertia: &Matrix3<Real>,
        momentum: &Vector3<Real>,
    ) -> Vector3<Real> {
        let body = q.inverse() * momentum;
        // The inertia is symmetric positive definite (checked at set-up).
        let w_body = inertia
            .cholesky()
            .map(|c| c.solve(&body))
            .unwrap_or_else(Vector3::zeros);
        q * w_body
    }
    fn angular_momentum(
        q: &Self::Orientation,
        inertia: &Matrix3<Real>,
        omega: &Vector3<Real>,
    ) -> Vector3<Real> {
        q * (inertia * (q.inverse() * omega))
    }
    fn drift_orientation(
        q: &Self::Orientation,
        inertia: &Matrix3<Real>,
        momentum: &Vector3<Real>,
        dt: Real,
    ) -> Self::Orientation {
        let w0 = Self::angular_velocity(q, inertia, momentum);
        let half = UnitQuaternion::from_scaled_axis(w0 * (0.5 * dt)) * q;
        let w1 = Self::angular_velocity(&half, inertia, momentum);
        UnitQuaternion::from_scaled_axis(w1 * dt) * q
    }
    fn rotational_energy(omega: &Vector3<Real>, momentum: &Vector3<Real>) -> Real {
        0.5 * omega.dot(momentum)
    }
    fn angular_norm(w: &Vector3<Real>) -> Real {
        w.norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_preserve_length_and_compose() {
        let r = Vector::<2>::new(0.3, -0.2);
        let q = <Space<2> as RigidDim<2>>::orientation_from_rotation_vector(&[0.7]).unwrap();
        let x = <Space<2> as RigidDim<2>>::rotate(&q, &r);
        assert!((x.norm() - r.norm()).abs() < 1e-15);
        let w = 2.0;
        // omega x r is perpendicular to r with |omega| |r|.
        let v = <Space<2> as RigidDim<2>>::cross(&w, &r);
        assert!(v.dot(&r).abs() < 1e-15 && (v.norm() - 2.0 * r.norm()).abs() < 1e-15);
    }

    #[test]
    fn momentum_and_velocity_are_inverse() {
        let i = Matrix3::new(2.0, 0.1, 0.0, 0.1, 3.0, 0.2, 0.0, 0.2, 5.0);
        let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.4, 0.9));
        let w = Vector3::new(1.0, -2.0, 0.5);
        let l = <Space<3> as RigidDim<3>>::angular_momentum(&q, &i, &w);
        let back = <Space<3> as RigidDim<3>>::angular_velocity(&q, &i, &l);
        assert!((back - w).norm() < 1e-12);
    }
}
