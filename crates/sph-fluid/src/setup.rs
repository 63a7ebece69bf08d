//! Building particle sets: lattice-filled fluid blocks and walls of boundary
//! particles. Geometry only; the scene file layer sits above this.

use crate::{ParticleKind, Particles, Real, TaitEos5, Vector};

/// Lattice points `lo + (i + 1/2) dx` inside the box [lo, hi], m.
pub fn lattice<const D: usize>(lo: &Vector<D>, hi: &Vector<D>, dx: Real) -> Vec<Vector<D>> {
    let counts: Vec<usize> = (0..D)
        .map(|a| (((hi[a] - lo[a]) / dx) + 1e-9).floor().max(0.0) as usize)
        .collect();
    let total: usize = counts.iter().product();
    (0..total)
        .map(|mut code| {
            let mut x = *lo;
            for a in 0..D {
                x[a] += ((code % counts[a]) as Real + 0.5) * dx;
                code /= counts[a];
            }
            x
        })
        .collect()
}

/// Fills [lo, hi] with fluid particles of mass rho dx^D. With `surface` set
/// (the free-surface height along -g) the initial density is hydrostatic,
/// rho(p = rho0 |g| depth) by eq 5 (the bath weighs rho0: `weight_density`),
/// so the bath starts in balance; otherwise rho = rho0.
#[allow(clippy::too_many_arguments)]
pub fn add_fluid_block<const D: usize>(
    particles: &mut Particles<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    dx: Real,
    material: u16,
    eos: &TaitEos5,
    velocity: Vector<D>,
    hydrostatic: Option<(Vector<D>, Real)>,
) -> usize {
    let rho0 = eos.reference_density();
    let volume = dx.powi(D as i32);
    let points = lattice(lo, hi, dx);
    for x in &points {
        let rho = match hydrostatic {
            Some((g, surface)) => {
                let gn = g.norm();
                let up = -g / gn;
                let depth = (surface - x.dot(&up)).max(0.0);
                eos.density(eos.background_pressure() + rho0 * gn * depth)
            }
            None => rho0,
        };
        // Mass rho dx^D: the particle's volume m / rho is then its lattice
        // cell. With rho0 dx^D a compressed particle's volume came out 1 %
        // short of its cell at the floor of a slag bath, the pressure term's
        // gradient with it, and the still bath's floor pressure settled
        // 2 % above its weight.
        particles.push(
            ParticleKind::Fluid,
            material,
            rho * volume,
            *x,
            velocity,
            rho,
            Vector::<D>::zeros(),
        );
    }
    points.len()
}

/// Fills the solid box [lo, hi] with boundary particles moving at `velocity`.
pub fn add_wall_block<const D: usize>(
    particles: &mut Particles<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    dx: Real,
    material: u16,
    rho0: Real,
    velocity: Vector<D>,
) -> usize {
    let mass = rho0 * dx.powi(D as i32);
    let points = lattice(lo, hi, dx);
    for x in &points {
        particles.push(
            ParticleKind::Boundary,
            material,
            mass,
            *x,
            velocity,
            rho0,
            velocity,
        );
    }
    points.len()
}

/// Walls `layers` particles thick around the box [lo, hi] (the fluid side),
/// on every non-periodic axis; the top face (along +axis `up`) is left open
/// when `open_top`. Returns the number of particles added.
#[allow(clippy::too_many_arguments)]
pub fn add_tank<const D: usize>(
    particles: &mut Particles<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    dx: Real,
    layers: usize,
    periodic: [bool; D],
    open_top: Option<usize>,
    material: u16,
    rho0: Real,
) -> usize {
    let t = layers as Real * dx;
    let mut outer_lo = *lo;
    let mut outer_hi = *hi;
    for a in 0..D {
        if !periodic[a] {
            outer_lo[a] -= t;
            if open_top != Some(a) {
                outer_hi[a] += t;
            }
        }
    }
    let mass = rho0 * dx.powi(D as i32);
    let mut added = 0;
    for x in lattice(&outer_lo, &outer_hi, dx) {
        let inside = (0..D).all(|a| {
            x[a] > lo[a] && x[a] < hi[a] || periodic[a] || (open_top == Some(a) && x[a] > lo[a])
        });
        if !inside {
            particles.push(
                ParticleKind::Boundary,
                material,
                mass,
                x,
                Vector::<D>::zeros(),
                rho0,
                Vector::<D>::zeros(),
            );
            added += 1;
        }
    }
    added
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Material;

    #[test]
    fn tank_has_walls_on_bounded_faces_only() {
        let mut p = Particles::<2>::default();
        let (lo, hi) = (Vector::<2>::zeros(), Vector::<2>::new(1.0, 0.5));
        let n = add_tank(&mut p, &lo, &hi, 0.1, 3, [false, false], Some(1), 0, 1000.0);
        // floor 16 x 3 plus two side walls 3 x 5.
        assert_eq!(n, 16 * 3 + 2 * 3 * 5);
        let mut q = Particles::<2>::default();
        let m = add_tank(&mut q, &lo, &hi, 0.1, 3, [true, false], None, 0, 1000.0);
        assert_eq!(m, 2 * 10 * 3);
        let eos = TaitEos5::new(&Material {
            name: "w".into(),
            density: 1000.0,
            viscosity: 0.0,
            sound_speed: 10.0,
            gamma: 7.0,
            background_pressure: 0.0,
            cavitation_pressure: None,
        });
        let f = add_fluid_block(&mut q, &lo, &hi, 0.1, 0, &eos, Vector::<2>::zeros(), None);
        assert_eq!(f, 50);
        assert!(q.position.iter().all(|x| x[0] > 0.0 && x[0] < 1.0));
    }
}
