//! Filling a shape with SPH particles on the bath's lattice. The body's
//! mass and inertia are those of the sampled particles (each a lattice cell
//! of the pellet's density): the fluid sees exactly that volume displaced,
//! so buoyancy and weight act on the same body. parry's exact values are
//! kept alongside for the check.

use crate::geometry::{MassProperties, ShapeDim};
use sph_fluid::{Real, Vector};
use sph_kernels::Space;

/// Shape-frame lattice points shift + i dx (i integer) inside `shape`, m.
/// Choosing `shift` so that position + shift lands on the bath's lattice
/// makes an unrotated pellet's particles sit exactly on bath sites.
pub fn lattice_points<const D: usize>(
    shape: &<Space<D> as ShapeDim<D>>::Shape,
    dx: Real,
    shift: &Vector<D>,
) -> Vec<Vector<D>>
where
    Space<D>: ShapeDim<D>,
{
    let (lo, hi) = <Space<D> as ShapeDim<D>>::local_bounds(shape);
    let first: [i64; D] = std::array::from_fn(|a| ((lo[a] - shift[a]) / dx).floor() as i64);
    let last: [i64; D] = std::array::from_fn(|a| ((hi[a] - shift[a]) / dx).ceil() as i64);
    let counts: [usize; D] = std::array::from_fn(|a| (last[a] - first[a] + 1).max(0) as usize);
    let total: usize = counts.iter().product();
    let mut out = Vec::new();
    for mut code in 0..total {
        let mut x = *shift;
        for a in 0..D {
            x[a] += (first[a] + (code % counts[a]) as i64) as Real * dx;
            code /= counts[a];
        }
        if <Space<D> as ShapeDim<D>>::contains(shape, &x) {
            out.push(x);
        }
    }
    out
}

/// A shape sampled into particles, with its lattice mass properties.
#[derive(Clone, Debug)]
pub struct SampledShape<const D: usize, I> {
    /// Body-frame offsets of the particles from their centre of mass, m.
    pub offsets: Vec<Vector<D>>,
    /// Where that centre sits in the shape's own frame, m.
    pub centre: Vector<D>,
    /// Lattice mass properties (about `centre`).
    pub lattice: MassProperties<D, I>,
    /// parry's exact mass properties of the shape (about its own centre).
    pub exact: MassProperties<D, I>,
}

/// Samples `shape` at spacing `dx` for a body of `density`, kg/m^D.
pub fn sample<const D: usize>(
    shape: &<Space<D> as ShapeDim<D>>::Shape,
    dx: Real,
    shift: &Vector<D>,
    density: Real,
) -> SampledShape<D, <Space<D> as crate::RigidDim<D>>::Inertia>
where
    Space<D>: ShapeDim<D>,
{
    let points = lattice_points::<D>(shape, dx, shift);
    let cell_mass = density * dx.powi(D as i32);
    let n = points.len().max(1) as Real;
    let centre = points.iter().fold(Vector::<D>::zeros(), |s, p| s + p) / n;
    let offsets: Vec<Vector<D>> = points.iter().map(|p| p - centre).collect();
    let inertia = <Space<D> as crate::RigidDim<D>>::lattice_inertia(&offsets, cell_mass, dx);
    SampledShape {
        lattice: MassProperties {
            mass: cell_mass * points.len() as Real,
            centre,
            inertia,
        },
        exact: <Space<D> as ShapeDim<D>>::mass_properties(shape, density),
        centre,
        offsets,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ShapeSpec;
    use nalgebra::Matrix3;

    fn ball2(r: Real) -> <Space<2> as ShapeDim<2>>::Shape {
        <Space<2> as ShapeDim<2>>::build(&ShapeSpec::Ball { radius: r }).unwrap()
    }

    /// The lattice count of a disc converges to its area: the error is a
    /// fraction of the boundary band 2 pi R dx, so relative to the area it
    /// is below dx / R (half the band) at every resolution.
    #[test]
    fn lattice_mass_and_inertia_of_a_disc_converge_to_parry() {
        for r_over_dx in [5.0, 10.0, 20.0, 40.0] {
            let dx = 1.0 / r_over_dx;
            let s = sample::<2>(&ball2(1.0), dx, &Vector::<2>::new(0.5 * dx, 0.5 * dx), 3.0);
            let em = (s.lattice.mass / s.exact.mass - 1.0).abs();
            let ei = (s.lattice.inertia / s.exact.inertia - 1.0).abs();
            assert!(
                em < 1.0 / r_over_dx && ei < 2.0 / r_over_dx,
                "R/dx {r_over_dx}: {em} {ei}"
            );
            assert!(s.centre.norm() < 1e-12, "a symmetric sampling is centred");
        }
    }

    #[test]
    fn a_cuboid_on_the_lattice_is_exact() {
        // Half extents a whole number of cells: the sampling fills it exactly,
        // and the cell self-inertia makes the lattice inertia exact too.
        let spec = ShapeSpec::Cuboid {
            half_extents: vec![0.3, 0.2, 0.1],
        };
        let shape = <Space<3> as ShapeDim<3>>::build(&spec).unwrap();
        let dx = 0.05;
        let s = sample::<3>(&shape, dx, &Vector::<3>::repeat(0.5 * dx), 2.0);
        assert_eq!(s.offsets.len(), 12 * 8 * 4);
        assert!((s.lattice.mass / s.exact.mass - 1.0).abs() < 1e-12);
        let d: Matrix3<Real> = s.lattice.inertia - s.exact.inertia;
        assert!(d.norm() < 1e-12 * s.exact.inertia.norm(), "{d}");
    }

    #[test]
    fn compound_and_convex_shapes_sample_inside_only() {
        use crate::geometry::CompoundPart;
        let spec = ShapeSpec::Compound {
            parts: vec![
                CompoundPart {
                    offset: vec![-0.5, 0.0],
                    rotation: vec![0.0],
                    shape: ShapeSpec::Ball { radius: 0.5 },
                },
                CompoundPart {
                    offset: vec![0.5, 0.0],
                    rotation: vec![0.3],
                    shape: ShapeSpec::Convex {
                        vertices: vec![vec![-0.4, -0.4], vec![0.4, -0.4], vec![0.0, 0.5]],
                    },
                },
            ],
        };
        let shape = <Space<2> as ShapeDim<2>>::build(&spec).unwrap();
        let dx = 0.02;
        let s = sample::<2>(&shape, dx, &Vector::<2>::new(0.01, 0.01), 1.0);
        let em = (s.lattice.mass / s.exact.mass - 1.0).abs();
        assert!(em < 0.03, "{em}");
        for o in &s.offsets {
            assert!(<Space<2> as ShapeDim<2>>::contains(&shape, &(o + s.centre)));
        }
    }
}
