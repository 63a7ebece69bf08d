//! Enthalpy per unit mass and its inverse (paper eq 8):
//! H(T) = int_0^T c_p dT' + L [1 - f_s(T)],
//! f_s = 1 below the solidus, 0 above the liquidus, linear between. With
//! c_p piecewise linear in T, H is piecewise quadratic between the break
//! points (c_p nodes, solidus, liquidus) and is inverted exactly there. A
//! pure substance (solidus = liquidus) has a jump of L in H at the melting
//! point; T stays at the melting point across it and f_s is read from H.

use crate::Real;
use serde::{Deserialize, Serialize};

/// Thermal properties of one material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThermalMaterial {
    /// Conductivity k, W/(m K): `(T, k)` nodes, linear between, constant beyond (one node: constant).
    pub conductivity: Vec<(Real, Real)>,
    /// Specific heat c_p, J/(kg K): `(T, c_p)` nodes as above.
    pub heat_capacity: Vec<(Real, Real)>,
    /// Latent heat L, J/kg (0: no phase change).
    pub latent_heat: Real,
    /// Solidus temperature, K.
    pub solidus: Real,
    /// Liquidus temperature, K (>= solidus).
    pub liquidus: Real,
    /// mu(f_s = 1) / mu(f_s = 0) of the solidification viscosity law
    /// mu = mu_melt R^{f_s} (1: viscosity independent of f_s).
    #[serde(default = "one")]
    pub solid_viscosity_ratio: Real,
}

fn one() -> Real {
    1.0
}

/// Linear interpolation in `(T, value)` nodes, constant beyond the ends.
pub fn table(nodes: &[(Real, Real)], t: Real) -> Real {
    match nodes {
        [] => 0.0,
        [(_, v)] => *v,
        _ => {
            if t <= nodes[0].0 {
                return nodes[0].1;
            }
            for w in nodes.windows(2) {
                let ((t0, v0), (t1, v1)) = (w[0], w[1]);
                if t <= t1 {
                    return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
                }
            }
            nodes[nodes.len() - 1].1
        }
    }
}

/// One interval [t0, t1) of the curve: H = h0 + b (T - t0) + a/2 (T - t0)^2.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Piece {
    t0: Real,
    t1: Real,
    h0: Real,
    b: Real,
    a: Real,
}

/// The H(T) curve of a material, prepared for fast exact inversion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnthalpyCurve {
    pieces: Vec<Piece>,
    latent_heat: Real,
    solidus: Real,
    liquidus: Real,
}

impl EnthalpyCurve {
    /// The curve of one material: H(T) integrated from its c_p table, with
    /// the latent heat spread over the solidus-liquidus range.
    pub fn new(m: &ThermalMaterial) -> Self {
        let cp = |t: Real| table(&m.heat_capacity, t);
        let mut breaks: Vec<Real> = vec![0.0, m.solidus, m.liquidus];
        breaks.extend(m.heat_capacity.iter().map(|&(t, _)| t).filter(|&t| t > 0.0));
        breaks.sort_by(|a, b| a.total_cmp(b));
        breaks.dedup();
        let mushy_slope = if m.liquidus > m.solidus {
            m.latent_heat / (m.liquidus - m.solidus)
        } else {
            0.0
        };
        let fs = |t: Real| solid_fraction_of(m.solidus, m.liquidus, t);
        let mut pieces = Vec::new();
        // H just above 0 K: all latent heat still to come when solid (f_s = 1 at T = 0 unless the solidus is 0).
        let mut h = m.latent_heat * (1.0 - fs(0.0));
        for (i, &t0) in breaks.iter().enumerate() {
            let t1 = breaks.get(i + 1).copied().unwrap_or(Real::INFINITY);
            // A pure substance melts at t0: H jumps by L there.
            if m.liquidus == m.solidus && t0 == m.solidus && m.latent_heat > 0.0 {
                pieces.push(Piece {
                    t0,
                    t1: t0,
                    h0: h,
                    b: 0.0,
                    a: 0.0,
                });
                h += m.latent_heat;
            }
            let c0 = cp(t0);
            let a = if t1.is_finite() {
                (cp(t1) - c0) / (t1 - t0)
            } else {
                0.0
            };
            let a = if m.heat_capacity.iter().any(|&(t, _)| t > t0) {
                a
            } else {
                0.0
            };
            let mid = if t1.is_finite() {
                0.5 * (t0 + t1)
            } else {
                t0 + 1.0
            };
            let b = c0
                + if mid > m.solidus && mid < m.liquidus {
                    mushy_slope
                } else {
                    0.0
                };
            pieces.push(Piece {
                t0,
                t1,
                h0: h,
                b,
                a,
            });
            if t1.is_finite() {
                let dt = t1 - t0;
                h += b * dt + 0.5 * a * dt * dt;
            }
        }
        Self {
            pieces,
            latent_heat: m.latent_heat,
            solidus: m.solidus,
            liquidus: m.liquidus,
        }
    }

    /// H(T), J/kg. At a pure substance's melting point, the solid's: solid
    /// at or below the solidus (`enthalpy_at` gives any point of the jump).
    pub fn enthalpy(&self, t: Real) -> Real {
        self.enthalpy_at(t, solid_fraction_of(self.solidus, self.liquidus, t))
    }

    /// H at temperature `t`, K, and solid fraction `fs`: `fs` matters only
    /// on a pure substance's isothermal jump (T = solidus = liquidus), where
    /// H = H_solid + (1 - fs) L; elsewhere f_s follows from T.
    pub fn enthalpy_at(&self, t: Real, fs: Real) -> Real {
        let t = t.max(0.0);
        if let Some(jump) = self.pieces.iter().find(|p| p.t1 == p.t0 && p.t0 == t) {
            return jump.h0 + (1.0 - fs.clamp(0.0, 1.0)) * self.latent_heat;
        }
        let p = self
            .pieces
            .iter()
            .rev()
            .find(|p| t >= p.t0 && p.t1 > p.t0)
            .unwrap_or(&self.pieces[0]);
        let x = t - p.t0;
        p.h0 + p.b * x + 0.5 * p.a * x * x
    }

    /// T(H), K, and the solid fraction there.
    pub fn temperature(&self, h: Real) -> (Real, Real) {
        let first = &self.pieces[0];
        if h <= first.h0 {
            let b = first.b.max(1e-300);
            return ((h - first.h0) / b + first.t0, 1.0);
        }
        for (i, p) in self.pieces.iter().enumerate() {
            let h_end = self
                .pieces
                .get(i + 1)
                .map(|q| q.h0)
                .unwrap_or(Real::INFINITY);
            if h <= h_end {
                if p.t1 == p.t0 {
                    // On the isothermal jump of a pure substance.
                    let fs = if self.latent_heat > 0.0 {
                        ((h_end - h) / self.latent_heat).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    return (p.t0, fs);
                }
                let dh = h - p.h0;
                let x = if p.a.abs() * dh < 1e-12 * p.b * p.b {
                    dh / p.b
                } else {
                    // Stable root of a/2 x^2 + b x - dh = 0.
                    2.0 * dh / (p.b + (p.b * p.b + 2.0 * p.a * dh).max(0.0).sqrt())
                };
                let t = p.t0 + x;
                return (t, solid_fraction_of(self.solidus, self.liquidus, t));
            }
        }
        unreachable!("the last piece extends to infinity")
    }
}

/// f_s(T): 1 at or below the solidus, 0 at or above the liquidus, linear between.
pub fn solid_fraction_of(solidus: Real, liquidus: Real, t: Real) -> Real {
    if t <= solidus {
        1.0
    } else if t >= liquidus {
        0.0
    } else {
        (liquidus - t) / (liquidus - solidus)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn slag() -> ThermalMaterial {
        ThermalMaterial {
            conductivity: vec![(0.0, 1.5)],
            heat_capacity: vec![(300.0, 800.0), (1500.0, 1300.0)],
            latent_heat: 4e5,
            solidus: 1550.0,
            liquidus: 1650.0,
            solid_viscosity_ratio: 1e5,
        }
    }

    #[test]
    fn constant_cp_no_latent_is_linear() {
        let m = ThermalMaterial {
            conductivity: vec![(0.0, 53.0)],
            heat_capacity: vec![(0.0, 241.0)],
            latent_heat: 0.0,
            solidus: 0.0,
            liquidus: 0.0,
            solid_viscosity_ratio: 1.0,
        };
        let c = EnthalpyCurve::new(&m);
        assert!((c.enthalpy(1000.0) - 241.0 * 1000.0).abs() < 1e-9);
        let (t, fs) = c.temperature(241.0 * 1773.0);
        assert!((t - 1773.0).abs() < 1e-9 && fs == 0.0);
    }

    /// At a pure substance's melting point a material starts solid (the
    /// docs: solid at or below the solidus), and `enthalpy_at` reaches the
    /// rest of the jump.
    #[test]
    fn pure_substance_at_its_melting_point_is_solid() {
        let m = ThermalMaterial {
            conductivity: vec![(0.0, 1.0)],
            heat_capacity: vec![(0.0, 1.0)],
            latent_heat: 10.0,
            solidus: 1000.0,
            liquidus: 1000.0,
            solid_viscosity_ratio: 1.0,
        };
        let c = EnthalpyCurve::new(&m);
        let (t, fs) = c.temperature(c.enthalpy(1000.0));
        assert_eq!((t, fs), (1000.0, 1.0));
        assert_eq!(c.enthalpy(1000.0), 1000.0);
        let (t, fs) = c.temperature(c.enthalpy_at(1000.0, 0.0));
        assert_eq!((t, fs), (1000.0, 0.0));
        assert_eq!(c.enthalpy_at(1000.0, 0.25), 1007.5);
        // Away from the jump f_s follows from T.
        assert_eq!(c.enthalpy_at(1001.0, 1.0), c.enthalpy(1001.0));
    }

    #[test]
    fn mushy_zone_holds_the_latent_heat() {
        let c = EnthalpyCurve::new(&slag());
        let jump = c.enthalpy(1650.0) - c.enthalpy(1550.0);
        let sensible = 1300.0 * 100.0;
        assert!((jump - (sensible + 4e5)).abs() < 1e-6, "{jump}");
        let (t, fs) = c.temperature(c.enthalpy(1600.0));
        assert!((t - 1600.0).abs() < 1e-9 && (fs - 0.5).abs() < 1e-12);
    }

    #[test]
    fn pure_substance_melts_isothermally() {
        let m = ThermalMaterial {
            conductivity: vec![(0.0, 1.0)],
            heat_capacity: vec![(0.0, 1000.0)],
            latent_heat: 4e5,
            solidus: 1000.0,
            liquidus: 1000.0,
            solid_viscosity_ratio: 1.0,
        };
        let c = EnthalpyCurve::new(&m);
        let h_solid = 1000.0 * 1000.0;
        let (t, fs) = c.temperature(h_solid + 1e5);
        assert!((t - 1000.0).abs() < 1e-12 && (fs - 0.75).abs() < 1e-12);
        let (t, fs) = c.temperature(h_solid + 4e5 + 1000.0 * 10.0);
        assert!((t - 1010.0).abs() < 1e-9 && fs == 0.0);
    }

    proptest! {
        #[test]
        fn temperature_inverts_enthalpy(t in 1.0f64..3000.0) {
            let c = EnthalpyCurve::new(&slag());
            let (back, _) = c.temperature(c.enthalpy(t));
            prop_assert!((back - t).abs() < 1e-8 * t.max(1.0), "{} -> {}", t, back);
        }

        #[test]
        fn enthalpy_is_increasing(t in 1.0f64..3000.0, dt in 1e-3f64..100.0) {
            let c = EnthalpyCurve::new(&slag());
            prop_assert!(c.enthalpy(t + dt) > c.enthalpy(t));
        }
    }
}
