//! `pyro validate [CASE ...] [--quick] [--jobs N] [--out DIR] [--list]`: runs
//! validation cases, prints the table, writes DIR/report.csv and
//! DIR/error_vs_runtime.svg (DIR defaults to validation-report), exits 1 when
//! any case misses its tolerance. Cases run N at a time (default: one per core,
//! one thread each), each sharing the cores evenly.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut quick = false;
    let mut out = PathBuf::from("validation-report");
    let mut names: Vec<String> = Vec::new();
    let mut jobs: Option<usize> = None;
    let mut args = std::env::args().skip(1);
    let cases = validation::cases::all();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => {
                    eprintln!("error: --out needs a folder");
                    return ExitCode::from(2);
                }
            },
            "--jobs" => match args.next().and_then(|n| n.parse::<usize>().ok()) {
                Some(n) if n >= 1 => jobs = Some(n),
                _ => {
                    eprintln!("error: --jobs needs a whole number of at least 1");
                    return ExitCode::from(2);
                }
            },
            "--list" => {
                for c in &cases {
                    println!(
                        "{}{}",
                        c.name,
                        if c.full_only {
                            " (full ladder only)"
                        } else {
                            ""
                        }
                    );
                }
                return ExitCode::SUCCESS;
            }
            "-h" | "--help" => {
                println!(
                    "usage: pyro validate [CASE ...] [--quick] [--jobs N] [--out DIR] [--list]"
                );
                return ExitCode::SUCCESS;
            }
            s if s.starts_with('-') => {
                eprintln!("error: unknown option {s}");
                return ExitCode::from(2);
            }
            s => names.push(s.to_owned()),
        }
    }
    if let Some(bad) = names
        .iter()
        .find(|n| !cases.iter().any(|c| c.name == n.as_str()))
    {
        let known: Vec<&str> = cases.iter().map(|c| c.name).collect();
        eprintln!("error: unknown case `{bad}`; known: {}", known.join(", "));
        return ExitCode::from(2);
    }
    let selected: Vec<&validation::Case> = cases
        .iter()
        .filter(|c| names.is_empty() || names.iter().any(|n| n == c.name))
        .collect();
    let workers = match jobs {
        None => validation::Workers::for_cases(
            selected.iter().filter(|c| !(quick && c.full_only)).count(),
        ),
        Some(n) => {
            let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
            validation::Workers {
                jobs: n,
                threads_per_job: (cores / n).max(1),
            }
        }
    };
    match validation::run_cases(&selected, quick, &out, workers) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: cannot write the report in {}: {e}", out.display());
            ExitCode::from(2)
        }
    }
}
