//! `pathfollow`: the command line of the pathfollow library.
//!
//! * `pathfollow path info|sample|project FILE` — inspect a path file.
//! * `pathfollow run [SCENARIO|FILE.toml] [--out DIR] [--duration S]` — the main job.
//! * `pathfollow scenario show NAME` / `pathfollow scenario schema` — scenario files.
//! * `pathfollow list` — the built-in scenarios.
//! * `pathfollow compare A B … [--push FX,FY,FZ,T0,DURATION]` — runs side by side.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` that keeps going when stdout is closed (`pathfollow run S8 | head -3`): the
/// run still writes its files, and a closed pipe is not an error of the run.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod compare_cmd;
mod output;
mod path_cmd;
mod resolve;
mod run_cmd;
mod sweep_cmd;

/// Robust spline path following for redundant mechanical systems.
#[derive(Debug, Parser)]
#[command(name = "pathfollow", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Inspect a path file (TOML with a [path] table).
    Path {
        #[command(subcommand)]
        command: PathCommand,
    },
    /// Run a scenario (default: S3) and write its results to DIR.
    Run {
        /// A built-in scenario name (see `pathfollow list`) or a scenario file.
        scenario: Option<String>,
        /// Output directory (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the simulated time (s).
        #[arg(long)]
        duration: Option<f64>,
    },
    /// Scenario files: print a built-in as a file, or the JSON Schema.
    Scenario {
        #[command(subcommand)]
        command: ScenarioCommand,
    },
    /// The built-in scenarios with a line each and the thesis figure they reproduce.
    List,
    /// Run several scenarios (or controller variants) and overlay them with a table of
    /// their measures (Figures 3.2, 3.3, 3.5 style).
    Compare {
        /// Built-in names or scenario files (at least two).
        #[arg(required = true, num_args = 2..)]
        scenarios: Vec<String>,
        /// Output directory (default: out/compare).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override every scenario's simulated time (s).
        #[arg(long)]
        duration: Option<f64>,
        /// Plot the cross-track distance on a log scale.
        #[arg(long)]
        log: bool,
        /// Push every run's tool: force FX,FY,FZ (N, world frame) from T0 for DURATION (s),
        /// e.g. 0,11.2,16.6,3.6,0.2; the table gains the push measures.
        #[arg(long, value_name = "FX,FY,FZ,T0,DURATION", value_parser = compare_cmd::parse_push, allow_hyphen_values = true)]
        push: Option<pathfollow::system::PushSettings>,
    },
    /// Monte Carlo over the scenario's plant uncertainty ranges on all cores; resumable.
    Sweep {
        /// A built-in name or a scenario file.
        scenario: String,
        /// Number of samples N.
        #[arg(long)]
        samples: usize,
        /// The sweep's seed S (sample i draws its plant with a seed made of S and i).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output directory (default: out/sweep-<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the simulated time (s).
        #[arg(long)]
        duration: Option<f64>,
        /// Success threshold on the cross-track RMS after convergence (m).
        #[arg(long, default_value_t = 0.002)]
        criterion_rms: f64,
        /// Mass and inertia factor range LO,HI (e.g. 0.7,1.3 for ±30 %).
        #[arg(long, value_parser = sweep_cmd::parse_range, allow_hyphen_values = true)]
        mass_range: Option<[f64; 2]>,
        /// Motor-constant factor range LO,HI (e.g. 0.8,1.2 for ±20 %).
        #[arg(long, value_parser = sweep_cmd::parse_range, allow_hyphen_values = true)]
        motor_range: Option<[f64; 2]>,
        /// Place every root of the transversal law at −A (1/s) instead of the scenario's
        /// gains: (s + A)³ with integral action, (s + A)² without.
        #[arg(long, value_name = "A", allow_hyphen_values = true)]
        transversal_pole: Option<f64>,
    },
}

#[derive(Debug, Subcommand)]
enum ScenarioCommand {
    /// Print a built-in scenario as a file that `pathfollow run` accepts unchanged.
    Show {
        /// Built-in name.
        name: String,
    },
    /// Print the JSON Schema of scenario files.
    Schema,
}

#[derive(Debug, Subcommand)]
enum PathCommand {
    /// Segments, length, curvature range, the frame and why, Δλ and the safe speed.
    Info {
        /// Path file.
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Sampling period for the safe speed, in seconds.
        #[arg(long, default_value_t = 0.02)]
        period: f64,
    },
    /// Samples as CSV on stdout: segment, λ, s, σ, derivatives, frame, curvatures.
    Sample {
        /// Path file.
        file: PathBuf,
        /// Samples per segment.
        #[arg(long, default_value_t = 20)]
        n: usize,
    },
    /// For each point of a CSV file, the global nearest point: segment, λ, s, distance.
    Project {
        /// Path file.
        file: PathBuf,
        /// CSV file with P columns per row (a header row is allowed).
        #[arg(long)]
        points: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // A panic is a bug, never a user's mistake: say so once, without a backtrace unless
    // RUST_BACKTRACE asks for one, and end with a non-zero exit wherever it happened.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::env::var_os("RUST_BACKTRACE").is_some() {
            default_hook(info);
        }
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into());
        let at = info.location().map_or_else(String::new, |l| format!(" ({l})"));
        eprintln!("internal error: {what}{at}; this is a bug of pathfollow, please report it with the input");
    }));
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli.command))) {
        Ok(code) => code,
        Err(_) => ExitCode::from(101),
    }
}

/// Runs one command and maps its result to the exit code.
fn dispatch(command: Command) -> ExitCode {
    let result = match command {
        Command::Path { command } => match command {
            PathCommand::Info { file, json, period } => path_cmd::info(&file, json, period),
            PathCommand::Sample { file, n } => path_cmd::sample(&file, n),
            PathCommand::Project { file, points } => path_cmd::project(&file, &points),
        },
        Command::Run {
            scenario,
            out,
            duration,
        } => run_cmd::run(&run_cmd::RunArgs {
            scenario,
            out,
            duration,
        }),
        Command::Scenario { command } => match command {
            ScenarioCommand::Show { name } => run_cmd::show(&name),
            ScenarioCommand::Schema => run_cmd::schema(),
        },
        Command::List => run_cmd::list(),
        Command::Compare {
            scenarios,
            out,
            duration,
            log,
            push,
        } => compare_cmd::compare(&compare_cmd::CompareArgs {
            scenarios,
            out,
            duration,
            log_scale: log,
            push,
        }),
        Command::Sweep {
            scenario,
            samples,
            seed,
            out,
            duration,
            criterion_rms,
            mass_range,
            motor_range,
            transversal_pole,
        } => sweep_cmd::sweep(&sweep_cmd::SweepArgs {
            scenario,
            samples,
            seed,
            out,
            duration,
            criterion_rms,
            mass_range,
            motor_range,
            transversal_pole,
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<resolve::Interrupted>() => ExitCode::from(130),
        Err(e) => {
            eprintln!(
                "error: {}",
                pathfollow::source::compact_numbers(&format!("{e:#}"))
            );
            ExitCode::FAILURE
        }
    }
}
