//! `probesim reproduce`: every thesis experiment into one folder, with `report.md` beside the
//! thesis's numbers, `summary.json`, PNG figures and every run's CSV.

use crate::error::CliError;
use control::experiment::ExperimentError;
use control::report::{DEFAULT_RUNS, DEFAULT_SEGMENT_S, ReportError, ReproduceOptions, reproduce, write_report};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `probesim reproduce`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
probesim reproduce --out results\n  \
probesim reproduce --runs 10 --segment-s 6   # the thesis's sizes (slow)\n  \
probesim reproduce --no-cluster-sweep          # skip Test 3.1 with cluster contact (~1/3 less time)\n\n\
Runs approach, joint, cartesian, sinusoid, stiffness-sweep and mesh-sweep and writes\n\
DIR/report.md, DIR/summary.json, DIR/figures/*.png and every run's rows as\n\
DIR/runs/<part>/<body>/<controller>/run-<k>.csv (sweeps: DIR/runs/<sweep>/<condition>/);\n\
prints the report's path.\n\
Use a release build.")]
pub struct ReproduceArgs {
    /// Output directory.
    #[arg(long, default_value = "reproduction")]
    out: PathBuf,
    /// Runs per sliding and sweep condition (thesis: 10; the default is sized to finish in
    /// ≤ 10 minutes on 2 cores).
    #[arg(long, default_value_t = DEFAULT_RUNS)]
    runs: usize,
    /// Seconds per path segment (thesis: 6).
    #[arg(long, default_value_t = DEFAULT_SEGMENT_S)]
    segment_s: f64,
    /// Base seed of the path offsets and sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Skip Test 3.1 with the thesis files' cluster contact (60 of the 317 default runs, about a
    /// third of the time); node-contact Test 3.1 still runs.
    #[arg(long)]
    no_cluster_sweep: bool,
}

fn cli_error(e: ReportError) -> CliError {
    match e {
        ReportError::InvalidOption { .. } | ReportError::Experiment(ExperimentError::InvalidOption { .. }) => {
            CliError::Usage(e.to_string())
        }
        other => CliError::Runtime(other.to_string()),
    }
}

/// Runs `probesim reproduce`, printing where the report is.
pub fn run(args: &ReproduceArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    if args.runs == 0 || args.runs > 1000 {
        return Err(CliError::Usage(format!("--runs must be in 1..=1000, got {}", args.runs)));
    }
    if !(args.segment_s.is_finite() && args.segment_s > 0.0 && args.segment_s <= 600.0) {
        return Err(CliError::Usage(format!("--segment-s must be in (0, 600] s, got {}", args.segment_s)));
    }
    let mut options = ReproduceOptions {
        runs: args.runs,
        segment_s: args.segment_s,
        seed: args.seed,
        cluster_stiffness_sweep: !args.no_cluster_sweep,
        ..Default::default()
    };
    options.control.sensor.seed = args.seed;
    let bar = ProgressBar::new(options.total_runs() as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} reproduce [{bar:30}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let tick = || bar.inc(1);
    let reproduction = reproduce(&options, &tick).map_err(cli_error)?;
    bar.finish_and_clear();
    let files = write_report(&args.out, &reproduction).map_err(cli_error)?;
    writeln!(out, "{}", files.report.display())?;
    Ok(())
}
