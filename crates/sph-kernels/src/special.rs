//! Special functions the models and the validation share.

/// erf x, accurate to ~1e-15 (Abramowitz & Stegun 7.1.26, 1.5e-7, is
/// too coarse for a convergence study): the Maclaurin series below 2.5,
/// the complement's continued fraction above.
pub fn erf(x: f64) -> f64 {
    if x < 0.0 {
        return -erf(-x);
    }
    if x < 2.5 {
        erf_series(x)
    } else {
        1.0 - erfc_fraction(x)
    }
}

/// erfc x = 1 - erf x, accurate to ~1e-15 (relative, above 2.5).
pub fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.5 {
        1.0 - erf_series(x)
    } else {
        erfc_fraction(x)
    }
}

/// erf x = 2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1)).
fn erf_series(x: f64) -> f64 {
    let mut term = x;
    let mut sum = x;
    let x2 = x * x;
    for n in 1..200 {
        term *= -x2 / n as f64;
        let add = term / (2 * n + 1) as f64;
        sum += add;
        if add.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    2.0 / std::f64::consts::PI.sqrt() * sum
}

/// erfc by its continued fraction (Lentz), fast for x >= 2.5.
fn erfc_fraction(x: f64) -> f64 {
    let mut f = x;
    let mut c = x;
    let mut d = 0.0;
    for n in 1..200 {
        let an = n as f64 / 2.0;
        d = x + an * d;
        d = 1.0 / d;
        c = x + an / c;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() / (f * std::f64::consts::PI.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_function_values() {
        // Abramowitz & Stegun table 7.1 and erfc(3) = 2.209049699858544e-5.
        assert!((erf(0.5) - 0.520_499_877_813_046_5).abs() < 1e-15);
        assert!((erf(1.0) - 0.842_700_792_949_714_9).abs() < 1e-15);
        assert!((erfc(3.0) / 2.209_049_699_858_544e-5 - 1.0).abs() < 1e-13);
        assert!((erf(-1.0) + erf(1.0)).abs() < 1e-15);
        assert_eq!(erfc(0.0), 1.0);
    }
}
