use control::experiment::*;
use sim_core::model::RigidContact;

fn print(r: &SweepResult) {
    for c in &r.conditions {
        let s = &c.summary;
        let mean_int = if s.error_integral_ns.is_empty() {
            f64::NAN
        } else {
            s.error_integral_ns.iter().sum::<f64>() / s.error_integral_ns.len() as f64
        };
        let reasons: Vec<String> = c.runs.iter().filter_map(|r| r.aborted.clone()).collect();
        println!(
            "{} = {}: completed {}/{} mean|e| {:?} mean int {:.3} rough {:?} maxF {:.2} pen {} {:?}",
            c.parameter,
            c.value,
            s.runs - s.aborted,
            s.runs,
            s.mean_abs_error_n,
            mean_int,
            c.mean_force_roughness_n,
            s.max_contact_force_n,
            s.penetrated,
            reasons.first()
        );
    }
    for (c, rc) in r.comparisons.iter().zip(&r.roughness_comparisons) {
        println!("  {} vs {}: p {:?} (roughness p {:?})", c.a, c.b, c.p_value, rc.p_value);
    }
}

fn main() {
    let contact = match std::env::args().nth(1).as_deref() {
        Some("nodes") => RigidContact::Nodes,
        _ => RigidContact::Clusters,
    };
    let runs: usize = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(10);
    let t = std::time::Instant::now();
    let mut o = StiffnessSweepOptions::default();
    o.sliding.runs = runs;
    o.sponge.rigid_contact = contact;
    print(&stiffness_sweep(&o, &|| {}).unwrap());
    let mut m = SurfaceMeshSweepOptions::default();
    m.sliding.runs = runs;
    m.rigid_contact = contact;
    print(&surface_mesh_sweep(&m, &|| {}).unwrap());
    println!("{contact:?}: {:.1} s", t.elapsed().as_secs_f64());
}
