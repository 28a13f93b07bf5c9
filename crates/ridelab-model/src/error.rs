//! Errors of the model crate.

use std::path::PathBuf;

/// A vehicle description that cannot be read or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The file could not be read.
    #[error("{path}: cannot read vehicle file")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key or wrong type (the message has line and key).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// The description parses but is not a valid model.
    #[error("{path}: {field}: {reason}")]
    Invalid {
        /// The file (or `<preset NAME>`).
        path: PathBuf,
        /// Dotted path of the offending field, e.g. `body[2].mass_kg`.
        field: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The requested mount kind (variant) does not exist.
    #[error("{path}: unknown mount kind `{requested}`; this vehicle has: {available}")]
    UnknownMount {
        /// The file (or `<preset NAME>`).
        path: PathBuf,
        /// What was asked for.
        requested: String,
        /// Comma-separated list of the kinds the vehicle defines.
        available: String,
    },
    /// The requested seat variant does not exist.
    #[error("{path}: unknown seat `{requested}`; this vehicle has: {available}")]
    UnknownSeat {
        /// The file (or `<preset NAME>`).
        path: PathBuf,
        /// What was asked for.
        requested: String,
        /// Comma-separated list of the seats the vehicle defines.
        available: String,
    },
    /// The requested control variant does not exist.
    #[error("{path}: unknown control `{requested}`; this vehicle has: {available}")]
    UnknownControl {
        /// The file (or `<preset NAME>`).
        path: PathBuf,
        /// What was asked for.
        requested: String,
        /// Comma-separated list of the control variants the vehicle defines.
        available: String,
    },
}

/// A run (equilibrium or integration) that failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The static-equilibrium Newton iteration did not converge.
    #[error(
        "static equilibrium not found: Newton did not converge in {iterations} iterations (largest residual {residual:.3e} in `{state}`); the vehicle may have no support or a negative-stiffness path"
    )]
    EquilibriumNotConverged {
        /// Iterations made.
        iterations: usize,
        /// Largest scaled residual at the end.
        residual: f64,
        /// State with the largest residual.
        state: String,
    },
    /// The static Jacobian is singular: some DOF is not supported.
    #[error("static equilibrium impossible: the stiffness is singular (no support for {unsupported})")]
    Singular {
        /// The DOFs of the static stiffness's null space, each with its body
        /// (`` `z_s` of body `seat` ``), or the state the Jacobian's null
        /// direction moves most (`crate::equilibrium` module docs).
        unsupported: String,
    },
    /// A connection's static stiffness at equilibrium is not finite (a
    /// parameter overflow).
    #[error("static stiffness not finite at equilibrium in {connections}; check their parameters")]
    NonFiniteStiffness {
        /// The connections, quoted and comma-separated.
        connections: String,
    },
    /// The static equilibrium exists but is unstable: the static stiffness
    /// (internal states at rest) has a negative direction.
    #[error(
        "no stable static equilibrium: the static stiffness is negative along a direction dominated by `{dof}` (growth rate {growth_rate_per_s:.4e} 1/s); {elements}"
    )]
    UnstableEquilibrium {
        /// The DOF with the largest share of the unstable direction (mass-weighted).
        dof: String,
        /// Exponential growth rate `sqrt(-lambda)` of the unstable direction, 1/s.
        growth_rate_per_s: f64,
        /// The elements responsible, as text.
        elements: String,
    },
    /// A displacement left the model's range: the run grows without bound.
    #[error(
        "simulation grows without bound at t = {t_s:.6} s: `{state}` is {excursion:.4e} {unit} from equilibrium (limit {limit} {unit}){hint}"
    )]
    Unbounded {
        /// Time, s.
        t_s: f64,
        /// The DOF.
        state: String,
        /// Its displacement from equilibrium, m or rad.
        excursion: f64,
        /// The limit exceeded, m or rad.
        limit: f64,
        /// `m` or `rad`.
        unit: &'static str,
        /// Element most involved (leading text).
        hint: String,
    },
    /// The run was interrupted (Ctrl-C) before it finished.
    #[error("interrupted at t = {t_s:.6} s")]
    Interrupted {
        /// Simulated time reached, s.
        t_s: f64,
    },
    /// The consumer of the samples (statistics, a file writer) failed.
    #[error("processing the samples failed: {reason}")]
    Sink {
        /// Why.
        reason: String,
    },
    /// The solution blew up.
    #[error("simulation diverged at t = {t_s:.6} s: state `{state}` = {value:e}{hint}")]
    Diverged {
        /// Time of the failure, s.
        t_s: f64,
        /// Name of the offending state.
        state: String,
        /// Its value.
        value: f64,
        /// Element most involved, if known (leading text).
        hint: String,
    },
    /// The step size fell below its floor.
    #[error("step size underflow at t = {t_s:.6} s (h = {h_s:e} s): the problem is too stiff or discontinuous for the tolerances; largest error in `{state}`")]
    StepUnderflow {
        /// Time, s.
        t_s: f64,
        /// Step size, s.
        h_s: f64,
        /// State with the largest error estimate.
        state: String,
    },
    /// The step budget ran out.
    #[error("step limit of {max_steps} reached at t = {t_s:.6} s")]
    StepLimit {
        /// The limit.
        max_steps: u64,
        /// Time reached, s.
        t_s: f64,
    },
    /// The terrain does not cover the run.
    #[error(transparent)]
    Terrain(#[from] ridelab_terrain::TerrainError),
    /// A run parameter is invalid.
    #[error("invalid run parameter `{name}`: {reason}")]
    Parameter {
        /// Option or field name.
        name: String,
        /// Why.
        reason: String,
    },
}
