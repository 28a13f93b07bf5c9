//! Plausible ranges of physical parameters: values a machine of the kind
//! ridelab models can have. A value outside its range still runs (it may be
//! a deliberate experiment), but the run warns, naming the field, the
//! value, the range and why. Each law states its ranges once, beside its
//! parameters struct (`PLAUSIBLE` in each file of [`crate::elements`], in
//! [`crate::loads`], a body's in [`crate::vehicle::BodyDef`]; a measured
//! drum's in `ridelab_study::compaction`); the run options' are in `ridelab_study::scenario`.
//!
//! The ranges are ridelab's: wide enough to hold every vehicle it ships
//! (the preset and `examples/vehicles/`, tested) and the machines the
//! literature it follows describes, narrow enough to catch a unit slip
//! (mm for m, kN for N) or a typing error of a few orders of magnitude.

/// The plausible range of one parameter of a `T`.
#[derive(Debug, Clone, Copy)]
pub struct Plausible<T> {
    /// The field's name in the file (`stiffness_n_per_m`).
    pub field: &'static str,
    /// Its unit, as written in messages (`N/m`; empty: dimensionless).
    pub unit: &'static str,
    /// The smallest plausible value, in `unit`.
    pub min: f64,
    /// The largest plausible value, in `unit`.
    pub max: f64,
    /// Why: what the range spans, in words.
    pub why: &'static str,
    /// The field's value in `T` (None: not given, nothing to check).
    pub value: fn(&T) -> Option<f64>,
}

/// A warning for each field of `params` outside its range in `ranges`,
/// each starting with `place` (e.g. `` connection `seat` ``).
pub fn outside<T>(ranges: &[Plausible<T>], params: &T, place: &str) -> Vec<String> {
    ranges
        .iter()
        .filter_map(|r| {
            let v = (r.value)(params)?;
            (v.is_finite() && !(r.min..=r.max).contains(&v)).then(|| warning(place, r.field, v, r))
        })
        .collect()
}

/// The warning of `field` = `value` outside the range `r`.
pub fn warning<T>(place: &str, field: &str, value: f64, r: &Plausible<T>) -> String {
    let unit = if r.unit.is_empty() { String::new() } else { format!(" {}", r.unit) };
    format!(
        "{place}: `{field}` = {value}{unit} is outside the plausible range {}..{}{unit} ({}); the run goes on with it",
        r.min, r.max, r.why
    )
}
