//! Progress on long runs.

use std::time::Instant;

/// Progress on long runs: a bar on a terminal, otherwise a line every 10 %.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    end: f64,
    start_time: f64,
    started: Instant,
    last_draw: Instant,
    next_line: f64,
    enabled: bool,
}

impl Progress {
    /// Progress towards the end time `end` from the simulated time `now`, both s;
    /// silent unless `enabled`.
    pub fn new(enabled: bool, end: f64, now: f64) -> Self {
        use std::io::IsTerminal;
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {msg} ETA {eta}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            bar,
            end,
            start_time: now,
            started: Instant::now(),
            last_draw: Instant::now(),
            next_line: 0.1,
            enabled,
        }
    }

    /// Reports simulated time `t` (s) after `step` steps; redrawn at most every 0.25 s.
    pub fn update(&mut self, t: f64, step: u64) {
        if !self.enabled || self.last_draw.elapsed().as_secs_f64() < 0.25 {
            return;
        }
        self.last_draw = Instant::now();
        let frac =
            ((t - self.start_time) / (self.end - self.start_time).max(1e-300)).clamp(0.0, 1.0);
        let wall = self.started.elapsed().as_secs_f64();
        let msg = format!(
            "t = {t:.4} / {:.4} s, step {step}, {:.0} steps/s",
            self.end,
            step as f64 / wall.max(1e-9)
        );
        match &self.bar {
            Some(b) => {
                b.set_position((frac * 1000.0) as u64);
                b.set_message(msg);
            }
            None => {
                if frac >= self.next_line {
                    let eta = if frac > 0.0 {
                        wall * (1.0 - frac) / frac
                    } else {
                        0.0
                    };
                    eprintln!("[{:3.0} %] {msg}, ETA {eta:.0} s", frac * 100.0);
                    self.next_line = (frac * 10.0).floor() / 10.0 + 0.1;
                }
            }
        }
    }

    /// Clears the bar at the end of the run.
    pub fn finish(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
