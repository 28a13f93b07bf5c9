//! Independent re-computation: the preset against `tools/spec_check/roller11.py`,
//! a separate Python/scipy implementation of the preset's model (docs/model-jiao2020.md)
//! (DOP853, rtol 1e-12), on the same terrain CSV. Reference numbers and the
//! commands that made them: `tools/spec_check/reference_results.json`.
//! These runs use DOPRI5 explicitly (the default integrator is the
//! exponential one, held to 1e-4 of a DOPRI5 reference in
//! `ridelab-study/tests/integrator_accuracy.rs`): 1e-6 needs a tight tolerance.

use ridelab_model::presets::by_name;
use ridelab_model::solver::Integrator;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::Profile;
use std::path::PathBuf;

fn tools() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tools/spec_check")
}

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(tools().join("reference_results.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn check(run: &str, mount: &str, terrain: Option<&ridelab_terrain::Terrain>) {
    let refv = &reference()[run][mount]["rms"];
    let v = by_name("jiao2020").unwrap();
    let asm = Assembly::new(&v, Some(mount), &VehicleFile::preset_label("jiao2020")).unwrap();
    let cfg = RunConfig {
        duration_s: 10.0,
        integrator: Integrator::dopri5(1e-9, 1e-12),
        record_dofs: Some(vec![0, 5, 7]),
        ..Default::default()
    };
    let out = simulate(&asm, terrain, &cfg).unwrap();
    let start = out.time_s.iter().position(|&t| t >= 2.0 - 1e-9).unwrap();
    for (k, dof) in ["z_s", "phi_c", "theta_c"].iter().enumerate() {
        let ours = rms(&out.series[k].acceleration[start..]);
        let theirs = refv[dof].as_f64().unwrap();
        let rel = ((ours - theirs) / theirs).abs();
        assert!(rel < 1e-6, "{run} {mount} {dof}: ours {ours}, python {theirs}, rel {rel:e}");
    }
}

#[test]
fn flat_ground_tri_matches_python() {
    check("run_a_flat_35Hz_10s_settle2", "tri", None);
}

#[test]
fn csv_terrain_tri_and_hpi_match_python() {
    let p =
        ridelab_terrain::Terrain::from(Profile::read_csv_path(&tools().join("terrain_seed1.csv")).unwrap());
    check("run_b_csv_seed1_35Hz_10s_settle2", "tri", Some(&p));
    check("run_b_csv_seed1_35Hz_10s_settle2", "hpi", Some(&p));
}
