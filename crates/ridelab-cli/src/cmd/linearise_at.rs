//! `--linearise-at RUN.json`: the statistical linearisation of each
//! amplitude-dependent element at the response level of a time-domain run.
//!
//! `ridelab simulate --json` (stdout) and `--out DIR` (`DIR/summary.json`)
//! write, under `elements.<connection name>`, each translational element's
//! `velocity_rms_m_per_s` (r.m.s. of the compression rate across it, m/s),
//! `compression_mean_m` and `compression_std_m` (m), and for unilateral
//! contacts `open_fraction` and `contact_probability_gaussian`
//! ([`ridelab_study::element_levels`]). Reading them back:
//! - a quadratic or `|v|^beta` damper (`hydraulic_mount`, `hydro_pneumatic`)
//!   gets the Gaussian equivalent damping at its own velocity r.m.s. sigma:
//!   `c_eq = E[F(v)*v]/E[v^2] = E[F'(v)] = beta*c*sigma^(beta-1)*2^((beta-1)/2)*Gamma(beta/2)/sqrt(pi)`
//!   (`c_h*sigma*sqrt(8/pi)` for `c_h*|v|*v`);
//! - a unilateral contact (`bekker_tyre`, unilateral `elastoplastic_soil`)
//!   gets its contact stiffness times `P(delta > 0) = Phi(mu/sigma_delta)`
//!   from the compression's mean and standard deviation;
//! - every other element is linear and taken as is.

use ridelab_model::elements::{Linearisation, Linearisations};
use ridelab_model::Assembly;
use ridelab_study::element_levels::linearisations_at;
use ridelab_study::run_report::RunLevels;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The statistical-linearisation formula, for `--help` texts and JSON output.
pub use ridelab_study::linear_report::STATISTICAL_FORMULA as FORMULA;

/// The summary file named by `path` (a directory means `DIR/summary.json`).
fn summary_path(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join("summary.json")
    } else {
        path.to_path_buf()
    }
}

/// Reads the per-element response levels of `path` (the typed run summary,
/// [`ridelab_study::run_report::RunLevels`]) and linearises the connections
/// of `asm` at them ([`ridelab_study::element_levels::linearisations_at`]);
/// the run must be of the same vehicle and mount kind. Errors name the file
/// and the missing or bad field (usage errors, exit code 2).
pub fn read(path: &Path, asm: &Assembly) -> anyhow::Result<Linearisations> {
    let file = summary_path(path);
    let shown = file.display();
    let what = "a run's summary is a few kB of JSON";
    let text = match ridelab_io::read_text(&file, ridelab_io::MAX_INPUT_TEXT_BYTES, what) {
        Ok(t) => t,
        Err(e) => crate::usage!("--linearise-at {shown}: cannot read: {e}"),
    };
    let v: Value = match serde_json::from_str(&text) {
        Ok(v) => v,
        Err(e) => crate::usage!("--linearise-at {shown}: not JSON ({e}); expected the summary of `ridelab simulate --json` or `--out DIR`"),
    };
    if v.get("config").and_then(|c| c.get("method")).and_then(Value::as_str) == Some("spectral") {
        crate::usage!(
            "--linearise-at {shown}: a spectral-method summary has no response levels; use a time-domain run"
        );
    }
    let run = match RunLevels::from_json(&text) {
        Ok(r) => r,
        Err(e) => {
            crate::usage!("--linearise-at {shown}: {e} (written by `ridelab simulate --json` or `--out DIR`)")
        }
    };
    if let Some(name) = run.vehicle.as_deref() {
        if name != asm.name {
            crate::usage!("--linearise-at {shown}: the run is of vehicle `{name}`, not `{}`", asm.name);
        }
    }
    if let (Some(run_mount), Some(mount)) = (run.mount.as_deref(), asm.mount.as_deref()) {
        if run_mount != mount {
            crate::usage!("--linearise-at {shown}: the run is of mount kind `{run_mount}`, not `{mount}`");
        }
    }
    match linearisations_at(asm, &run.elements) {
        Ok(l) => Ok(l),
        Err(e) => crate::usage!("--linearise-at {shown}: {e}"),
    }
}

/// The linearisation chosen by `--velocity-rms` (one level for every
/// damper) or `--linearise-at` (each element at its level in a run; the two
/// options exclude each other), with a description for the output.
pub fn choose(
    velocity_rms: Option<f64>,
    linearise_at: Option<&Path>,
    asm: &Assembly,
) -> anyhow::Result<(Linearisations, String)> {
    match (velocity_rms, linearise_at) {
        (Some(_), Some(_)) => crate::usage!("--velocity-rms and --linearise-at exclude each other"),
        (_, Some(path)) => {
            let lin = read(path, asm)?;
            let text = format!(
                "statistical, each element at its response level in {} ({FORMULA})",
                summary_path(path).display()
            );
            Ok((lin, text))
        }
        (v, None) => {
            let (lin, text) = ridelab_study::linear_report::damper_linearisation(v)
                .map_err(|e| super::UsageError(format!("--velocity-rms: {e}")))?;
            Ok((lin.into(), text))
        }
    }
}

/// The linearisation chosen by `--velocity-rms` (usage error if it is not finite and >= 0).
pub fn linearisation(velocity_rms: Option<f64>) -> anyhow::Result<Linearisation> {
    ridelab_study::linear_report::damper_linearisation(velocity_rms)
        .map(|(l, _)| l)
        .map_err(|e| anyhow::Error::new(super::UsageError(format!("--velocity-rms: {e}"))))
}
