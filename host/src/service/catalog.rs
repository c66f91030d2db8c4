//! A whole catalog planned at once (`fixel plan CATALOG`, and the Python
//! package's one-machine and distributed runs): one [`PlanRow`] per part,
//! in catalog order, from the same [`plan_entry`] the planner service runs.
//!
//! A row holds nothing that depends on where or when it was computed (no
//! times, plan ids from the catalog order), so a catalog planned on one
//! machine and the same catalog spread over a cluster give equal rows.

use super::plans::{PartEntry, PlanFailure, plan_entry};
use fixel_core::wire::{ErrorCode, Plan};
use serde::Serialize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One part's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanRow {
    /// The part id.
    pub id: u32,
    /// Its name in the catalog.
    pub name: String,
    /// The planner (`grasp`, `jaws`, `regions`, `vgrip`, `fixture`, `sheet`).
    pub planner: &'static str,
    /// The plan the controller would receive (null when planning failed).
    pub plan: Option<Plan>,
    /// Why there is no plan: the wire's error code and the planner's message.
    pub error: Option<RowError>,
}

/// Why a part has no plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RowError {
    /// The wire's [`ErrorCode`], by name.
    pub code: String,
    /// The planner's message.
    pub message: String,
}

/// The row of the part at `index` in the catalog: its plan gets plan id
/// `index + 1`, as the planner service numbers a catalog it precomputes.
pub fn plan_row(entry: &PartEntry, index: usize) -> PlanRow {
    let plan_id = u32::try_from(index + 1).unwrap_or(u32::MAX);
    // A planner that panics fails its part, as in the planner service.
    let run = std::panic::AssertUnwindSafe(|| plan_entry(entry, plan_id));
    let result = std::panic::catch_unwind(run).unwrap_or_else(|_| {
        Err(PlanFailure {
            code: ErrorCode::Internal,
            message: format!("the {} planner failed (a panic)", entry.planned.kind()),
        })
    });
    let (plan, error) = match result {
        Ok(p) => (Some(p), None),
        Err(f) => (
            None,
            Some(RowError {
                code: format!("{:?}", f.code),
                message: f.message,
            }),
        ),
    };
    PlanRow {
        id: entry.id,
        name: entry.name.clone(),
        planner: entry.planned.kind(),
        plan,
        error,
    }
}

/// Plans every entry on `threads` threads (at least one), each taking the
/// next part in catalog order when it is free; `done(k, n)` after each
/// part. Rows are in catalog order.
pub fn plan_all(
    entries: &[PartEntry],
    threads: usize,
    done: impl Fn(usize, usize) + Sync,
) -> Vec<PlanRow> {
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<PlanRow>>> = Mutex::new(vec![None; entries.len()]);
    let work = || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(entry) = entries.get(i) else { return };
            let row = plan_row(entry, i);
            if let Ok(mut r) = rows.lock()
                && let Some(slot) = r.get_mut(i)
            {
                *slot = Some(row);
            }
            done(finished.fetch_add(1, Ordering::Relaxed) + 1, entries.len());
        }
    };
    std::thread::scope(|s| {
        let most = crate::rigid::batch::MAX_THREADS;
        for _ in 1..threads.clamp(1, entries.len().clamp(1, most)) {
            s.spawn(work);
        }
        work();
    });
    rows.into_inner()
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect()
}
