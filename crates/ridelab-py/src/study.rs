//! Design studies from Python: the whole study in this process
//! (`study_run`, points in parallel on rayon), or the pieces a distributed
//! scheduler needs (`study_open`, `study_points`, `study_summarise`): the
//! Python layer sends batches of point indices to Dask workers and gathers
//! the points in order. A point depends only on the study and its index, so
//! the result is the same, bit for bit, wherever a point ran.
//!
//! A study crosses processes as "portable" JSON: `{"label", "file"}` with
//! the study file's vehicle path made absolute. Each process keeps the last
//! study it was sent (its terrain is generated once per process, as in a
//! local run).

use crate::request::{chain, Failure};
use pyo3::prelude::*;
use ridelab_study::design::spec::StudyFile;
use ridelab_study::design::spec::StudyKind;
use ridelab_study::design::{self, Point, RunOptions, Study};
use std::path::Path;
use std::sync::{Arc, Mutex};

#[derive(serde::Serialize, serde::Deserialize)]
struct Portable {
    label: String,
    file: StudyFile,
}

/// The last study this process was sent, by its portable text.
static CACHE: Mutex<Option<(String, Arc<Study>)>> = Mutex::new(None);

fn study_failure(e: impl std::error::Error + 'static) -> Failure {
    Failure::Input(chain(&e))
}

fn study_of(portable: &str) -> Result<Arc<Study>, Failure> {
    let mut cache = CACHE.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((text, s)) = cache.as_ref() {
        if text == portable {
            return Ok(s.clone());
        }
    }
    let p: Portable = serde_json::from_str(portable)
        .map_err(|e| Failure::Input(format!("not a study sent by ridelab.study: {e}")))?;
    let s = Arc::new(Study::new(p.file, &p.label).map_err(study_failure)?);
    *cache = Some((portable.to_string(), s.clone()));
    Ok(s)
}

/// Reads and checks a study (a TOML file when `is_path`, else JSON with the
/// file's structure, relative vehicle paths against `base_dir`); returns its
/// portable text and `{"kind", "planned", "sequential"}`.
#[pyfunction]
fn study_open(source: &str, is_path: bool, base_dir: &str) -> PyResult<(String, String)> {
    let (file, label) = if is_path {
        let path = Path::new(source);
        let what = "a study file is a few kB of TOML";
        let text = ridelab_io::read_text(path, ridelab_io::MAX_INPUT_TEXT_BYTES, what)
            .map_err(|e| Failure::Input(format!("study {}: cannot read: {e}", path.display())))?;
        (StudyFile::from_toml_str(&text, path).map_err(study_failure)?, path.display().to_string())
    } else {
        let label = "study (dict)".to_string();
        (StudyFile::from_json_str(source, &label, Path::new(base_dir)).map_err(study_failure)?, label)
    };
    let portable = serde_json::to_string(&Portable { label, file }).expect("a study file serialises");
    let study = study_of(&portable)?;
    let kind = study.file.study.kind;
    let meta = serde_json::json!({
        "kind": kind,
        "planned": study.design().len(),
        "sequential": matches!(kind, StudyKind::Optimise | StudyKind::Fit),
    });
    Ok((portable, meta.to_string()))
}

/// The whole study in this process (`ridelab study --json`), on `threads`
/// threads (default: all cores).
#[pyfunction]
#[pyo3(signature = (portable, threads=None))]
fn study_run(py: Python<'_>, portable: &str, threads: Option<usize>) -> PyResult<String> {
    let study = study_of(portable)?;
    let run = || design::run(&study, &RunOptions::default());
    let report = match threads {
        Some(0) => return Err(Failure::Input("threads: must be at least 1".into()).into()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Failure::Run(format!("threads: {e}")))?;
            py.detach(|| pool.install(run))
        }
        None => py.detach(run),
    }
    .map_err(study_failure)?;
    Ok(serde_json::to_string(&report).map_err(|e| Failure::Run(e.to_string()))?)
}

/// The points at `indices` of the study's design, one after another (a
/// Dask task's batch), each as its JSON line.
#[pyfunction]
fn study_points(py: Python<'_>, portable: &str, indices: Vec<usize>) -> PyResult<Vec<String>> {
    let study = study_of(portable)?;
    let design = study.design();
    if let Some(i) = indices.iter().find(|&&i| i >= design.len()) {
        return Err(Failure::Input(format!(
            "point {i} is not in this study (it has {} points)",
            design.len()
        ))
        .into());
    }
    let points: Vec<Point> = py.detach(|| indices.iter().map(|&i| study.evaluate(i, &design[i])).collect());
    Ok(points.iter().map(|p| serde_json::to_string(p).expect("a point serialises")).collect())
}

/// The study's result from all its points (refuses missing or duplicated ones).
#[pyfunction]
fn study_summarise(portable: &str, points: Vec<String>) -> PyResult<String> {
    let study = study_of(portable)?;
    let points: Vec<Point> = points
        .iter()
        .enumerate()
        .map(|(k, p)| {
            serde_json::from_str(p).map_err(|e| {
                Failure::Input(format!("points[{k}] (of {} sent): not a point: {e}", points.len()))
            })
        })
        .collect::<Result<_, _>>()?;
    let report = design::merge(&study, vec![points]).map_err(study_failure)?;
    Ok(serde_json::to_string(&report).map_err(|e| Failure::Run(e.to_string()))?)
}

/// Adds the study functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(study_open, m)?)?;
    m.add_function(wrap_pyfunction!(study_run, m)?)?;
    m.add_function(wrap_pyfunction!(study_points, m)?)?;
    m.add_function(wrap_pyfunction!(study_summarise, m)?)?;
    Ok(())
}
