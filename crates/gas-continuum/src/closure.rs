//! Slip closures: the gas velocity relative to the liquid. Eq 11's drag
//! balance H (v_g - v_l) + grad P = 0 is `LinearDrag`; other drag laws
//! plug in behind `DragClosure`.

use sph_fluid::{Real, Vector};

/// A drag law: the gas velocity relative to the liquid (eq 11 and others).
pub trait DragClosure<const D: usize>: Send + Sync {
    /// The closure's name (`linear_drag`, ...).
    fn name(&self) -> &'static str;
    /// Whether `slip_velocity` reads the pressure gradient (else it is not computed).
    fn needs_pressure_gradient(&self) -> bool {
        true
    }
    /// v_g - v_l, m/s, from the local pressure gradient (Pa/m), gravity
    /// (m/s^2) and gas fraction.
    fn slip_velocity(&self, grad_p: &Vector<D>, gravity: &Vector<D>, eps: Real) -> Vector<D>;
    /// The slip in a still bath of density `rho`, m/s (for step estimates).
    fn nominal_speed(&self, rho: Real, gravity: Real) -> Real;
}

/// Eq 11: v_slip = -grad P / H with one constant H, kg/(m^3 s). In a
/// hydrostatic bath grad P = rho g, so the gas rises at rho g / H.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearDrag {
    /// Drag coefficient H, kg/(m^3 s).
    pub coefficient: Real,
}

impl LinearDrag {
    /// The H that makes gas rise at `speed` through a still bath of `rho`
    /// (docs/references.md: H = rho g / (1 m/s), 2.75e4 for slag).
    pub fn for_rise_speed(rho: Real, gravity: Real, speed: Real) -> Self {
        Self {
            coefficient: rho * gravity / speed,
        }
    }
}

impl<const D: usize> DragClosure<D> for LinearDrag {
    fn name(&self) -> &'static str {
        "linear_drag"
    }
    fn slip_velocity(&self, grad_p: &Vector<D>, _gravity: &Vector<D>, _eps: Real) -> Vector<D> {
        -grad_p / self.coefficient
    }
    fn nominal_speed(&self, rho: Real, gravity: Real) -> Real {
        rho * gravity / self.coefficient
    }
}

/// A fixed slip speed against gravity, m/s (the Kynch test's "constant slip").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantSlip {
    /// Slip speed against gravity, m/s.
    pub speed: Real,
}

impl<const D: usize> DragClosure<D> for ConstantSlip {
    fn name(&self) -> &'static str {
        "constant_slip"
    }
    fn needs_pressure_gradient(&self) -> bool {
        false
    }
    fn slip_velocity(&self, _grad_p: &Vector<D>, gravity: &Vector<D>, _eps: Real) -> Vector<D> {
        let g = gravity.norm();
        if g > 0.0 {
            -gravity * (self.speed / g)
        } else {
            Vector::<D>::zeros()
        }
    }
    fn nominal_speed(&self, _rho: Real, _gravity: Real) -> Real {
        self.speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydrostatic_slip_is_the_rise_speed_upward() {
        let g = Vector::<2>::new(0.0, -9.81);
        let drag = LinearDrag::for_rise_speed(2800.0, 9.81, 1.0);
        // docs/references.md: H = 2.75e4 for slag.
        assert!((drag.coefficient - 2.7468e4).abs() < 1.0);
        let grad_p = g * 2800.0; // pressure grows downward: grad P = rho g
        let u = DragClosure::<2>::slip_velocity(&drag, &grad_p, &g, 0.0);
        assert!((u - Vector::<2>::new(0.0, 1.0)).norm() < 1e-12);
        let c = ConstantSlip { speed: 0.3 };
        let u = DragClosure::<2>::slip_velocity(&c, &grad_p, &g, 0.0);
        assert!((u - Vector::<2>::new(0.0, 0.3)).norm() < 1e-15);
    }
}
