//! Where the solids are, for a phase of spheres that must not enter them
//! (DEM bubbles): the contact geometry of a sphere against walls and
//! bodies, asked through one trait so that the phase needs no geometry
//! library and knows no other phase. The walls answer from their boxes
//! (`WallBoxes`); a pellet phase answers from its shapes; the assembly
//! hands the phase the list.

use crate::{Real, Vector};
use serde::{Deserialize, Serialize};

/// One contact of a sphere with a solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidContact<const D: usize> {
    /// The solid's surface point nearest the sphere's centre, m.
    pub point: Vector<D>,
    /// Unit normal from the solid toward the sphere's centre.
    pub normal: Vector<D>,
    /// Overlap: the sphere's radius less the centre's distance from the
    /// surface (outside) or plus it (centre inside the solid), m; > 0.
    pub depth: Real,
    /// The solid's velocity at `point`, m/s.
    pub velocity: Vector<D>,
}

/// Answers which solids a sphere touches.
pub trait SolidsQuery<const D: usize>: Send + Sync {
    /// Appends to `out` every solid that the sphere at `centre` with
    /// `radius` (m) overlaps.
    fn contacts(&self, centre: &Vector<D>, radius: Real, out: &mut Vec<SolidContact<D>>);
}

/// Fixed solid boxes (the tank's walls and floor, `[[wall]]` blocks), each
/// `lo` to `hi`, m.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WallBoxes<const D: usize> {
    /// (lower corner, upper corner) of each box, m.
    pub boxes: Vec<(Vector<D>, Vector<D>)>,
}

/// For a point inside the box `lo`-`hi`: the point moved onto the nearest
/// face, that face's outward unit normal, and the point's depth below it, m.
fn nearest_face<const D: usize>(
    x: &Vector<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> (Vector<D>, Vector<D>, Real) {
    let (mut axis, mut side, mut inside) = (0, 1.0, Real::INFINITY);
    for a in 0..D {
        for (s, d) in [(-1.0, x[a] - lo[a]), (1.0, hi[a] - x[a])] {
            if d < inside {
                (axis, side, inside) = (a, s, d);
            }
        }
    }
    let mut normal = Vector::<D>::zeros();
    normal[axis] = side;
    let mut face = *x;
    face[axis] = if side > 0.0 { hi[axis] } else { lo[axis] };
    (face, normal, inside)
}

impl<const D: usize> WallBoxes<D> {
    /// Puts a point that lies strictly inside a box back onto that box's
    /// nearest face, box by box, and calls `pushed` with each face's outward
    /// unit normal; returns whether any box held it. A point on a face is
    /// outside, so a point put back is not moved again.
    pub fn push_out(&self, x: &mut Vector<D>, mut pushed: impl FnMut(&Vector<D>)) -> bool {
        let mut any = false;
        for (lo, hi) in &self.boxes {
            if !(0..D).all(|a| lo[a] < x[a] && x[a] < hi[a]) {
                continue;
            }
            let (face, normal, _) = nearest_face(x, lo, hi);
            *x = face;
            pushed(&normal);
            any = true;
        }
        any
    }
}

impl<const D: usize> SolidsQuery<D> for WallBoxes<D> {
    fn contacts(&self, centre: &Vector<D>, radius: Real, out: &mut Vec<SolidContact<D>>) {
        for (lo, hi) in &self.boxes {
            let nearest = centre.zip_zip_map(lo, hi, |c, l, h| c.clamp(l, h));
            let gap = centre - nearest;
            let distance = gap.norm();
            if distance > 0.0 {
                if distance < radius {
                    out.push(SolidContact {
                        point: nearest,
                        normal: gap / distance,
                        depth: radius - distance,
                        velocity: Vector::<D>::zeros(),
                    });
                }
                continue;
            }
            // The centre is inside the box: out through the nearest face.
            let (point, normal, inside) = nearest_face(centre, lo, hi);
            out.push(SolidContact {
                point,
                normal,
                depth: radius + inside,
                velocity: Vector::<D>::zeros(),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> WallBoxes<2> {
        WallBoxes {
            boxes: vec![(Vector::<2>::new(0.0, -0.1), Vector::<2>::new(1.0, 0.0))],
        }
    }

    #[test]
    fn a_sphere_above_the_floor_touches_it_by_its_overlap() {
        let mut out = Vec::new();
        floor().contacts(&Vector::<2>::new(0.5, 0.004), 0.005, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].depth - 0.001).abs() < 1e-15);
        assert_eq!(out[0].normal, Vector::<2>::new(0.0, 1.0));
        out.clear();
        floor().contacts(&Vector::<2>::new(0.5, 0.006), 0.005, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn a_point_inside_is_put_back_on_the_nearest_face_and_stays() {
        let mut x = Vector::<2>::new(0.5, -0.002);
        let mut normals = Vec::new();
        assert!(floor().push_out(&mut x, |n| normals.push(*n)));
        assert_eq!(x, Vector::<2>::new(0.5, 0.0));
        assert_eq!(normals, vec![Vector::<2>::new(0.0, 1.0)]);
        // On the face it is outside: not moved again.
        assert!(!floor().push_out(&mut x, |_| panic!("moved twice")));
        // A corner of two slabs: out of each in turn.
        let corner = WallBoxes {
            boxes: vec![
                (Vector::<2>::new(-1.0, -1.0), Vector::<2>::new(2.0, 0.0)),
                (Vector::<2>::new(-1.0, -1.0), Vector::<2>::new(0.0, 2.0)),
            ],
        };
        let mut x = Vector::<2>::new(-0.001, -0.003);
        assert!(corner.push_out(&mut x, |_| {}));
        assert_eq!(x, Vector::<2>::new(0.0, 0.0));
    }

    #[test]
    fn a_centre_inside_a_wall_is_sent_out_through_the_nearest_face() {
        let mut out = Vec::new();
        floor().contacts(&Vector::<2>::new(0.5, -0.002), 0.005, &mut out);
        assert_eq!(out[0].normal, Vector::<2>::new(0.0, 1.0));
        assert!((out[0].depth - 0.007).abs() < 1e-15);
    }
}
