//! `pyro`: run, check and resume scenes; `pyro validate` runs the validation
//! harness (`pyro-validate`, built by the validation crate); `pyro bench`
//! measures throughput; `pyro profile` times the phases of a step.

use clap::{Parser, Subcommand};
use pyro_driver::run::{self, RunOptions};
use pyro_driver::scene::LoadedScene;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "pyro",
    version,
    about = "SPH simulator of pyrometallurgical baths"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene; outputs go to --out (default out/<scene name>).
    Run {
        scene: PathBuf,
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Stop after this many steps (a quick look; the outputs and the
        /// checkpoint are written as at the end).
        #[arg(long)]
        max_steps: Option<u64>,
        /// The most particles the scene may make, in place of its
        /// `particles.max_particles` (for h = 1.3 dx; less at a larger h).
        #[arg(long)]
        max_particles: Option<f64>,
    },
    /// Validate a scene file without running it.
    Check {
        scene: PathBuf,
        /// As for `run`.
        #[arg(long)]
        max_particles: Option<f64>,
    },
    /// Continue a run from DIR/checkpoint.bin, writing into DIR.
    Resume {
        dir: PathBuf,
        /// Run to this simulated time, s, instead of the scene's end.
        #[arg(long)]
        end: Option<f64>,
        #[arg(long)]
        quiet: bool,
    },
    /// Run the validation cases (see `pyro validate --help`).
    #[command(disable_help_flag = true)]
    Validate {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Throughput benchmark (particle-steps per second, bytes per particle).
    Bench {
        /// Smaller sizes only (a quick look, not the report).
        #[arg(long)]
        quick: bool,
        /// Steps per measurement.
        #[arg(long, default_value_t = 40)]
        steps: u64,
    },
    /// Where a step's time goes: the wall time of each phase of the fluid's
    /// step, ms, on a scene (or on the benchmark dam break).
    Profile {
        /// The scene; the benchmark dam break when absent.
        scene: Option<PathBuf>,
        /// Untimed steps first (a developed flow).
        #[arg(long, default_value_t = 0)]
        warm: u64,
        /// Timed steps.
        #[arg(long, default_value_t = 20)]
        steps: u64,
        /// The benchmark dam break's size (without a scene).
        #[arg(long, default_value_t = 50_000)]
        particles: usize,
        /// The benchmark dam break's dimension (without a scene).
        #[arg(long, default_value_t = 2)]
        dim: usize,
    },
    /// One benchmark measurement in this process (used by `pyro bench`).
    #[command(hide = true)]
    BenchCase {
        #[arg(long)]
        dim: usize,
        #[arg(long)]
        particles: usize,
        #[arg(long)]
        threads: usize,
        #[arg(long)]
        steps: u64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // The whole command runs on a worker of the pool, so each parallel loop
    // starts from inside it instead of waking the pool from outside and
    // putting the main thread to sleep (docs/performance.md, "Parallel loops").
    // The main thread's usual 8 MiB of stack on the workers too.
    match rayon::ThreadPoolBuilder::new().stack_size(8 << 20).build() {
        Ok(pool) => pool.install(|| command(cli)),
        Err(_) => command(cli),
    }
}

fn command(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Run {
            scene,
            out,
            quiet,
            max_steps,
            max_particles,
        } => {
            let loaded = match LoadedScene::from_file_limited(&scene, max_particles) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let out = out.unwrap_or_else(|| run::default_out(&loaded));
            let opts = RunOptions {
                out: out.clone(),
                progress: !quiet,
                max_steps,
            };
            report(run::run_scene(&loaded, &opts), &out)
        }
        Command::Check {
            scene,
            max_particles,
        } => match LoadedScene::from_file_limited(&scene, max_particles)
            .and_then(|l| pyro_driver::assemble::summary(&l).map(|s| (l, s)))
        {
            Ok((l, summary)) => {
                println!(
                    "{}: ok ({}D scene `{}`: {summary})",
                    scene.display(),
                    l.scene.dimension,
                    l.scene.name
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Resume { dir, end, quiet } => report(run::resume(&dir, !quiet, end), &dir),
        Command::Validate { args } => validate(args),
        Command::Bench { steps: 0, .. } => {
            eprintln!("error: --steps must be at least 1");
            ExitCode::from(2)
        }
        Command::Bench { quick, steps } => print_table(pyro_driver::bench::run_all(quick, steps)),
        Command::Profile { steps: 0, .. } => {
            eprintln!("error: --steps must be at least 1");
            ExitCode::from(2)
        }
        Command::Profile {
            scene,
            warm,
            steps,
            particles,
            dim,
        } => print_table(pyro_driver::bench::phases(
            scene.as_deref(),
            (dim, particles),
            warm,
            steps,
        )),
        Command::BenchCase {
            dim,
            particles,
            threads,
            steps,
        } => match pyro_driver::bench::measure(dim, particles, threads, steps) {
            Ok(m) => {
                println!("{}", serde_json::to_string(&m).unwrap_or_default());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
    }
}

/// Prints a benchmark's table, or its error (exit code 1).
fn print_table(result: Result<String, String>) -> ExitCode {
    match result {
        Ok(table) => {
            println!("{table}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn report(result: Result<run::RunSummary, run::RunError>, out: &std::path::Path) -> ExitCode {
    match result {
        Ok(s) => {
            println!(
                "done: {} particles, {} steps to t = {:.4} s in {:.1} s wall; outputs in {}",
                s.particles,
                s.steps,
                s.end_time,
                s.wall_seconds,
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// Runs `pyro-validate` from beside this executable (validation sits above
/// the driver, so it is an external subcommand, like cargo's).
fn validate(args: Vec<String>) -> ExitCode {
    let exe = std::env::current_exe().ok();
    let sibling = exe
        .as_ref()
        .and_then(|e| e.parent())
        .map(|d| d.join("pyro-validate"));
    let Some(path) = sibling.filter(|p| p.exists()) else {
        eprintln!(
            "error: `pyro validate` needs the `pyro-validate` binary beside `pyro`; build it with \
             `cargo build --release -p validation` (or run `cargo run --release -p validation --bin pyro-validate -- ...`)"
        );
        return ExitCode::from(2);
    };
    match std::process::Command::new(&path).args(args).status() {
        Ok(s) => ExitCode::from(s.code().unwrap_or(1).clamp(0, 255) as u8),
        Err(e) => {
            eprintln!("error: cannot start {}: {e}", path.display());
            ExitCode::from(2)
        }
    }
}
