use sim_core::scene::{build_model, parse_launch};
use std::path::Path;
#[test]
fn probe_meshes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/ambf-reference/thesis/descriptions/multi-bodies/BODIES_EXPERIMENTS");
    for name in ["sponge_default.yaml", "sponge_moreV.yaml"] {
        let files = parse_launch(&[dir.join(name)]).unwrap();
        let (model, _) = build_model(&files).unwrap();
        let d = &model.soft_bodies[0].desc;
        let mut lo = [f64::MAX; 3]; let mut hi = [f64::MIN; 3];
        for n in &d.nodes { for k in 0..3 { lo[k] = lo[k].min(n[k]); hi[k] = hi[k].max(n[k]); } }
        let mut el: Vec<f64> = d.links.iter().map(|l| (d.nodes[l.a as usize]-d.nodes[l.b as usize]).length()).collect();
        el.sort_by(f64::total_cmp);
        let mut zs: Vec<i64> = d.nodes.iter().map(|n| (n.z*1000.0).round() as i64).collect(); zs.sort(); zs.dedup();
        let top: Vec<_> = d.nodes.iter().filter(|n| n.z > hi[2]-1e-3).collect();
        println!("{name}: nodes {} links {} tris {} lo {lo:?} hi {hi:?} edge min {} med {} max {} zs {:?} top nodes {} mass {} mat {:?} margin {} face {} sub {}", d.nodes.len(), d.links.len(), d.triangles.len(), el[0], el[el.len()/2], el[el.len()-1], zs, top.len(), d.masses.iter().sum::<f64>(), d.material, d.margin, d.face_contacts, d.substeps);
        let mut kinds = std::collections::HashMap::new();
        for l in &d.links { *kinds.entry(format!("{:?}", l.kind)).or_insert(0) += 1; }
        println!("{kinds:?}");
        let mut tx: Vec<String> = top.iter().map(|n| format!("({:.3},{:.3})", n.x, n.y)).collect(); tx.sort();
        println!("{}", tx.join(" "));
    }
}
