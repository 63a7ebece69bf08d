//! Tait equation of state, paper eq 5: P = P0 [(rho/rho0)^gamma - 1] + p_b,
//! P0 = rho0 c0^2 / gamma, with an optional background pressure p_b (0 by
//! default) and an optional floor, the material's cavitation pressure.

use crate::{Material, Real};

/// Eq 5 for one material.
#[derive(Clone, Copy, Debug)]
pub struct TaitEos5 {
    rho0: Real,
    /// P0 = rho0 c0^2 / gamma, Pa.
    p0: Real,
    gamma: Real,
    /// Background pressure p_b, Pa.
    background: Real,
    /// gamma as an integer when it is one (powi is exact and fast).
    gamma_int: Option<i32>,
    /// Lowest pressure, Pa (-inf: unlimited tension).
    floor: Real,
    /// 1 / rho0 and c0^2 = gamma P0 / rho0, for `sound_speed_squared`
    /// without a division (it runs once per pair of the density diffusion).
    inv_rho0: Real,
    c0_squared: Real,
}

impl TaitEos5 {
    /// Eq 5 with the reference density, sound speed, gamma, background and
    /// cavitation pressures of material `m`.
    pub fn new(m: &Material) -> Self {
        let gamma_int = (m.gamma.fract() == 0.0 && m.gamma.abs() < 32.0).then_some(m.gamma as i32);
        let p0 = m.density * m.sound_speed * m.sound_speed / m.gamma;
        Self {
            rho0: m.density,
            p0,
            gamma: m.gamma,
            background: m.background_pressure,
            gamma_int,
            floor: m.cavitation_pressure.unwrap_or(Real::NEG_INFINITY),
            inv_rho0: 1.0 / m.density,
            c0_squared: m.gamma * p0 / m.density,
        }
    }

    /// Pressure, Pa, at density `rho`, kg/m^3.
    #[inline(always)]
    pub fn pressure(&self, rho: Real) -> Real {
        let ratio = rho / self.rho0;
        let pow = match self.gamma_int {
            Some(g) => powi_inline(ratio, g),
            None => ratio.powf(self.gamma),
        };
        (self.p0 * (pow - 1.0) + self.background).max(self.floor)
    }

    /// Density at pressure `p` (inverse of eq 5), kg/m^3. Pressures below -P0
    /// (beyond the EOS's cavitation limit) map to zero density.
    #[inline(always)]
    pub fn density(&self, p: Real) -> Real {
        let base = 1.0 + (p - self.background) / self.p0;
        if base <= 0.0 {
            return 0.0;
        }
        self.rho0 * base.powf(1.0 / self.gamma)
    }

    /// dp/d(rho) = c0^2 (rho/rho0)^(gamma - 1), m^2/s^2: the square of the
    /// sound speed at density `rho` (eq 5 differentiated; the floor ignored).
    #[inline(always)]
    pub fn sound_speed_squared(&self, rho: Real) -> Real {
        let ratio = rho * self.inv_rho0;
        let pow = match self.gamma_int {
            Some(g) => powi_inline(ratio, g - 1),
            None => ratio.powf(self.gamma - 1.0),
        };
        self.c0_squared * pow
    }

    /// Background pressure p_b, Pa.
    pub fn background_pressure(&self) -> Real {
        self.background
    }

    /// Reference density rho0, kg/m^3.
    pub fn reference_density(&self) -> Real {
        self.rho0
    }
}

/// x^n by repeated squaring, inlined: `powi` with an exponent known only at
/// run time is a library call on every pair of the density diffusion. The
/// same multiplications in the same order as that call, so the same bits.
#[inline(always)]
fn powi_inline(mut x: Real, n: i32) -> Real {
    if n == 6 {
        // gamma = 7, the fluids' usual exponent, unrolled: the loop's
        // products (x^2 (x^2)^2) without its branches.
        let x2 = x * x;
        return x2 * (x2 * x2);
    }
    let mut left = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if left & 1 == 1 {
            r *= x;
        }
        left /= 2;
        if left == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { 1.0 / r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_power_is_powi_bit_for_bit() {
        for n in -8..=12 {
            for x in [0.97, 1.0, 1.003_7, 1.05, 2.5] {
                let runtime_n = std::hint::black_box(n);
                assert_eq!(
                    powi_inline(x, n).to_bits(),
                    x.powi(runtime_n).to_bits(),
                    "{x}^{n}"
                );
            }
        }
    }

    #[test]
    fn inverse_round_trips_and_matches_reference() {
        // docs/references.md: slag rho0 = 2800, c0 = 31.3, H = 0.5 -> p = 13.73 kPa, rho/rho0 = 1.0049.
        let m = Material {
            name: "slag".into(),
            density: 2800.0,
            viscosity: 0.3,
            sound_speed: 10.0 * (2.0f64 * 9.81 * 0.5).sqrt(),
            gamma: 7.0,
            background_pressure: 0.0,
            cavitation_pressure: None,
        };
        let eos = TaitEos5::new(&m);
        let p: Real = 2800.0 * 9.81 * 0.5;
        assert!((p - 13734.0).abs() < 1.0);
        let rho = eos.density(p);
        assert!((rho / 2800.0 - 1.0049).abs() < 1e-4, "{}", rho / 2800.0);
        assert!((eos.pressure(rho) - p).abs() < 1e-8 * p);
        assert_eq!(eos.pressure(2800.0), 0.0);
    }

    #[test]
    fn sound_speed_squared_is_the_slope_of_eq_5() {
        for gamma in [7.0, 1.4] {
            let m = Material {
                name: "bath".into(),
                density: 1000.0,
                viscosity: 0.0,
                sound_speed: 20.0,
                gamma,
                background_pressure: 0.0,
                cavitation_pressure: None,
            };
            let eos = TaitEos5::new(&m);
            assert!((eos.sound_speed_squared(1000.0) - 400.0).abs() < 1e-9);
            for rho in [990.0, 1010.0, 1050.0] {
                let d = 1e-3;
                let slope = (eos.pressure(rho + d) - eos.pressure(rho - d)) / (2.0 * d);
                let c2 = eos.sound_speed_squared(rho);
                assert!((slope / c2 - 1.0).abs() < 1e-8, "gamma {gamma}, rho {rho}");
            }
        }
    }
}
