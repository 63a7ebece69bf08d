//! The case list, the ladder runner and the report.

use crate::report::{self, Row};
use std::path::Path;

/// A validation case: runs its own ladder and returns one row per
/// (resolution, metric).
pub struct Case {
    /// Name in the report and on the command line.
    pub name: &'static str,
    /// Report the observed order of convergence over the ladder (cases with an analytic solution).
    pub order: bool,
    /// Only in the full ladder (3D fluid cases, the finest dam break).
    pub full_only: bool,
    /// Runs the ladder (the short one when `quick`) and returns its rows.
    pub run: fn(quick: bool) -> Vec<Row>,
}

/// Orders per (case, metric) from rows marked for it.
pub fn orders(cases: &[&Case], rows: &[Row]) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for c in cases.iter().filter(|c| c.order) {
        let mut metrics: Vec<&str> = rows
            .iter()
            .filter(|r| r.case == c.name)
            .map(|r| r.metric.as_str())
            .collect();
        metrics.dedup();
        if let Some(m) = metrics.first() {
            let pts: Vec<&Row> = rows
                .iter()
                .filter(|r| r.case == c.name && r.metric == *m)
                .collect();
            let dx: Vec<f64> = pts.iter().map(|r| r.dx).collect();
            let e: Vec<f64> = pts.iter().map(|r| r.error).collect();
            if let Some(o) = report::observed_order(&dx, &e) {
                out.push((c.name.to_owned(), o));
            }
        }
    }
    out
}

/// Runs the selected cases, prints the table and writes the report; returns
/// whether every row passed.
pub fn run_cases(selected: &[&Case], quick: bool, out_dir: &Path) -> std::io::Result<bool> {
    let mut rows: Vec<Row> = Vec::new();
    for case in selected {
        if quick && case.full_only {
            continue;
        }
        eprintln!(
            "== {} ({})",
            case.name,
            if quick { "quick" } else { "full" }
        );
        let got = (case.run)(quick);
        for r in &got {
            eprintln!(
                "   {:<12} {:>8} particles {:>7} steps {:>8.2} s  {} = {:.4e} (tol {:.3e}) {}",
                r.resolution,
                r.particles,
                r.steps,
                r.wall_s,
                r.metric,
                r.error,
                r.tolerance,
                if r.passed { "PASS" } else { "FAIL" }
            );
        }
        rows.extend(got);
    }
    let orders = orders(selected, &rows);
    println!("{}", report::format_table(&rows));
    for (case, o) in &orders {
        println!("observed order of convergence, {case}: {o:.2}");
    }
    report::write_csv(&out_dir.join("report.csv"), &rows, &orders)?;
    // The plot shows each case's primary (first) metric, so one line is one measure.
    let primary: Vec<Row> = rows
        .iter()
        .filter(|r| {
            rows.iter()
                .find(|q| q.case == r.case)
                .is_some_and(|first| first.metric == r.metric)
        })
        .cloned()
        .collect();
    report::write_error_vs_runtime_svg(&out_dir.join("error_vs_runtime.svg"), &primary)?;
    let passed = rows.iter().filter(|r| r.passed).count();
    let failed = rows.len() - passed;
    println!("validation: {passed} passed, {failed} failed");
    println!("report: {}", out_dir.join("report.csv").display());
    Ok(failed == 0 && !rows.is_empty())
}

/// Builds a row; `passed` is error <= tolerance (and finite).
#[allow(clippy::too_many_arguments)]
pub fn row(
    case: &str,
    dx: f64,
    particles: usize,
    steps: u64,
    wall_s: f64,
    metric: &str,
    error: f64,
    tolerance: f64,
    note: String,
) -> Row {
    Row {
        case: case.to_owned(),
        resolution: format!("dx={dx:.4e}"),
        dx,
        particles,
        steps,
        wall_s,
        error,
        metric: metric.to_owned(),
        tolerance,
        passed: error.is_finite() && error <= tolerance,
        note,
    }
}

/// A row for a run that failed outright.
pub fn failed(case: &str, dx: f64, metric: &str, tolerance: f64, why: String) -> Row {
    row(case, dx, 0, 0, 0.0, metric, f64::INFINITY, tolerance, why)
}
