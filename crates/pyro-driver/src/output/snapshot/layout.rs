//! Where everything goes in a snapshot picture: the plot's rectangle at
//! the domain's aspect ratio, the title, the axis ticks and the colour bar,
//! in pixels, computed before anything is drawn.

use super::font::{GLYPH_ROWS, text_width};
use super::{MAX_DIM, N_TICKS, Snapshot};

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    pub(super) x: i64,
    pub(super) y: i64,
    pub(super) w: i64,
    pub(super) h: i64,
}

/// Pixel geometry of the whole image; computed before drawing so tests can
/// check the promised dimensions.
#[derive(Debug)]
pub(super) struct Layout {
    pub(super) scale: i64,
    pub(super) img_w: i64,
    pub(super) img_h: i64,
    pub(super) plot: Rect,
    pub(super) bar: Rect,
    pub(super) title_pos: (i64, i64),
    pub(super) label_pos: (i64, i64),
    /// Pixel row and text of each colour bar tick.
    pub(super) ticks: Vec<(i64, String)>,
    pub(super) tick_x: i64,
}

/// Plot area size in px: height from the box aspect ratio, capped at
/// `MAX_DIM` by shrinking the width.
fn plot_size(width_px: u32, lo: [f64; 2], hi: [f64; 2]) -> (i64, i64) {
    let aspect = (hi[1] - lo[1]) / (hi[0] - lo[0]);
    let w = f64::from(width_px);
    let h = w * aspect;
    if h > MAX_DIM as f64 {
        let w = (MAX_DIM as f64 / aspect).round().clamp(1.0, w);
        (w as i64, MAX_DIM)
    } else {
        (i64::from(width_px), h.round().max(1.0) as i64)
    }
}

pub(super) fn layout(s: &Snapshot, vmin: f64, vmax: f64, degenerate: bool) -> Layout {
    let scale = if s.width_px >= 600 { 2 } else { 1 };
    let pad = 8 * scale;
    let line = (GLYPH_ROWS + 2) as i64 * scale; // two rows of descender
    let fr = scale; // frame thickness
    let (pw, ph) = plot_size(s.width_px, s.lo, s.hi);

    let title_y = pad;
    let label_y = title_y + line + pad / 2;
    let plot = Rect {
        x: pad + fr,
        y: label_y + line + pad / 2 + fr,
        w: pw,
        h: ph,
    };
    // Enough height for five tick labels even when the plot is very flat.
    let bar_h = ph.max(12 * GLYPH_ROWS as i64 * scale);
    let bar = Rect {
        x: plot.x + pw + fr + 14 * scale + fr,
        y: plot.y,
        w: 16 * scale,
        h: bar_h,
    };
    // Tick mark is 4 px long; the gap after it stops it reading as a minus sign.
    let tick_x = bar.x + bar.w + fr + 8 * scale;

    let ticks: Vec<(i64, String)> = if degenerate {
        // All ticks would read the same number; show it once in the middle.
        let v = 0.5 * (vmin + vmax);
        let step = if v == 0.0 { 1.0 } else { v.abs() * 1e-3 };
        let label = format_ticks(&[v], step).pop().unwrap_or_default();
        vec![(bar.y + (bar.h - 1) / 2, label)]
    } else {
        let step = (vmax - vmin) / (N_TICKS - 1) as f64;
        let vals: Vec<f64> = (0..N_TICKS)
            .map(|k| {
                let v = if k == N_TICKS - 1 {
                    vmax
                } else {
                    vmin + step * k as f64
                };
                // Rounding noise near zero would otherwise print as "-0.00".
                if v.abs() < step * 1e-9 { 0.0 } else { v }
            })
            .collect();
        let labels = format_ticks(&vals, step);
        labels
            .into_iter()
            .enumerate()
            .map(|(k, l)| {
                let t = k as f64 / (N_TICKS - 1) as f64;
                (bar.y + ((1.0 - t) * (bar.h - 1) as f64).round() as i64, l)
            })
            .collect()
    };
    let tick_w = ticks
        .iter()
        .map(|(_, l)| text_width(l, scale))
        .max()
        .unwrap_or(0);
    let title_w = text_width(s.title, scale);
    let img_w = (tick_x + tick_w)
        .max(bar.x + text_width(s.label, scale))
        .max(pad + title_w)
        + pad;
    let img_h = plot.y + ph.max(bar_h) + fr + pad;
    // Centre over the plot, but keep a long title fully inside the image.
    let title_x = (plot.x + pw / 2 - title_w / 2).clamp(pad, (img_w - pad - title_w).max(pad));
    Layout {
        scale,
        img_w,
        img_h,
        plot,
        bar,
        title_pos: (title_x, title_y),
        label_pos: (bar.x, label_y),
        ticks,
        tick_x,
    }
}

/// Compact tick labels: fixed-point for ordinary magnitudes, exponent form for
/// very small/large ones, with the fewest digits that keep every label within
/// 5 % of a tick step of its true value.
pub(super) fn format_ticks(vals: &[f64], step: f64) -> Vec<String> {
    let mag = vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = 0.05 * step.abs();
    let exp_form = mag != 0.0 && !(1e-2..1e5).contains(&mag);
    let fmt = |v: f64, p: usize| -> String {
        let v = v + 0.0; // turn -0.0 into 0.0
        match (exp_form, v == 0.0) {
            (true, true) => "0".to_string(),
            (true, false) => format!("{v:.p$e}"),
            (false, _) => format!("{v:.p$}"),
        }
    };
    let max_p = if exp_form { 4 } else { 6 };
    let mut labels = Vec::new();
    for p in 0..=max_p {
        labels = vals.iter().map(|&v| fmt(v, p)).collect();
        let accurate = vals
            .iter()
            .zip(&labels)
            .all(|(&v, l)| l.parse::<f64>().is_ok_and(|x| (x - v).abs() <= tol));
        if accurate {
            break;
        }
    }
    labels
}
