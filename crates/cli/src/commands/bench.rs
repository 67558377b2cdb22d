//! `probesim bench`: steps per second of the built-in scenes, one JSON line per scene.

use crate::error::CliError;
use sim_core::scenes::{self, BuiltinScene};
use std::time::Instant;

/// Arguments of `probesim bench`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  probesim bench\n  probesim bench --steps 20000 --scene sponge_9x9x5\n\n\
Build with --release: debug builds are 10-50x slower and say nothing about real speed.")]
pub struct BenchArgs {
    /// Steps timed per scene (after a warm-up of 500 steps that lets the probe settle into contact).
    #[arg(long, default_value_t = 10_000)]
    steps: usize,
    /// Only run scenes whose name contains this.
    #[arg(long)]
    scene: Option<String>,
}

fn all_scenes() -> Result<Vec<BuiltinScene>, sim_core::ModelError> {
    Ok(vec![
        scenes::sponge_lattice([5, 5, 3])?,
        scenes::sponge_lattice([9, 9, 5])?,
        scenes::sponge_lattice([13, 13, 7])?,
        scenes::cloth(30)?,
        scenes::rigid_only()?,
    ])
}

/// Runs `probesim bench`.
pub fn run(args: &BenchArgs, out: &mut dyn std::io::Write) -> Result<(), CliError> {
    if args.steps == 0 {
        return Err(CliError::Usage("--steps must be at least 1".into()));
    }
    if cfg!(debug_assertions) {
        eprintln!("probesim bench: warning: this is a debug build; timings are not representative (use --release)");
    }
    // The step flushes denormals itself; the timing loop around it should compute the same way.
    sim_core::step::flush_denormals();
    let scenes = all_scenes().map_err(|e| CliError::Runtime(e.to_string()))?;
    for scene in scenes.iter().filter(|s| args.scene.as_ref().is_none_or(|f| s.name.contains(f.as_str()))) {
        let model = &scene.model;
        let mut state = scene.initial_state();
        sim_core::step::step_n(model, &mut state, 500)
            .map_err(|e| CliError::Runtime(format!("{}: {e}", scene.name)))?;
        let start = Instant::now();
        sim_core::step::step_n(model, &mut state, args.steps)
            .map_err(|e| CliError::Runtime(format!("{}: {e}", scene.name)))?;
        let wall = start.elapsed().as_secs_f64();
        let force = scene.probe.map(|p| state.contact_force(p).z);
        // How much of the press the soft body carries, and where the probe is: a probe that
        // slipped through onto the table reads ~0 N here and a height of one probe radius.
        let soft_force = scene.probe.zip(scene.soft).map(|(p, s)| state.contact_force_from_soft(p, s).z);
        let probe_z = scene.probe.map(|p| state.body_pose(p).translation.z);
        let line = serde_json::json!({
            "scene": scene.name,
            "nodes": model.num_nodes(),
            "links": model.num_links(),
            "steps": args.steps,
            "wall_s": wall,
            "steps_per_s": args.steps as f64 / wall,
            "realtime_factor": args.steps as f64 * model.dt() / wall,
            "probe_force_n": force,
            "soft_force_n": soft_force,
            "probe_z_m": probe_z,
        });
        writeln!(out, "{line}")?;
    }
    Ok(())
}
