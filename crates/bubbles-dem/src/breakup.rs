//! Breakup of a bubble in high shear (behaviour 6 of the paper's list),
//! into two equal daughters.
//!
//! **Viscous (resolved) shear.** In a viscous bath the shear the SPH
//! resolves stretches a bubble against its surface tension: it breaks when
//! the capillary number Ca = mu_l gamma_dot r / sigma passes its critical
//! value for the viscosity ratio lambda = mu_g / mu_l. For bubbles
//! (lambda ~ 1e-4) slender-body theory gives Ca_c = 0.0541 lambda^(-2/3)
//! in simple shear (Hinch & Acrivos 1980): about 18 for CO in slag
//! (mu_g = 5e-5 Pa s, mu_l = 0.3 Pa s). (The Grace 1982 curve, for
//! lambda of order 0.1-1, does not apply to gas.) gamma_dot = sqrt(2 S:S)
//! from the kernel gradient of the liquid's velocity over the bubble's
//! share, in difference form: S the strain rate, so simple shear of rate
//! gamma gives gamma.
//!
//! **Turbulent (unresolved) shear.** Only when the scene gives a
//! turbulent dissipation rate epsilon (W/kg): the eddies of the bubble's
//! size shake it with <du^2> = 2 (epsilon d)^(2/3) (the inertial range's
//! second-order structure function), and it breaks when the Weber number
//! rho_l <du^2> d / sigma passes We_c = 1.17: Hinze's (1955) largest stable
//! diameter d_max = 0.725 (sigma / rho_l)^(3/5) epsilon^(-2/5). The
//! resolved laminar shear is not turbulence and is not used here.
//!
//! **Daughters.** Two of half the gas each, side by side along the
//! stretching axis (the strain's largest principal direction), at the
//! parent's velocity: moles and the gas's momentum are kept. No daughter
//! is made below `min_diameter`.

use serde::{Deserialize, Serialize};
use sph_fluid::Real;
use sph_kernels::by_dimension;

/// Hinch & Acrivos's coefficient of Ca_c = c lambda^(-2/3).
pub const HINCH_ACRIVOS: Real = 0.0541;

/// The second-order structure function's constant, <du^2> = C2 (eps d)^(2/3).
pub const STRUCTURE_CONSTANT: Real = 2.0;

/// The critical capillary number for viscosity ratio `lambda`, 1.
pub fn critical_capillary(lambda: Real) -> Real {
    HINCH_ACRIVOS * lambda.powf(-2.0 / 3.0)
}

/// The capillary number of a bubble of radius r (m) in liquid of viscosity
/// mu (Pa s) sheared at gamma_dot (1/s), surface tension sigma (N/m).
pub fn capillary(mu: Real, gamma_dot: Real, radius: Real, sigma: Real) -> Real {
    mu * gamma_dot * radius / sigma
}

/// The Weber number of a bubble of diameter d (m) in turbulence of
/// dissipation rate eps (W/kg), liquid density rho (kg/m^3).
pub fn turbulent_weber(rho: Real, eps: Real, diameter: Real, sigma: Real) -> Real {
    rho * STRUCTURE_CONSTANT * (eps * diameter).powf(2.0 / 3.0) * diameter / sigma
}

/// Hinze's largest stable diameter at Weber number `we_c`, m.
pub fn hinze_diameter(we_c: Real, sigma: Real, rho: Real, eps: Real) -> Real {
    (we_c / STRUCTURE_CONSTANT).powf(0.6) * (sigma / rho).powf(0.6) * eps.powf(-0.4)
}

/// The strain rate's magnitude sqrt(2 S:S) and its stretching axis (unit,
/// in x, y, z; 2D: z = 0) from the velocity gradient G_ij = du_i/dx_j.
pub fn strain_of<const D: usize>(gradient: &[[Real; 3]; 3]) -> (Real, [Real; 3]) {
    let mut s = [[0.0; 3]; 3];
    let mut ss = 0.0;
    for i in 0..D {
        for j in 0..D {
            s[i][j] = 0.5 * (gradient[i][j] + gradient[j][i]);
            ss += s[i][j] * s[i][j];
        }
    }
    let rate = (2.0 * ss).sqrt();
    if rate == 0.0 {
        let mut axis = [0.0; 3];
        axis[0] = 1.0;
        return (0.0, axis);
    }
    // The largest eigenvector by power iteration on S + |S| I (all
    // eigenvalues shifted non-negative); from a start that is not
    // orthogonal to it for a trace-free S.
    let shift = ss.sqrt();
    let mut v = [0.6, 0.48, by_dimension::<D, _>(0.0, 0.64)];
    for _ in 0..200 {
        let mut next = [0.0; 3];
        for i in 0..D {
            next[i] = shift * v[i];
            for j in 0..D {
                next[i] += s[i][j] * v[j];
            }
        }
        let n = next.iter().map(|x| x * x).sum::<Real>().sqrt();
        if n == 0.0 {
            break;
        }
        v = next.map(|x| x / n);
    }
    (rate, v)
}

/// `[bubbles.breakup]`: bubbles break in high shear.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BreakupConfig {
    /// The gas's viscosity mu_g, Pa s, for lambda = mu_g / mu_l (5e-5: CO
    /// near 1800 K).
    #[serde(default = "default_gas_viscosity")]
    pub gas_viscosity: Real,
    /// Overrides Ca_c (default: Hinch & Acrivos at the local lambda).
    #[serde(default)]
    pub critical_capillary: Option<Real>,
    /// The turbulent dissipation rate epsilon, W/kg (none: no turbulent
    /// breakup).
    #[serde(default)]
    pub turbulent_dissipation: Option<Real>,
    /// We_c of turbulent breakup (1.17: Hinze's d_max coefficient 0.725).
    #[serde(default = "default_critical_weber")]
    pub critical_weber: Real,
}

fn default_gas_viscosity() -> Real {
    5e-5
}
fn default_critical_weber() -> Real {
    1.17
}

impl BreakupConfig {
    /// Range checks; keys relative to `[bubbles.breakup]`.
    pub fn validate(&self) -> Result<(), sph_fluid::ConfigError> {
        use sph_fluid::config::finite_positive;
        finite_positive(
            "gas_viscosity",
            self.gas_viscosity,
            "the gas viscosity (Pa s)",
        )?;
        if let Some(c) = self.critical_capillary {
            finite_positive("critical_capillary", c, "the critical capillary number")?;
        }
        if let Some(e) = self.turbulent_dissipation {
            finite_positive(
                "turbulent_dissipation",
                e,
                "the turbulent dissipation rate (W/kg)",
            )?;
        }
        finite_positive(
            "critical_weber",
            self.critical_weber,
            "the critical Weber number",
        )
    }

    /// Whether a bubble of radius r breaks in liquid of viscosity mu
    /// (Pa s) and density rho (kg/m^3) sheared at gamma_dot (1/s).
    pub fn breaks(&self, radius: Real, mu: Real, rho: Real, gamma_dot: Real, sigma: Real) -> bool {
        let ca_c = self
            .critical_capillary
            .unwrap_or_else(|| critical_capillary(self.gas_viscosity / mu));
        if capillary(mu, gamma_dot, radius, sigma) > ca_c {
            return true;
        }
        self.turbulent_dissipation
            .is_some_and(|eps| turbulent_weber(rho, eps, 2.0 * radius, sigma) > self.critical_weber)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_critical_capillary_number_of_co_in_slag() {
        // 0.0541 (5e-5 / 0.3)^(-2/3) = 17.9.
        let ca = critical_capillary(5e-5 / 0.3);
        assert!((ca - 17.86).abs() < 0.01, "{ca}");
    }

    #[test]
    fn hinze_diameter_is_where_the_weber_number_is_critical() {
        let (sigma, rho, eps) = (0.45, 2800.0, 0.5);
        let d = hinze_diameter(1.17, sigma, rho, eps);
        assert!((turbulent_weber(rho, eps, d, sigma) - 1.17).abs() < 1e-12);
        // Hinze's coefficient.
        let hinze = 0.725 * (sigma / rho).powf(0.6) * eps.powf(-0.4);
        assert!((d / hinze - 1.0).abs() < 1e-3, "{d} vs {hinze}");
    }

    #[test]
    fn simple_shear_has_rate_gamma_and_stretches_at_45_degrees() {
        // u = (gamma y, 0, 0): du_x/dy = gamma.
        let mut g = [[0.0; 3]; 3];
        g[0][1] = 3.0;
        for (rate, axis) in [strain_of::<2>(&g), strain_of::<3>(&g)] {
            assert!((rate - 3.0).abs() < 1e-12);
            let h = std::f64::consts::FRAC_1_SQRT_2;
            assert!(
                (axis[0].abs() - h).abs() < 1e-9 && (axis[1].abs() - h).abs() < 1e-9,
                "{axis:?}"
            );
            assert!(
                axis[0] * axis[1] > 0.0,
                "the extension axis, not the compression one"
            );
            assert!(axis[2].abs() < 1e-9);
        }
        // Uniaxial extension along z in 3D.
        let mut g = [[0.0; 3]; 3];
        g[2][2] = 2.0;
        g[0][0] = -1.0;
        g[1][1] = -1.0;
        let (_, axis) = strain_of::<3>(&g);
        assert!((axis[2].abs() - 1.0).abs() < 1e-9, "{axis:?}");
    }

    #[test]
    fn the_thresholds_decide() {
        let c = BreakupConfig {
            gas_viscosity: 5e-5,
            critical_capillary: None,
            turbulent_dissipation: None,
            critical_weber: 1.17,
        };
        let (mu, sigma, r) = (0.3, 0.45, 0.005);
        let gamma_c = critical_capillary(5e-5 / mu) * sigma / (mu * r);
        assert!(!c.breaks(r, mu, 2800.0, 0.99 * gamma_c, sigma));
        assert!(c.breaks(r, mu, 2800.0, 1.01 * gamma_c, sigma));
        let turbulent = BreakupConfig {
            turbulent_dissipation: Some(0.5),
            ..c
        };
        let d = hinze_diameter(1.17, sigma, 2800.0, 0.5);
        assert!(!turbulent.breaks(0.49 * d, mu, 2800.0, 0.0, sigma));
        assert!(turbulent.breaks(0.51 * d, mu, 2800.0, 0.0, sigma));
    }
}
