//! Placing pellets: one pellet from its description (`place_pellet`), and a
//! seeded random packing of many in a region (`random_packing`).

use crate::geometry::{GeometryError, ShapeDim, ShapeSpec};
use crate::sampling::{SampledShape, sample};
use crate::{RigidBody, RigidDim};
use sph_fluid::{Real, Vector};
use sph_kernels::Space;

/// One pellet as a scene describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct PelletSpec<const D: usize> {
    /// The pellet's shape in its body frame.
    pub shape: ShapeSpec,
    /// Where the shape's own origin goes, m.
    pub position: Vector<D>,
    /// Rotation vector of the shape (axis times angle), rad; one component in 2D.
    pub rotation: Vec<Real>,
    /// Of the centre of mass, m/s.
    pub velocity: Vector<D>,
    /// rad/s; one component in 2D.
    pub angular_velocity: Vec<Real>,
    /// kg/m^3
    pub density: Real,
    /// Kinematic: the pellet keeps `velocity` and `angular_velocity` for the
    /// whole run (`RigidBody::prescribed`).
    pub prescribed: bool,
    /// The centre keeps `velocity`, the body turns freely
    /// (`RigidBody::pinned`).
    pub pinned: bool,
}

/// A pellet ready to become particles.
#[derive(Clone, Debug)]
pub struct PlacedPellet<const D: usize>
where
    Space<D>: RigidDim<D>,
{
    /// The body, with `particle_ids` still empty.
    pub body: RigidBody<D>,
    /// World positions of its particles, m.
    pub positions: Vec<Vector<D>>,
    /// World velocities of its particles, m/s.
    pub velocities: Vec<Vector<D>>,
    /// The sampling and parry's exact mass properties, for reports.
    pub sampled: SampledShape<D, <Space<D> as RigidDim<D>>::Inertia>,
}

/// Samples and places a pellet. `lattice_origin`: the bath's lattice sites
/// are lattice_origin + (i + 1/2) dx; an unrotated pellet's particles land
/// on them exactly.
pub fn place_pellet<const D: usize>(
    spec: &PelletSpec<D>,
    dx: Real,
    lattice_origin: &Vector<D>,
) -> Result<PlacedPellet<D>, GeometryError>
where
    Space<D>: ShapeDim<D>,
{
    let bad = |s: String| GeometryError::Invalid(s);
    if !(spec.density.is_finite() && spec.density > 0.0) {
        return Err(bad(format!(
            "density must be positive, got {}",
            spec.density
        )));
    }
    let orientation =
        <Space<D>>::orientation_from_rotation_vector(&spec.rotation).ok_or_else(|| {
            bad(format!(
                "rotation needs {} component(s)",
                <Space<D> as sph_kernels::Dim>::ROTATIONS
            ))
        })?;
    let omega = <Space<D>>::angular_from_slice(&spec.angular_velocity).ok_or_else(|| {
        bad(format!(
            "angular_velocity needs {} component(s)",
            <Space<D> as sph_kernels::Dim>::ROTATIONS
        ))
    })?;
    let shape = <Space<D>>::build(&spec.shape)?;
    let shift = (lattice_origin - spec.position).map(|s| (s / dx + 0.5).rem_euclid(1.0) * dx);
    let sampled = sample::<D>(&shape, dx, &shift, spec.density);
    if sampled.offsets.is_empty() {
        return Err(bad(format!(
            "the shape holds no lattice point at spacing {dx} m: make it larger or the spacing finer"
        )));
    }
    if !<Space<D>>::inertia_is_positive(&sampled.lattice.inertia) {
        return Err(bad(
            "the sampled pellet has no rotational inertia about some axis".into(),
        ));
    }
    let centre = spec.position + <Space<D>>::rotate(&orientation, &sampled.centre);
    let inertia = sampled.lattice.inertia;
    let body = RigidBody {
        mass: sampled.lattice.mass,
        exact_mass: sampled.exact.mass,
        inertia,
        position: centre,
        orientation,
        velocity: spec.velocity,
        angular_momentum: <Space<D>>::angular_momentum(&orientation, &inertia, &omega),
        force: Vector::<D>::zeros(),
        torque: <Space<D>>::zero_angular(),
        fluid_force: Vector::<D>::zeros(),
        contact_force: Vector::<D>::zeros(),
        fluid_torque: <Space<D>>::zero_angular(),
        prescribed: spec.prescribed.then_some(omega),
        pinned: spec.pinned,
        offsets: sampled.offsets.clone(),
        particle_ids: Vec::new(),
    };
    let positions: Vec<Vector<D>> = (0..body.offsets.len())
        .map(|k| body.position + body.arm(k))
        .collect();
    let velocities = (0..body.offsets.len())
        .map(|k| body.velocity + <Space<D>>::cross(&omega, &body.arm(k)))
        .collect();
    Ok(PlacedPellet {
        body,
        positions,
        velocities,
        sampled,
    })
}

/// A small, fixed pseudo-random generator (splitmix64): the same seed gives
/// the same packing on every machine.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as Real / (1u64 << 53) as Real
    }
}

/// `count` centres in [lo, hi] whose balls of `radius` (a bound on the
/// pellet's extent) are `gap` apart and inside the region, and, when
/// `random_rotation`, a rotation vector for each (rad). Rejection sampling
/// with a fixed seed; an error when 10000 tries per pellet do not fit them.
pub fn random_packing<const D: usize>(
    count: usize,
    radius: Real,
    gap: Real,
    lo: &Vector<D>,
    hi: &Vector<D>,
    seed: u64,
    random_rotation: bool,
) -> Result<Vec<(Vector<D>, Vec<Real>)>, GeometryError> {
    let mut rng = SplitMix(seed);
    let mut out: Vec<(Vector<D>, Vec<Real>)> = Vec::with_capacity(count);
    let inner_lo = lo.add_scalar(radius);
    let inner_hi = hi.add_scalar(-radius);
    if (0..D).any(|a| inner_lo[a] > inner_hi[a]) {
        return Err(GeometryError::Invalid(format!(
            "the region is smaller than one pellet (bounding radius {radius} m)"
        )));
    }
    let min_dist = 2.0 * radius + gap;
    for i in 0..count {
        let mut placed = false;
        for _ in 0..10_000 {
            let x =
                Vector::<D>::from_fn(|a, _| inner_lo[a] + rng.next() * (inner_hi[a] - inner_lo[a]));
            if out.iter().all(|(y, _)| (x - y).norm() >= min_dist) {
                let rotation = match (random_rotation, D) {
                    (false, 2) => vec![0.0],
                    (false, _) => vec![0.0; 3],
                    (true, 2) => vec![std::f64::consts::TAU * rng.next()],
                    (true, _) => {
                        // A uniformly random axis times a uniform angle.
                        let z = 2.0 * rng.next() - 1.0;
                        let phi = std::f64::consts::TAU * rng.next();
                        let s = (1.0 - z * z).sqrt();
                        let angle = std::f64::consts::PI * rng.next();
                        vec![s * phi.cos() * angle, s * phi.sin() * angle, z * angle]
                    }
                };
                out.push((x, rotation));
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(GeometryError::Invalid(format!(
                "could fit only {i} of {count} pellets in the region without overlap: \
                 enlarge the region or place fewer"
            )));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_is_seeded_and_without_overlap() {
        let lo = Vector::<2>::new(0.0, 0.0);
        let hi = Vector::<2>::new(0.3, 0.1);
        let a = random_packing::<2>(12, 0.01, 0.005, &lo, &hi, 7, true).unwrap();
        let b = random_packing::<2>(12, 0.01, 0.005, &lo, &hi, 7, true).unwrap();
        assert_eq!(a, b);
        for (i, (x, _)) in a.iter().enumerate() {
            assert!(x[0] >= 0.01 && x[0] <= 0.29 && x[1] >= 0.01 && x[1] <= 0.09);
            for (y, _) in &a[..i] {
                assert!((x - y).norm() >= 0.025 - 1e-12);
            }
        }
        let e = random_packing::<2>(500, 0.01, 0.005, &lo, &hi, 7, false).unwrap_err();
        assert!(e.to_string().contains("could fit only"), "{e}");
    }

    #[test]
    fn unrotated_pellet_sits_on_the_bath_lattice() {
        let dx = 0.01;
        let spec = PelletSpec::<2> {
            shape: ShapeSpec::Ball { radius: 0.05 },
            position: Vector::<2>::new(0.2, 0.13),
            rotation: vec![0.0],
            velocity: Vector::<2>::zeros(),
            angular_velocity: vec![0.0],
            density: 2000.0,
            prescribed: false,
            pinned: false,
        };
        let p = place_pellet(&spec, dx, &Vector::<2>::zeros()).unwrap();
        for x in &p.positions {
            for a in 0..2 {
                let f = (x[a] / dx - 0.5).rem_euclid(1.0);
                assert!(!(1e-9..=1.0 - 1e-9).contains(&f), "{x:?}");
            }
        }
    }
}
