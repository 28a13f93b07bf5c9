//! The per-point overhead of a design study: the parameter edits, the
//! vehicle's validation, the assembly, the extraction of the point's
//! metrics and its JSON line, against the run alone.
//!
//! A sweep of the preset's HPI front orifice damping with 10 s runs. Each
//! point is timed twice, interleaved: (a) whole, as a study runs it
//! (`Study::evaluate` and `serde_json::to_string` of the point), and (b)
//! the run alone (`simulate::run_on` on the same scenario prepared in
//! advance, on the same terrain, generated once before the points as the
//! study's cache holds it), in alternating order. Prints the median of
//! a/b - 1 and where the overhead goes.
//!
//! cargo run --release -p ridelab-study --example study_overhead -- [POINTS]

use ridelab_study::design::spec::StudyFile;
use ridelab_study::design::Study;
use ridelab_study::param_path::Edit;
use std::time::Instant;

fn main() {
    let points: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(40);
    let path = "mounts.variants.hpi.elements.\"cab mount * (front *)\".orifice_damping_n_s2_per_m2";
    let text = format!(
        "[study]\nkind = \"sweep\"\npreset = \"jiao2020\"\nmount = \"hpi\"\n[run]\nduration_s = 10.0\nsettle_s = 2.0\n\
         [run.terrain]\nscale = 0.14266\n[[parameter]]\npath = '{path}'\nvalues = [{}]\n",
        (0..points).map(|i| format!("{:.1}", 10000.0 + 500.0 * i as f64)).collect::<Vec<_>>().join(", ")
    );
    let file = StudyFile::from_toml_str(&text, std::path::Path::new("overhead.toml")).expect("a valid study");
    let study = Study::new(file, "overhead.toml").expect("a valid study");
    let design = study.design();
    let mut ratios = Vec::new();
    let (mut whole_s, mut run_s) = (0.0, 0.0);
    // Every point drives on the same ground (only a mount value changes):
    // the terrain once for the runs alone, and the study's cache warmed
    // with the first point.
    let terrain = study.base.prepare().unwrap().profile(0, 1.0).unwrap();
    study.evaluate(0, &design[0]);
    for (i, values) in design.iter().enumerate() {
        let edit = Edit { path: path.parse().unwrap(), value: values[0].clone() };
        let prepared = study.base.prepare_with_edits(&[edit]).unwrap();
        let whole = || {
            let t = Instant::now();
            let p = study.evaluate(i, values);
            std::hint::black_box(serde_json::to_string(&p).unwrap());
            (t.elapsed().as_secs_f64(), p)
        };
        let alone = || {
            let t = Instant::now();
            std::hint::black_box(ridelab_study::simulate::run_on(&prepared, terrain.as_ref(), None).unwrap());
            t.elapsed().as_secs_f64()
        };
        // Alternate which goes first, so that neither gains from the other's warm caches.
        let ((a, p), b) = if i % 2 == 0 {
            let w = whole();
            (w, alone())
        } else {
            let b = alone();
            (whole(), b)
        };
        assert!(p.ok(), "{}", p.status);
        ratios.push(a / b - 1.0);
        whole_s += a;
        run_s += b;
    }
    // Where the overhead goes: the edits and the edited vehicle's check
    // (`with_edits`), and the preparation with them (`prepare_with_edits`:
    // the edits, one check, the overrides, the assembly, the terrain spec),
    // as a study's point makes it.
    let edit = Edit { path: path.parse().unwrap(), value: design[0][0].clone() };
    let n = 200;
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(study.base.with_edits(std::slice::from_ref(&edit)).unwrap());
    }
    let edits_s = t.elapsed().as_secs_f64() / n as f64;
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(study.base.prepare_with_edits(std::slice::from_ref(&edit)).unwrap());
    }
    let prepare_s = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "edits {:.3} ms, edits with the preparation {:.3} ms per point; a run alone {:.3} ms",
        1e3 * edits_s,
        1e3 * prepare_s,
        1e3 * run_s / points as f64
    );
    ratios.sort_by(f64::total_cmp);
    println!(
        "{points} points of 10 s HPI runs: per-point overhead median {:+.2} % of the run (sum: whole {:.3} s, runs alone {:.3} s, {:+.2} %)",
        100.0 * ratios[ratios.len() / 2],
        whole_s,
        run_s,
        100.0 * (whole_s / run_s - 1.0)
    );
}
