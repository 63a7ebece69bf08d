//! Injection (`[[bubble_source]]`): bubbles born at a point or uniformly
//! in a box, at a rate in bubbles/s or mol/s, with a fixed or log-normal
//! diameter, between a start and an end time. Each source draws from its
//! own ChaCha8 stream (portable: the same seed gives the same bubbles on
//! every machine) whose position is checkpointed.

use crate::config::BubbleSourceConfig;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sph_fluid::{Real, Vector};

/// Draws of a box source's position before it accepts an overlap.
pub const PLACEMENT_TRIES: usize = 20;

/// The most bubbles one source may make in one step: more is a rate no
/// bath resolves (the phase stops the run naming the source).
pub const MAX_BIRTHS_PER_STEP: usize = 10_000;

/// What a source hands the phase: a bubble to create.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Birth<const D: usize> {
    /// m.
    pub position: Vector<D>,
    /// m.
    pub diameter: Real,
}

/// The part of a source that evolves, for a checkpoint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SourceState {
    /// Bubbles (or moles) owed but not yet born.
    pub owed: Real,
    /// The diameter of the next bubble, m (NaN: not drawn yet).
    pub next_diameter: Real,
    /// Words of the random stream used so far.
    pub word_pos: u128,
}

/// A bubble source.
#[derive(Clone, Debug)]
pub struct BubbleSource<const D: usize> {
    config: BubbleSourceConfig,
    rng: ChaCha8Rng,
    state: SourceState,
}

impl<const D: usize> BubbleSource<D> {
    /// The source of `config` (validated), number `index` in the scene.
    pub fn new(config: BubbleSourceConfig, index: usize) -> Self {
        let seed = config.seed.unwrap_or(index as u64 + 1);
        Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            state: SourceState {
                owed: 0.0,
                next_diameter: Real::NAN,
                word_pos: 0,
            },
        }
    }

    /// Its configuration.
    pub fn config(&self) -> &BubbleSourceConfig {
        &self.config
    }

    /// The evolving state.
    pub fn state(&self) -> SourceState {
        SourceState {
            word_pos: self.rng.get_word_pos(),
            ..self.state
        }
    }

    /// Restores what `state` returned.
    pub fn restore(&mut self, s: SourceState) {
        self.state = s;
        self.rng.set_word_pos(s.word_pos);
    }

    fn uniform(&mut self) -> Real {
        self.rng.random::<Real>()
    }

    fn draw_diameter(&mut self) -> Real {
        let d = self.config.diameter;
        let s = self.config.diameter_log_sd;
        if s == 0.0 {
            return d;
        }
        // Box-Muller: one standard normal from two uniforms in (0, 1].
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
        d * (s * z).exp()
    }

    fn draw_position(&mut self) -> Vector<D> {
        if let Some(p) = &self.config.position {
            return Vector::<D>::from_fn(|a, _| p[a]);
        }
        let (lo, hi) = (
            self.config.lo.clone().unwrap_or_default(),
            self.config.hi.clone().unwrap_or_default(),
        );
        let mut x = Vector::<D>::zeros();
        for a in 0..D {
            x[a] = lo[a] + (hi[a] - lo[a]) * self.uniform();
        }
        x
    }

    /// A box source's position for a bubble of `diameter` (m) that does
    /// not overlap another (`free`), in at most `PLACEMENT_TRIES` draws
    /// (then the last draw: contacts push the pair apart).
    fn place(&mut self, diameter: Real, free: &impl Fn(&Vector<D>, Real) -> bool) -> Vector<D> {
        let mut x = self.draw_position();
        for _ in 1..PLACEMENT_TRIES {
            if self.config.position.is_some() || free(&x, 0.5 * diameter) {
                break;
            }
            x = self.draw_position();
        }
        x
    }

    /// Whether the source is on at some time in [time, time + dt] (s).
    pub fn active(&self, time: Real, dt: Real) -> bool {
        let c = &self.config;
        (time + dt).min(c.end.unwrap_or(Real::INFINITY)) > time.max(c.start)
    }

    /// The bubbles born over the step from `time` to `time + dt` (s).
    /// `moles_of(diameter, position)` gives a bubble's gas at its birth
    /// site (for a source in mol/s); `free(centre, radius)` says whether a
    /// sphere there overlaps no bubble.
    pub fn births(
        &mut self,
        time: Real,
        dt: Real,
        moles_of: impl Fn(Real, &Vector<D>) -> Real,
        free: impl Fn(&Vector<D>, Real) -> bool,
    ) -> Vec<Birth<D>> {
        let c = &self.config;
        let end = c.end.unwrap_or(Real::INFINITY);
        let open = (time + dt).min(end) - time.max(c.start);
        if open <= 0.0 {
            return Vec::new();
        }
        let mut out = Vec::new();
        if let Some(rate) = c.bubbles_per_second {
            self.state.owed += rate * open;
            while self.state.owed >= 1.0 && out.len() < MAX_BIRTHS_PER_STEP {
                self.state.owed -= 1.0;
                let diameter = self.draw_diameter();
                let position = self.place(diameter, &|x: &Vector<D>, r| {
                    free(x, r)
                        && out
                            .iter()
                            .all(|b: &Birth<D>| (b.position - x).norm() > r + 0.5 * b.diameter)
                });
                out.push(Birth { position, diameter });
            }
        } else if let Some(rate) = c.moles_per_second {
            self.state.owed += rate * open;
            while out.len() < MAX_BIRTHS_PER_STEP {
                if self.state.next_diameter.is_nan() {
                    self.state.next_diameter = self.draw_diameter();
                }
                let position = self.draw_position_preview();
                let need = moles_of(self.state.next_diameter, &position);
                if need.is_nan() || need <= 0.0 || self.state.owed < need {
                    break;
                }
                self.state.owed -= need;
                let diameter = std::mem::replace(&mut self.state.next_diameter, Real::NAN);
                let position = self.place(diameter, &|x: &Vector<D>, r| {
                    free(x, r)
                        && out
                            .iter()
                            .all(|b: &Birth<D>| (b.position - x).norm() > r + 0.5 * b.diameter)
                });
                out.push(Birth { position, diameter });
            }
        }
        out
    }

    // Where a mol/s source's next bubble is judged: its centre (a box
    // source's gas per bubble varies little across the box).
    fn draw_position_preview(&self) -> Vector<D> {
        match (&self.config.position, &self.config.lo, &self.config.hi) {
            (Some(p), _, _) => Vector::<D>::from_fn(|a, _| p[a]),
            (None, Some(lo), Some(hi)) => Vector::<D>::from_fn(|a, _| 0.5 * (lo[a] + hi[a])),
            _ => Vector::<D>::zeros(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(rate: Real) -> BubbleSourceConfig {
        BubbleSourceConfig {
            position: None,
            lo: Some(vec![0.0, 0.0]),
            hi: Some(vec![0.2, 0.01]),
            bubbles_per_second: Some(rate),
            moles_per_second: None,
            diameter: 0.01,
            diameter_log_sd: 0.3,
            start: 0.5,
            end: Some(1.5),
            seed: Some(9),
        }
    }

    #[test]
    fn a_source_emits_its_rate_over_its_window_only() {
        let mut s = BubbleSource::<2>::new(boxed(200.0), 0);
        let dt = 1e-3;
        let mut n = 0;
        for k in 0..2000 {
            let births = s.births(k as Real * dt, dt, |_, _| 1.0, |_, _| true);
            for b in &births {
                assert!(b.position[0] >= 0.0 && b.position[0] <= 0.2);
            }
            if !births.is_empty() {
                let t = k as Real * dt;
                assert!((0.5 - dt..=1.5).contains(&t), "born at {t}");
            }
            n += births.len();
        }
        assert!((n as i64 - 200).abs() <= 1, "{n} bubbles");
    }

    #[test]
    fn the_same_seed_gives_the_same_bubbles_after_a_restore() {
        let mut a = BubbleSource::<2>::new(boxed(200.0), 0);
        let _ = a.births(0.5, 0.1, |_, _| 1.0, |_, _| true);
        let saved = a.state();
        let first = a.births(0.6, 0.1, |_, _| 1.0, |_, _| true);
        let mut b = BubbleSource::<2>::new(boxed(200.0), 0);
        b.restore(saved);
        assert_eq!(first, b.births(0.6, 0.1, |_, _| 1.0, |_, _| true));
    }

    #[test]
    fn log_normal_diameters_have_the_median_given() {
        let mut s = BubbleSource::<2>::new(boxed(1e5), 0);
        let mut logs: Vec<Real> = s
            .births(0.5, 0.1, |_, _| 1.0, |_, _| true)
            .iter()
            .map(|b| b.diameter.ln())
            .collect();
        logs.sort_by(|a, b| a.total_cmp(b));
        let median = logs[logs.len() / 2].exp();
        let mean = logs.iter().sum::<Real>() / logs.len() as Real;
        let sd =
            (logs.iter().map(|l| (l - mean).powi(2)).sum::<Real>() / logs.len() as Real).sqrt();
        assert!((median / 0.01 - 1.0).abs() < 0.02, "{median}");
        assert!((sd / 0.3 - 1.0).abs() < 0.03, "{sd}");
    }
}
