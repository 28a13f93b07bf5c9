//! The check's runs two at a time. Where the check makes two runs that do
//! not depend on each other (the companion and the twin; the tight run and
//! its twin; a tightened attempt of [`super::escalation`] and its
//! companion), the second is made on a second thread while the first is
//! made here. Each run is deterministic and the one on the second thread
//! reads its own terrain window over the same generator (the same samples,
//! [`Terrain`]'s clone), so the results, the estimate and the verdict are
//! those of the two runs made one after the other, bit for bit: only the
//! wall time changes; the CPU time is that of the same runs (plus a
//! thread's start).
//!
//! Where: only where the caller allows it ([`CheckedRun::concurrent`]).
//! `simulate` ([`crate::simulate::run_on`]) allows it where [`allowed`]
//! says so: outside a rayon pool (a study's points, a comparison's mounts
//! and a fit's runs are already made in parallel, one thread each: their
//! checks stay one run after the other, so no more threads run than
//! `--threads`), on a machine with at least two cores, and where a second
//! terrain window fits in the run's memory limit beside the first.

use super::{companion_statistics, CheckedRun};
use crate::response::{EvaluationSettings, ResponseReport};
use crate::scenario::RunMemory;
use ridelab_model::solver::SolverStats;
use ridelab_model::vehicle::ResponseDef;
use ridelab_model::{Assembly, RunConfig};
use ridelab_terrain::Terrain;
use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// A run of the check: its statistics and solver counters, or its failure.
pub type CheckRun = Result<(BTreeMap<String, ResponseReport>, SolverStats), String>;

/// Whether a run with the memory estimate `memory` (bytes) and the limit
/// `limit_mb` (MB, 10^6 bytes) may make its check's runs two at a time:
/// not on a rayon pool's thread, at least two cores, and the run's
/// estimate plus a second terrain window within the limit.
pub fn allowed(memory: &RunMemory, limit_mb: f64) -> bool {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    rayon::current_thread_index().is_none()
        && cores >= 2
        && memory.total_bytes() + memory.terrain_bytes() <= limit_mb * 1e6
}

/// What a run on the second thread needs of the checked run: the same
/// vehicle, responses and evaluation, and a terrain window of its own.
struct Detached<'a> {
    asm: &'a Assembly,
    responses: &'a [ResponseDef],
    terrain: Option<Terrain>,
    settle_s: f64,
    evaluation: &'a EvaluationSettings,
    cancel: Option<Arc<AtomicBool>>,
}

impl<'a> Detached<'a> {
    fn of(run: &CheckedRun<'a>) -> Self {
        Detached {
            asm: run.asm,
            responses: run.responses,
            terrain: run.profile.cloned(),
            settle_s: run.settle_s,
            evaluation: run.evaluation,
            cancel: run.cancel.clone(),
        }
    }

    /// The statistics of the run with `config`, as [`companion_statistics`].
    fn statistics(&self, config: &RunConfig) -> CheckRun {
        let run = CheckedRun {
            asm: self.asm,
            responses: self.responses,
            profile: self.terrain.as_ref(),
            config,
            settle_s: self.settle_s,
            evaluation: self.evaluation,
            cancel: self.cancel.clone(),
            concurrent: false,
        };
        companion_statistics(&run, config)
    }
}

/// `here()` on this thread and the check's run with `config` (its
/// statistics) at once: on a second thread where `run.concurrent`, else
/// after `here()` on this one. Either way the same results.
pub fn beside<T>(run: &CheckedRun<'_>, config: &RunConfig, here: impl FnOnce() -> T) -> (T, CheckRun) {
    if !run.concurrent {
        let a = here();
        return (a, companion_statistics(run, config));
    }
    let detached = Detached::of(run);
    std::thread::scope(|s| {
        let there = s.spawn(move || detached.statistics(config));
        let a = here();
        match there.join() {
            Ok(b) => (a, b),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_at_a_time_only_off_the_pool_and_within_the_memory_limit() {
        let m = RunMemory { terrain: None, compaction_bytes: 1e6 };
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(allowed(&m, 2000.0), cores >= 2);
        // A study's point runs on the pool: one thread each.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        assert!(!pool.install(|| allowed(&m, 2000.0)));
        // The second window must fit beside the first.
        let t = crate::scenario::TerrainMemory { kernel_samples: 1, spacing_m: 0.01, bytes: 6e6 };
        let m = RunMemory { terrain: Some(t), compaction_bytes: 1e6 };
        assert_eq!(allowed(&m, 13.0), cores >= 2);
        assert!(!allowed(&m, 12.9));
    }
}
