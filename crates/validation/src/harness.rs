//! The case list, the ladder runner and the report.

use crate::report::{self, Row};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A validation case: runs its own ladder and returns one row per
/// (resolution, metric).
pub struct Case {
    /// Name in the report and on the command line.
    pub name: &'static str,
    /// The order of convergence the case claims for its first metric, checked
    /// as a row of its own; `None` where it claims none.
    pub order: Option<Order>,
    /// Only in the full ladder (3D fluid cases, the finest dam break).
    pub full_only: bool,
    /// Runs the ladder (the short one when `quick`) and returns its rows.
    pub run: fn(quick: bool) -> Vec<Row>,
}

/// A claimed order of convergence: the case's first metric falls as
/// dx^`expected`, and the observed order (the least-squares slope of log
/// error against log dx over its `rungs` coarsest rungs, all when 0) must
/// reach `expected - margin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Order {
    /// p of error ~ dx^p.
    pub expected: f64,
    /// How far below p the observed order may fall.
    pub margin: f64,
    /// The coarsest rungs the slope is fitted over (0 or 1: all): where a
    /// finer rung reaches a floor the claim does not cover.
    pub rungs: usize,
}

impl Order {
    /// p over every rung, within `margin`.
    pub const fn of(expected: f64, margin: f64) -> Option<Self> {
        Self::over_coarsest(expected, margin, 0)
    }

    /// p over the `rungs` coarsest rungs, within `margin`.
    pub const fn over_coarsest(expected: f64, margin: f64, rungs: usize) -> Option<Self> {
        Some(Self {
            expected,
            margin,
            rungs,
        })
    }
}

/// A claiming case's observed order.
#[derive(Clone, Debug, PartialEq)]
pub struct ObservedOrder {
    /// The case's name.
    pub case: String,
    /// The metric the slope is of (the case's first).
    pub metric: String,
    /// What the case claims.
    pub claim: Order,
    /// The least-squares slope; `None` when fewer than two of the fitted rungs have a positive,
    /// finite error.
    pub observed: Option<f64>,
    /// The finest fitted rung's dx, m.
    pub finest: f64,
}

/// Each claiming case's observed order of its first metric; cases whose
/// ladder ran a single rung (a quick ladder) are left out.
pub fn orders(cases: &[&Case], rows: &[Row]) -> Vec<ObservedOrder> {
    let mut out = Vec::new();
    for c in cases {
        let Some(order) = c.order else { continue };
        let Some(first) = rows.iter().find(|r| r.case == c.name) else {
            continue;
        };
        let mut pts: Vec<&Row> = rows
            .iter()
            .filter(|r| r.case == c.name && r.metric == first.metric)
            .collect();
        pts.sort_by(|a, b| b.dx.total_cmp(&a.dx));
        pts.dedup_by(|a, b| a.dx == b.dx);
        if pts.len() < 2 {
            continue;
        }
        if order.rungs >= 2 {
            pts.truncate(order.rungs);
        }
        let dx: Vec<f64> = pts.iter().map(|r| r.dx).collect();
        let e: Vec<f64> = pts.iter().map(|r| r.error).collect();
        let finest = dx.iter().copied().fold(f64::INFINITY, f64::min);
        out.push(ObservedOrder {
            case: c.name.to_owned(),
            metric: first.metric.clone(),
            claim: order,
            observed: report::observed_order(&dx, &e),
            finest,
        });
    }
    out
}

/// The row that checks a case's claimed order, at the finest fitted rung.
fn order_row(o: &ObservedOrder) -> Row {
    let claim = &o.claim;
    let over = if claim.rungs >= 2 {
        format!("the {} coarsest rungs", claim.rungs)
    } else {
        "every rung".to_owned()
    };
    let metric = format!(
        "{p} - observed order of `{m}` (least squares over {over}), floored at 0",
        p = claim.expected,
        m = o.metric
    );
    match o.observed {
        Some(observed) => row(
            &o.case,
            o.finest,
            0,
            0,
            0.0,
            &metric,
            (claim.expected - observed).max(0.0),
            claim.margin,
            format!("observed order {observed:.3}, claimed {}", claim.expected),
        ),
        None => failed(
            &o.case,
            o.finest,
            &metric,
            claim.margin,
            "fewer than two rungs with a positive, finite error".into(),
        ),
    }
}

/// Each claimed order's row, placed after its case's last row.
fn insert_order_rows(rows: &mut Vec<Row>, orders: &[ObservedOrder]) {
    for o in orders {
        let at = rows
            .iter()
            .rposition(|r| r.case == o.case)
            .map_or(rows.len(), |i| i + 1);
        rows.insert(at, order_row(o));
    }
}

/// How the ladder shares the machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Workers {
    /// Cases run at the same time.
    pub jobs: usize,
    /// Threads of each case's own pool.
    pub threads_per_job: usize,
}

impl Workers {
    /// One case per core, one thread each, but never more jobs than cases
    /// (a lone case gets every core). The ladder's cases are small (mostly
    /// 700-8,000 particles), where a second thread gains 1.46x at best: two
    /// single-threaded cases side by side finish the ladder sooner, and a
    /// case that runs on its pool's own thread never waits to be woken
    /// between parallel loops (docs/performance.md, "The validation ladder").
    pub fn for_cases(cases: usize) -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let jobs = cores.min(cases).max(1);
        Self {
            jobs,
            threads_per_job: (cores / jobs).max(1),
        }
    }
}

/// Runs the selected cases, prints the table and writes the report; returns
/// whether every row passed. Cases run `workers.jobs` at a time, each inside
/// its own thread pool; the report keeps the list's order.
pub fn run_cases(
    selected: &[&Case],
    quick: bool,
    out_dir: &Path,
    workers: Workers,
) -> std::io::Result<bool> {
    let todo: Vec<&Case> = selected
        .iter()
        .copied()
        .filter(|c| !(quick && c.full_only))
        .collect();
    let label = if quick { "quick" } else { "full" };
    eprintln!(
        "running {} cases ({label}), {} at a time on {} thread(s) each",
        todo.len(),
        workers.jobs,
        workers.threads_per_job
    );
    // The pools first: a machine that cannot start them runs nothing.
    let pools = (0..workers.jobs.max(1))
        .map(|_| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(workers.threads_per_job)
                .stack_size(CASE_STACK)
                .build()
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| std::io::Error::other(format!("cannot start a thread pool: {e}")))?;
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<Option<Vec<Row>>>> = Mutex::new(vec![None; todo.len()]);
    std::thread::scope(|s| {
        for pool in &pools {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = todo.get(i) else { break };
                    // A case that panics becomes a failed row naming it; the rest still run.
                    let got = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        pool.install(|| (case.run)(quick))
                    }))
                    .unwrap_or_else(|payload| vec![panicked(case.name, payload.as_ref())]);
                    print_case(case.name, label, &got);
                    done.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(got);
                }
            });
        }
    });
    let mut rows: Vec<Row> = Vec::new();
    for (case, got) in todo
        .iter()
        .zip(done.into_inner().unwrap_or_else(|p| p.into_inner()))
    {
        rows.extend(got.unwrap_or_else(|| {
            vec![failed(
                case.name,
                0.0,
                "case ran to the end",
                0.0,
                "the case left no result".into(),
            )]
        }));
    }
    let orders = orders(selected, &rows);
    insert_order_rows(&mut rows, &orders);
    println!("{}", report::format_table(&rows));
    let observed: Vec<(String, f64)> = orders
        .iter()
        .filter_map(|o| o.observed.map(|v| (o.case.clone(), v)))
        .collect();
    for (case, o) in &observed {
        println!("observed order of convergence, {case}: {o:.2}");
    }
    report::write_csv(&out_dir.join("report.csv"), &rows, &observed)?;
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

/// Stack of each case's threads: the main thread's usual 8 MiB, not a
/// spawned thread's 2 MiB.
const CASE_STACK: usize = 8 << 20;

/// The failed row of a case that panicked, with the panic's message.
fn panicked(name: &str, payload: &(dyn std::any::Any + Send)) -> Row {
    let message = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into());
    failed(
        name,
        0.0,
        "case ran to the end",
        0.0,
        format!("the case panicked: {message}"),
    )
}

/// Prints one finished case's rows as a block, so that cases running side by
/// side do not interleave.
fn print_case(name: &str, label: &str, rows: &[Row]) {
    use std::fmt::Write as _;
    let mut block = format!("== {name} ({label})\n");
    for r in rows {
        let _ = writeln!(
            block,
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
    eprint!("{block}");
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

#[cfg(test)]
mod tests {
    use super::*;

    fn slow_pass(_quick: bool) -> Vec<Row> {
        std::thread::sleep(std::time::Duration::from_millis(50));
        vec![row("slow", 1.0, 1, 1, 0.0, "m", 0.5, 1.0, String::new())]
    }
    fn fast_pass(_quick: bool) -> Vec<Row> {
        vec![row("fast", 1.0, 1, 1, 0.0, "m", 0.1, 1.0, String::new())]
    }
    fn panics(_quick: bool) -> Vec<Row> {
        panic!("deliberate panic of a test case")
    }

    fn case(name: &'static str, run: fn(bool) -> Vec<Row>) -> Case {
        Case {
            name,
            order: None,
            full_only: false,
            run,
        }
    }

    fn out_dir(tag: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("harness_test_{}_{tag}", std::process::id()))
    }

    #[test]
    fn side_by_side_cases_report_in_list_order() {
        let cases = [case("slow", slow_pass), case("fast", fast_pass)];
        let sel: Vec<&Case> = cases.iter().collect();
        let dir = out_dir("order");
        let two = Workers {
            jobs: 2,
            threads_per_job: 1,
        };
        assert!(run_cases(&sel, true, &dir, two).unwrap());
        let csv = std::fs::read_to_string(dir.join("report.csv")).unwrap();
        let slow_at = csv.find("\nslow,").expect("slow row");
        let fast_at = csv.find("\nfast,").expect("fast row");
        assert!(
            slow_at < fast_at,
            "the report keeps the list's order:\n{csv}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_panicking_case_fails_by_name_and_the_rest_still_run() {
        let cases = [case("boom", panics), case("fast", fast_pass)];
        let sel: Vec<&Case> = cases.iter().collect();
        let dir = out_dir("panic");
        let one = Workers {
            jobs: 1,
            threads_per_job: 1,
        };
        assert!(!run_cases(&sel, true, &dir, one).unwrap());
        let csv = std::fs::read_to_string(dir.join("report.csv")).unwrap();
        assert!(
            csv.contains("\nboom,")
                && csv.contains("the case panicked: deliberate panic of a test case"),
            "{csv}"
        );
        assert!(csv.contains("\nfast,"), "{csv}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A case "c" of two or three rungs of metric "m" (coarsest first) and a
    /// second metric the order must not read.
    fn ladder(errors: &[f64]) -> Vec<Row> {
        let mut rows: Vec<Row> = errors
            .iter()
            .enumerate()
            .map(|(i, &e)| {
                row(
                    "c",
                    0.02 / 2f64.powi(i as i32),
                    1,
                    1,
                    0.0,
                    "m",
                    e,
                    1.0,
                    String::new(),
                )
            })
            .collect();
        rows.push(row("c", 0.01, 1, 1, 0.0, "other", 1.0, 2.0, String::new()));
        rows
    }

    fn order_rows(order: Option<Order>, errors: &[f64]) -> Vec<Row> {
        let c = Case {
            name: "c",
            order,
            full_only: false,
            run: fast_pass,
        };
        let mut rows = ladder(errors);
        let found = orders(&[&c], &rows);
        insert_order_rows(&mut rows, &found);
        rows.into_iter()
            .filter(|r| r.metric.contains("observed order"))
            .collect()
    }

    #[test]
    fn a_claimed_order_is_a_row_that_can_fail() {
        // Second order observed: passes a claim of 2 within 0.5.
        let got = order_rows(Order::of(2.0, 0.5), &[4e-2, 1e-2, 2.5e-3]);
        assert_eq!(got.len(), 1);
        assert!(got[0].passed && got[0].error < 1e-12, "{:?}", got[0]);
        // First order observed: fails it.
        let got = order_rows(Order::of(2.0, 0.5), &[4e-2, 2e-2, 1e-2]);
        assert!(
            !got[0].passed && (got[0].error - 1.0).abs() < 1e-12,
            "{:?}",
            got[0]
        );
        // A floor on the finest rung: the two coarsest keep the claim.
        let two = Order::over_coarsest(2.0, 0.5, 2);
        assert!(order_rows(two, &[4e-2, 1e-2, 1e-2])[0].passed);
        assert!(!order_rows(Order::of(2.0, 0.5), &[4e-2, 1e-2, 1e-2])[0].passed);
        // A zero error leaves one usable rung: a failed row, not a pass.
        let got = order_rows(Order::of(1.0, 0.3), &[4e-2, 0.0]);
        assert!(!got[0].passed && got[0].error.is_infinite(), "{:?}", got[0]);
        // One rung (a quick ladder) or no claim: no row.
        assert!(order_rows(Order::of(1.0, 0.3), &[4e-2]).is_empty());
        assert!(order_rows(None, &[4e-2, 1e-2]).is_empty());
    }

    #[test]
    fn workers_never_outnumber_cases() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(
            Workers::for_cases(1),
            Workers {
                jobs: 1,
                threads_per_job: cores
            }
        );
        assert_eq!(Workers::for_cases(1000).jobs, cores);
        assert_eq!(Workers::for_cases(0).jobs, 1);
    }
}
