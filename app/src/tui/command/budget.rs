//! The command panel's state: the selected satellite's pointing budget for the mission being
//! edited ([`BudgetPreview`]), recomputed only when the mission or the selection changed, off
//! the key path.
//!
//! **Threads.** One satellite's budget takes tens of milliseconds (a 9000 s run), more than a
//! frame, so after an edit it is computed on a worker thread of its own: the edit redraws at
//! once with the budget marked as being computed, and the figures appear when they arrive
//! ([`BudgetPreview::poll`], called by the event loop). Requests coalesce: the worker takes
//! the newest, so a burst of edits computes the last one only. The unit tests compute it in
//! place, so what they read is the budget of the state they built.
//!
//! **Units.** As [`boresight_core::budget`]'s (radians inside, arcseconds on screen).
//! **Limits.** Not predicted for a run of more than [`BUDGET_MAX_EPOCHS`] filter epochs.

use crate::mission::Mission;
use boresight_core::budget::{self, SatelliteBudget};
use boresight_core::scenario::Scenario;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Condvar, Mutex};

/// Above this many filter epochs (about 14 h at the default 0.5 s gyro) the workbench does
/// not predict the budget after each edit (`boresight plan` does).
pub const BUDGET_MAX_EPOCHS: u64 = 100_000;

/// A budget, or why there is none for the selection.
type Outcome = Option<Result<SatelliteBudget, String>>;

/// The selected satellite's pointing budget ([`boresight_core::budget`]) for the mission being
/// edited, recomputed after an edit or a change of the selection.
#[derive(Debug, Default)]
pub struct BudgetPreview {
    key: Option<(usize, Mission)>,
    /// The budget; `None` for the target, a mission without sensors or one too long to predict
    /// at every edit; `Err` why it cannot be computed.
    pub value: Option<Result<SatelliteBudget, String>>,
    /// Whether the value shown is for an earlier state, the current one being computed.
    pub computing: bool,
    worker: Option<Worker>,
}

impl Clone for BudgetPreview {
    /// A copy of what is shown, without the worker (a copy computes in place).
    fn clone(&self) -> Self {
        BudgetPreview {
            key: self.key.clone(),
            value: self.value.clone(),
            computing: self.computing,
            worker: None,
        }
    }
}

impl BudgetPreview {
    /// Brings the budget up to date with `mission` and `selected`: unchanged if neither
    /// changed, else computed (on the worker outside the unit tests).
    pub fn refresh(&mut self, mission: &Mission, selected: usize) {
        if self
            .key
            .as_ref()
            .is_some_and(|(i, m)| *i == selected && m == mission)
        {
            return;
        }
        self.key = Some((selected, mission.clone()));
        if !wanted(mission, selected) {
            self.value = None;
            self.computing = false;
            return;
        }
        if cfg!(test) {
            self.value = compute(mission, selected);
            return;
        }
        let worker = self.worker.get_or_insert_with(Worker::start);
        worker.submit(selected, mission.clone());
        self.computing = true;
    }

    /// Takes the worker's newest result if it is for the current state; whether what is shown
    /// changed.
    pub fn poll(&mut self) -> bool {
        let Some(worker) = &self.worker else {
            return false;
        };
        let mut changed = false;
        while let Ok((selected, mission, outcome)) = worker.results.try_recv() {
            if self
                .key
                .as_ref()
                .is_some_and(|(i, m)| *i == selected && *m == mission)
            {
                self.value = outcome;
                self.computing = false;
                changed = true;
            }
        }
        changed
    }
}

/// Whether the selection has a budget to predict: a satellite, with sensors, in a run short
/// enough.
fn wanted(mission: &Mission, selected: usize) -> bool {
    let epochs = mission
        .sensors
        .as_ref()
        .map(|s| mission.sim.duration_s / s.gyro.dt_s)
        .unwrap_or(f64::INFINITY);
    selected < mission.satellites.len() && epochs <= BUDGET_MAX_EPOCHS as f64
}

/// Satellite `selected`'s budget for `mission`.
fn compute(mission: &Mission, selected: usize) -> Outcome {
    Some(
        Scenario::new(mission.clone())
            .map_err(|e| e.to_string())
            .and_then(|sc| {
                budget::satellite(&sc, selected).ok_or_else(|| "no sensors".to_string())
            }),
    )
}

/// The newest request, if the worker has not taken it yet, and its signal.
type Request = (Mutex<Option<(usize, Mission)>>, Condvar);
type Slot = Arc<Request>;

/// The budget's worker thread: it computes the newest request and sends it back with the
/// state it is for. It ends when the preview (the sender of its requests) is dropped.
#[derive(Debug)]
struct Worker {
    slot: Slot,
    results: Receiver<(usize, Mission, Outcome)>,
}

impl Worker {
    fn start() -> Worker {
        let slot: Slot = Arc::new((Mutex::new(None), Condvar::new()));
        let (send, results) = channel();
        let theirs = Arc::downgrade(&slot);
        std::thread::Builder::new()
            .name("budget".into())
            .spawn(move || work(&theirs, &send))
            .expect("a thread for the budget");
        Worker { slot, results }
    }

    /// Replaces any request not yet taken by this one.
    fn submit(&self, selected: usize, mission: Mission) {
        let (lock, ready) = &*self.slot;
        let mut slot = lock.lock().unwrap_or_else(|e| e.into_inner());
        *slot = Some((selected, mission));
        ready.notify_one();
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Wake the worker so that it sees the preview gone and ends.
        self.slot.1.notify_one();
    }
}

/// The worker's loop: wait for a request, take the newest, compute it, send it.
fn work(slot: &std::sync::Weak<Request>, send: &Sender<(usize, Mission, Outcome)>) {
    loop {
        let Some(slot) = slot.upgrade() else { return };
        let request = {
            let (lock, ready) = &*slot;
            let mut taken = lock.lock().unwrap_or_else(|e| e.into_inner());
            while taken.is_none() {
                if Arc::strong_count(&slot) == 1 {
                    return;
                }
                taken = ready
                    .wait_timeout(taken, std::time::Duration::from_millis(200))
                    .unwrap_or_else(|e| e.into_inner())
                    .0;
            }
            taken.take()
        };
        drop(slot);
        if let Some((selected, mission)) = request {
            let outcome = std::panic::catch_unwind(|| compute(&mission, selected))
                .unwrap_or_else(|_| Some(Err("the budget's computation failed".to_string())));
            if send.send((selected, mission, outcome)).is_err() {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worker computes what the preview computes in place, and a burst of requests is
    /// answered for the newest.
    #[test]
    fn the_worker_answers_the_newest_request_with_the_in_place_budget() {
        let mut m = boresight_core::scenario::Mission::patent_example();
        m.sensors = Some(boresight_core::scenario::Mission::seed2_sensors());
        m.sim.duration_s = 600.0;
        let worker = Worker::start();
        worker.submit(0, m.clone());
        worker.submit(2, m.clone());
        let mut last = None;
        while let Ok(r) = worker
            .results
            .recv_timeout(std::time::Duration::from_secs(30))
        {
            let newest = r.0 == 2;
            last = Some(r);
            if newest {
                break;
            }
        }
        let (selected, mission, outcome) = last.expect("an answer");
        assert_eq!((selected, &mission), (2, &m));
        assert_eq!(outcome, compute(&m, 2));
        assert!(matches!(outcome, Some(Ok(_))));
    }
}
