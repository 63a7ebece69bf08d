//! Validation report output: result rows, CSV report, observed convergence
//! order and a work-precision (error vs wall time) SVG plot.
//!
//! Std-only on purpose: the harness should not pull plotting or CSV crates
//! just to emit a handful of rows and one chart.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// One validation run: one case at one resolution.
#[derive(Clone, Debug)]
pub struct Row {
    /// Case identifier, e.g. "poiseuille_2d".
    pub case: String,
    /// Human-readable resolution label, e.g. "dx=0.0250".
    pub resolution: String,
    /// Particle spacing in metres (the abscissa of the convergence order).
    pub dx: f64,
    /// Number of particles in the run.
    pub particles: usize,
    /// Number of time steps taken.
    pub steps: u64,
    /// Wall-clock seconds of the run.
    pub wall_s: f64,
    /// The measured error (see `metric`).
    pub error: f64,
    /// What `error` measures, e.g. "L2 rel velocity error".
    pub metric: String,
    /// The run passes if `error <= tolerance`.
    pub tolerance: f64,
    /// Whether the run passed.
    pub passed: bool,
    /// Free text; may contain commas or quotes (it is CSV-escaped).
    pub note: String,
}

/// Creates the parent directory of `path` if it has one.
fn ensure_parent(path: &Path) -> io::Result<()> {
    if let Some(p) = path.parent()
        && !p.as_os_str().is_empty()
    {
        std::fs::create_dir_all(p)?;
    }
    Ok(())
}

/// RFC-4180 field quoting: wrap in quotes and double inner quotes only when
/// the field would otherwise break the record structure.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes `case,resolution,dx,particles,steps,wall_s,error,metric,tolerance,passed,order,note` (order =
/// the case's observed order, same value on each of its rows, empty when not available; get it from the
/// `orders` slice of (case, order)). RFC-4180 quoting for fields with comma/quote/newline. Creates parent dirs.
pub fn write_csv(path: &Path, rows: &[Row], orders: &[(String, f64)]) -> io::Result<()> {
    ensure_parent(path)?;
    let mut out = String::from(
        "case,resolution,dx,particles,steps,wall_s,error,metric,tolerance,passed,order,note\n",
    );
    for r in rows {
        // A non-finite order carries no information, so it is left empty like a missing one.
        let order = orders
            .iter()
            .find(|(c, o)| *c == r.case && o.is_finite())
            .map(|(_, o)| o.to_string())
            .unwrap_or_default();
        // `{}` on f64 prints the shortest string that round-trips, so no precision is lost.
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_field(&r.case),
            csv_field(&r.resolution),
            r.dx,
            r.particles,
            r.steps,
            r.wall_s,
            r.error,
            csv_field(&r.metric),
            r.tolerance,
            r.passed,
            order,
            csv_field(&r.note),
        );
    }
    std::fs::write(path, out)
}

/// Least-squares slope of ln(error) against ln(dx) over the points with error > 0 and dx > 0; None with < 2 such points or zero spread in dx.
pub fn observed_order(dx: &[f64], error: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = dx
        .iter()
        .zip(error)
        .filter(|&(&h, &e)| h > 0.0 && e > 0.0 && h.is_finite() && e.is_finite())
        .map(|(&h, &e)| (h.ln(), e.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    // Test spread on the raw values: a mean of identical values can round,
    // which would make sxx a tiny nonzero number and the slope garbage.
    let first = pts[0].0;
    if pts.iter().all(|p| p.0 == first) {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    Some(sxy / sxx)
}

/// Escapes the five XML special characters.
fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            _ => o.push(c),
        }
    }
    o
}

/// Integer decade range [lo, hi] covering `vals` (log10 values), at least one decade wide.
fn decade_range(vals: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals {
        mn = mn.min(v);
        mx = mx.max(v);
    }
    if !mn.is_finite() {
        // No plottable data: still draw a sensible empty frame.
        return (-1, 0);
    }
    let lo = mn.floor() as i32;
    let hi = (mx.ceil() as i32).max(lo + 1);
    (lo, hi)
}

/// Log-log plot: x = wall seconds, y = error; one polyline with point markers per case (rows of one case
/// in the order given), distinct colours, a legend with the case names, decade tick marks and labels
/// (10^k written as e.g. "1e-3") on both axes, axis titles "wall time (s)" and "error". Non-positive
/// values are skipped. Handles a single point (pad the ranges to at least one decade). Plain SVG 1.1,
/// text with font-family="sans-serif" (no embedded fonts needed). Escape XML special chars in names.
pub fn write_error_vs_runtime_svg(path: &Path, rows: &[Row]) -> io::Result<()> {
    const COLOURS: [&str; 10] = [
        "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf",
    ];
    let ncases = rows
        .iter()
        .map(|r| r.case.as_str())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    // Tall enough for one legend line per case.
    let (w, h) = (820.0, f64::max(480.0, 80.0 + 20.0 * ncases as f64));
    let (left, right, top, bottom) = (80.0, 260.0, 30.0, 60.0);
    let (pw, ph) = (w - left - right, h - top - bottom);

    // Group by case in first-appearance order, keeping each case's row order.
    let mut cases: Vec<(&str, Vec<(f64, f64)>)> = Vec::new();
    for r in rows {
        let idx = match cases.iter().position(|(c, _)| *c == r.case) {
            Some(i) => i,
            None => {
                cases.push((&r.case, Vec::new()));
                cases.len() - 1
            }
        };
        // Log axes cannot show non-positive (or non-finite) values.
        if r.wall_s > 0.0 && r.error > 0.0 && r.wall_s.is_finite() && r.error.is_finite() {
            cases[idx].1.push((r.wall_s.log10(), r.error.log10()));
        }
    }
    let all = || cases.iter().flat_map(|(_, p)| p.iter());
    let (xlo, xhi) = decade_range(all().map(|p| p.0));
    let (ylo, yhi) = decade_range(all().map(|p| p.1));
    let sx = |lx: f64| left + (lx - xlo as f64) / (xhi - xlo) as f64 * pw;
    let sy = |ly: f64| top + ph - (ly - ylo as f64) / (yhi - ylo) as f64 * ph;

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{w}" height="{h}" fill="white"/>"#
    );
    // Label every `step`-th decade so very wide ranges stay legible.
    let step = |lo: i32, hi: i32| ((hi - lo) as f64 / 10.0).ceil().max(1.0) as i32;
    let (xs, ys) = (step(xlo, xhi), step(ylo, yhi));
    let (yb, xr) = (top + ph, left + pw); // bottom and right edges of the plot area
    let txt = r#"font-family="sans-serif""#;
    for k in xlo..=xhi {
        let (x, yt, yl) = (sx(k as f64), yb + 6.0, yb + 20.0);
        let _ = writeln!(
            s,
            r##"<line x1="{x:.2}" y1="{top}" x2="{x:.2}" y2="{yb}" stroke="#e0e0e0"/><line x1="{x:.2}" y1="{yb}" x2="{x:.2}" y2="{yt}" stroke="black"/>"##
        );
        if (k - xlo) % xs == 0 {
            let _ = writeln!(
                s,
                r#"<text x="{x:.2}" y="{yl}" text-anchor="middle" {txt}>1e{k}</text>"#
            );
        }
    }
    for k in ylo..=yhi {
        let (y, xt, xl) = (sy(k as f64), left - 6.0, left - 9.0);
        let _ = writeln!(
            s,
            r##"<line x1="{left}" y1="{y:.2}" x2="{xr}" y2="{y:.2}" stroke="#e0e0e0"/><line x1="{xt}" y1="{y:.2}" x2="{left}" y2="{y:.2}" stroke="black"/>"##
        );
        if (k - ylo) % ys == 0 {
            let yl = y + 4.0;
            let _ = writeln!(
                s,
                r#"<text x="{xl}" y="{yl:.2}" text-anchor="end" {txt}>1e{k}</text>"#
            );
        }
    }
    let _ = writeln!(
        s,
        r#"<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    );
    let (tx, ty, bx, by) = (20.0, top + ph / 2.0, left + pw / 2.0, h - 15.0);
    let _ = writeln!(
        s,
        r#"<text x="{bx}" y="{by}" text-anchor="middle" {txt}>wall time (s)</text>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{tx}" y="{ty}" text-anchor="middle" {txt} transform="rotate(-90 {tx} {ty})">error</text>"#
    );

    for (i, (name, pts)) in cases.iter().enumerate() {
        let col = COLOURS[i % COLOURS.len()];
        // Past the palette, dash the lines so no two cases look alike.
        let dash = match i / COLOURS.len() {
            0 => "",
            1 => r#" stroke-dasharray="6,3""#,
            _ => r#" stroke-dasharray="2,2""#,
        };
        if !pts.is_empty() {
            let xy: Vec<(f64, f64)> = pts.iter().map(|p| (sx(p.0), sy(p.1))).collect();
            let coords: Vec<String> = xy.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
            let pts_attr = coords.join(" ");
            let _ = writeln!(
                s,
                r#"<polyline points="{pts_attr}" fill="none" stroke="{col}" stroke-width="1.5"{dash}/>"#
            );
            for (x, y) in xy {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{x:.2}" cy="{y:.2}" r="3.5" fill="{col}"/>"#
                );
            }
        }
        // Legend entry; cases without plottable points are still listed so none silently vanish.
        let (lx, ly) = (xr + 15.0, top + 10.0 + 20.0 * i as f64);
        let (lx2, cx, tx, ty, name) = (lx + 24.0, lx + 12.0, lx + 30.0, ly + 4.0, xml_escape(name));
        let _ = writeln!(
            s,
            r#"<line x1="{lx}" y1="{ly}" x2="{lx2}" y2="{ly}" stroke="{col}" stroke-width="1.5"{dash}/><circle cx="{cx}" cy="{ly}" r="3.5" fill="{col}"/><text x="{tx}" y="{ty}" {txt}>{name}</text>"#
        );
    }
    s.push_str("</svg>\n");
    ensure_parent(path)?;
    std::fs::write(path, s)
}

/// A fixed-width text table of the rows for the terminal (case, resolution, particles, steps, wall_s, error, tolerance, PASS/FAIL).
pub fn format_table(rows: &[Row]) -> String {
    let header = [
        "case",
        "resolution",
        "particles",
        "steps",
        "wall_s",
        "error",
        "tolerance",
        "result",
    ];
    // Text columns read best left-aligned, numbers right-aligned.
    let left_aligned = [true, true, false, false, false, false, false, true];
    let cells: Vec<[String; 8]> = rows
        .iter()
        .map(|r| {
            [
                r.case.clone(),
                r.resolution.clone(),
                r.particles.to_string(),
                r.steps.to_string(),
                format!("{:.3}", r.wall_s),
                format!("{:.3e}", r.error),
                format!("{:.3e}", r.tolerance),
                if r.passed { "PASS" } else { "FAIL" }.to_string(),
            ]
        })
        .collect();
    let mut widths = header.map(|h| h.chars().count());
    for row in &cells {
        for (w, c) in widths.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let fmt_line = |fields: &[&str]| {
        let parts: Vec<String> = fields
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let w = widths[i];
                if left_aligned[i] {
                    format!("{f:<w$}")
                } else {
                    format!("{f:>w$}")
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string() + "\n"
    };
    let mut out = fmt_line(&header);
    let total = widths.iter().sum::<usize>() + 2 * (widths.len() - 1);
    out.push_str(&"-".repeat(total));
    out.push('\n');
    for row in &cells {
        let refs: Vec<&str> = row.iter().map(String::as_str).collect();
        out.push_str(&fmt_line(&refs));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("sph_report_test_{}_{name}", std::process::id()))
    }

    fn row(case: &str, dx: f64, wall: f64, err: f64, passed: bool, note: &str) -> Row {
        Row {
            case: case.into(),
            resolution: format!("dx={dx:.4}"),
            dx,
            particles: 100,
            steps: 10,
            wall_s: wall,
            error: err,
            metric: "L2 rel velocity error".into(),
            tolerance: 0.05,
            passed,
            note: note.into(),
        }
    }

    #[test]
    fn order_recovers_slope_two() {
        let dx = [0.1, 0.05, 0.025, 0.0125];
        let e: Vec<f64> = dx.iter().map(|h| 3.0 * h * h).collect();
        let p = observed_order(&dx, &e).unwrap();
        assert!((p - 2.0).abs() < 1e-12, "{p}");
        assert_eq!(observed_order(&[0.1], &[0.3]), None);
        assert_eq!(observed_order(&[0.1, 0.1], &[0.3, 0.2]), None);
        // Non-positive points are dropped, leaving one point.
        assert_eq!(observed_order(&[0.1, 0.05], &[0.3, 0.0]), None);
    }

    #[test]
    fn csv_quotes_and_orders() {
        let dir = tmp("csv");
        let path = dir.join("nested").join("report.csv");
        let rows = [
            row("a", 0.1, 1.0, 0.01, true, "plain"),
            row("b", 0.1, 2.0, 0.2, false, "has, comma and \"quote\""),
        ];
        write_csv(&path, &rows, &[("a".into(), 1.5)]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "case,resolution,dx,particles,steps,wall_s,error,metric,tolerance,passed,order,note"
        );
        assert!(lines[1].ends_with(",true,1.5,plain"), "{}", lines[1]);
        assert!(
            lines[2].ends_with(",false,,\"has, comma and \"\"quote\"\"\""),
            "{}",
            lines[2]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn svg_has_legend_and_polylines() {
        let dir = tmp("svg");
        let path = dir.join("wp.svg");
        let rows = [
            row("poiseuille_2d", 0.1, 0.5, 0.1, true, ""),
            row("poiseuille_2d", 0.05, 4.0, 0.02, true, ""),
            row("dam<break>&", 0.1, 1.0, 0.3, true, ""),
            row("dam<break>&", 0.05, 9.0, 0.1, true, ""),
            row("dam<break>&", 0.025, 0.0, 0.1, true, ""), // skipped: wall_s = 0
        ];
        write_error_vs_runtime_svg(&path, &rows).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches(">poiseuille_2d</text>").count(), 1);
        assert_eq!(svg.matches(">dam&lt;break&gt;&amp;</text>").count(), 1);
        assert!(!svg.contains("dam<break>"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("wall time (s)") && svg.contains(">error</text>"));
        assert!(svg.contains(">1e-1</text>"));

        let single = dir.join("single.svg");
        write_error_vs_runtime_svg(&single, &rows[..1]).unwrap();
        let svg = std::fs::read_to_string(&single).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 1);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn table_has_pass_fail() {
        let t = format_table(&[
            row("a", 0.1, 1.0, 0.01, true, ""),
            row("long_case_name", 0.1, 2.0, 0.2, false, ""),
        ]);
        assert!(t.contains("PASS") && t.contains("FAIL"));
        assert!(t.lines().next().unwrap().starts_with("case"));
        assert_eq!(t.lines().count(), 4);
    }
}
