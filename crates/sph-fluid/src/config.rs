//! What every model's configuration shares: the error that names the key,
//! and the range checks the models' `validate` methods are made of.
//!
//! A model's config struct (`HeatConfig`, `GasConfig`, `ReactionConfig`,
//! ...) lives in the model's crate with its serde defaults written once and
//! its own `validate`; a `ConfigError`'s `key` is the dotted path inside the
//! model's section (`rise_speed`), and whoever reads the file prefixes the
//! section (`gas.rise_speed`) and finds the line.

use crate::Real;

/// A configuration value that is missing, out of range or inconsistent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}`: {reason}")]
pub struct ConfigError {
    /// Dotted key path within the model's section (`[i]` for array entries).
    pub key: String,
    /// What is wrong, with the value and its unit.
    pub reason: String,
}

impl ConfigError {
    /// An error at `key`.
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// The same error with `section.` before its key (`gas` + `rise_speed`).
    pub fn within(mut self, section: &str) -> Self {
        self.key = if self.key.is_empty() {
            section.to_owned()
        } else {
            format!("{section}.{}", self.key)
        };
        self
    }
}

/// `v` is finite and > 0.
pub fn finite_positive(key: &str, v: Real, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("{what} must be a positive number, got {v}"),
        ))
    }
}

/// `v` is finite and >= 0.
pub fn finite_non_negative(key: &str, v: Real, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("{what} must be zero or positive, got {v}"),
        ))
    }
}

/// 0 < `v` < 1.
pub fn in_open_unit(key: &str, v: Real) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("must lie strictly between 0 and 1, got {v}"),
        ))
    }
}

/// A vector of `dimension` finite components, m (or m/s, ...).
pub fn vector(key: &str, v: &[Real], dimension: usize) -> Result<(), ConfigError> {
    if v.len() != dimension {
        return Err(ConfigError::new(
            key,
            format!(
                "expected {dimension} components for a {dimension}D scene, got {}",
                v.len()
            ),
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(ConfigError::new(
            key,
            format!("component {x} is not finite"),
        ));
    }
    Ok(())
}

/// A box `key.lo` to `key.hi` with hi > lo on every axis.
pub fn boxed(key: &str, lo: &[Real], hi: &[Real], dimension: usize) -> Result<(), ConfigError> {
    let at = |k: &str| {
        if key.is_empty() {
            k.to_owned()
        } else {
            format!("{key}.{k}")
        }
    };
    vector(&at("lo"), lo, dimension)?;
    vector(&at("hi"), hi, dimension)?;
    if let Some(a) = (0..lo.len()).find(|&a| hi[a] <= lo[a]) {
        return Err(ConfigError::new(
            at("hi"),
            format!(
                "upper corner must exceed lower corner on axis {a} ({} <= {})",
                hi[a], lo[a]
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_prefixes_the_section() {
        let e = finite_positive("rise_speed", -1.0, "the rise speed").unwrap_err();
        assert_eq!(e.within("gas").key, "gas.rise_speed");
        assert_eq!(ConfigError::new("", "x").within("heat").key, "heat");
        assert!(in_open_unit("f", 1.0).is_err() && in_open_unit("f", 0.5).is_ok());
        assert!(finite_non_negative("g", f64::NAN, "g").is_err());
    }
}
