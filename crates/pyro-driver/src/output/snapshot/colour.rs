//! Colour maps: a scalar in [0, 1] to a colour.

use super::{NAN_GREY, Rgb, SnapshotError};
use std::fmt;
use std::str::FromStr;
/// Colour map used to turn a scalar value into a colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Colormap {
    /// Blue (minimum) → cyan → green → yellow → red (maximum), like "jet".
    #[default]
    BlueRed,
    /// Dark purple/black (minimum) → red → orange → pale yellow (maximum);
    /// a piecewise-linear approximation of the perceptual "inferno" map.
    Inferno,
}

pub(super) const BLUE_RED_STOPS: &[(f64, Rgb)] = &[
    (0.0, [0, 0, 150]),
    (0.13, [0, 0, 255]),
    (0.36, [0, 255, 255]),
    (0.5, [0, 255, 0]),
    (0.64, [255, 255, 0]),
    (0.87, [255, 0, 0]),
    (1.0, [160, 0, 0]),
];

pub(super) const INFERNO_STOPS: &[(f64, Rgb)] = &[
    (0.0, [0, 0, 4]),
    (0.1, [22, 11, 57]),
    (0.2, [66, 10, 104]),
    (0.3, [106, 23, 110]),
    (0.4, [147, 38, 103]),
    (0.5, [188, 55, 84]),
    (0.6, [221, 81, 58]),
    (0.7, [243, 120, 25]),
    (0.8, [252, 165, 10]),
    (0.9, [246, 215, 70]),
    (1.0, [252, 255, 164]),
];

impl Colormap {
    pub(super) const NAMES: &'static str = "blue_red, inferno";

    /// Colour at normalised position `t` in [0, 1] (clamped); NaN gives grey.
    pub fn colour(self, t: f64) -> [u8; 3] {
        if t.is_nan() {
            return NAN_GREY;
        }
        let stops = match self {
            Colormap::BlueRed => BLUE_RED_STOPS,
            Colormap::Inferno => INFERNO_STOPS,
        };
        let t = t.clamp(0.0, 1.0);
        for w in stops.windows(2) {
            let ((t0, c0), (t1, c1)) = (w[0], w[1]);
            if t <= t1 {
                let f = (t - t0) / (t1 - t0);
                let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
                return [mix(c0[0], c1[0]), mix(c0[1], c1[1]), mix(c0[2], c1[2])];
            }
        }
        stops[stops.len() - 1].1
    }
}

impl FromStr for Colormap {
    type Err = SnapshotError;
    /// Parses "blue_red" or "inferno" (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "blue_red" => Ok(Colormap::BlueRed),
            "inferno" => Ok(Colormap::Inferno),
            _ => Err(SnapshotError::UnknownColormap(s.to_string())),
        }
    }
}

impl fmt::Display for Colormap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Colormap::BlueRed => "blue_red",
            Colormap::Inferno => "inferno",
        })
    }
}
