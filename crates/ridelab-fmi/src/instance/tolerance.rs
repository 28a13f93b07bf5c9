//! The run's tolerance where the FMU chooses it (`accuracy_check = auto`):
//! a vehicle with unilateral contacts whose `rtol` and `atol` are at the
//! integrator's defaults has them chosen at `fmi3ExitInitializationMode`
//! as a standalone `ridelab simulate` run chooses them: the library's run
//! ([`ridelab_study::run::simulate::run_on`]) with its accuracy check and
//! the escalation to tighter tolerances ([`ridelab_study::accuracy::escalation`]),
//! made on the FMU's run (its parameters, from t = 0 over its length) with
//! the inputs held at their start values. The FMU then integrates at the
//! tolerance that run settled on. A vehicle without unilateral contacts,
//! a tolerance set by the user, or `accuracy_check = off` keeps the
//! tolerance as set (no run is made).

use ridelab_model::solver::Tolerance;
use ridelab_model::Assembly;
use ridelab_study::accuracy::AccuracyCheck;
use ridelab_study::scenario::Prepared;
use ridelab_study::simulate::{run_on, SimulateError};
use ridelab_terrain::Terrain;

/// What the check chose, and the lines the FMU logs about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The tolerance the escalation settled on.
    pub tolerance: Tolerance,
    /// What it chose, its estimate and its cost; and the check's warning, if any.
    pub messages: Vec<String>,
}

/// Whether the FMU chooses the tolerance of `prepared` (the FMU's run):
/// `auto`, a unilateral contact, and the tolerance at its integrator's default.
pub fn applies(prepared: &Prepared, auto: bool) -> bool {
    let unilateral = prepared.assembly.connections.iter().any(|c| c.element.is_unilateral_contact());
    let config = prepared.scenario.run_config();
    auto && unilateral && ridelab_study::accuracy::escalation::escalates(&config.integrator)
}

/// Runs the check and its escalation on `prepared` with the FMU's
/// assembly `asm` (its inputs at their start values) on `terrain`.
pub fn choose(
    prepared: &Prepared,
    asm: &Assembly,
    terrain: Option<&Terrain>,
) -> Result<Chosen, SimulateError> {
    let mut check = prepared.clone();
    check.assembly = asm.clone();
    check.scenario.accuracy_check = AccuracyCheck::Auto;
    let wall = std::time::Instant::now();
    let report = run_on(&check, terrain, None)?;
    let cost_s = wall.elapsed().as_secs_f64();
    let a = &report.solver.accuracy;
    let runs = a.attempts.len().max(1);
    let estimate = a.estimated_error.map_or("not measured".to_string(), |e| format!("{:.2} %", 100.0 * e));
    let verdict = a.verdict.map_or("none", |v| v.name());
    let mut messages = vec![format!(
        "accuracy check (inputs at their start values, {} s): the run integrates at rtol {:.3e}, atol {:.3e} ({}; {runs} run(s) of the escalation, estimate {estimate}, verdict {verdict}, target {:.1} %); cost {cost_s:.2} s wall",
        prepared.scenario.duration_s,
        report.solver.rtol,
        report.solver.atol,
        report.solver.integrator,
        100.0 * a.target,
    )];
    messages.extend(a.warning());
    Ok(Chosen { tolerance: Tolerance { rtol: report.solver.rtol, atol: report.solver.atol }, messages })
}
