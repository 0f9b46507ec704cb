//! Plans several starts of one problem at once: the one parallel loop behind the homotopy set
//! ([`crate::homotopy`]) and D-GPMP2-COLREGs' seeds.

use super::{Planner, PlannerSettings};
use crate::Error;

/// Runs `plan(planner, k, item)` for every item, on up to as many threads as the machine has
/// (at most one per item), and returns the results in the items' order. The calling thread
/// plans every `threads`-th item with `planner`; each other thread builds one planner with
/// `planner`'s settings and plans its share with it, so a thread's plans of one shape reuse
/// its symbolic factorisation. Each result is the same on any number of threads.
///
/// ```
/// use planning::planner::{Planner, PlannerSettings, plan_in_parallel};
/// let mut planner = Planner::new(PlannerSettings::default())?;
/// let squares = plan_in_parallel(&mut planner, &[1, 2, 3], |_, k, x| (k, x * x))?;
/// assert_eq!(squares, [(0, 1), (1, 4), (2, 9)]);
/// # Ok::<(), planning::Error>(())
/// ```
pub fn plan_in_parallel<T: Sync, R: Send>(
    planner: &mut Planner,
    items: &[T],
    plan: impl Fn(&mut Planner, usize, &T) -> R + Sync,
) -> Result<Vec<R>, Error> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, items.len().max(1));
    let settings: PlannerSettings = planner.settings().clone();
    let mut results: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let plan = &plan;
        let handles: Vec<_> = (1..threads)
            .map(|lane| {
                let settings = settings.clone();
                scope.spawn(move || {
                    let mut planner = Planner::new(settings)?;
                    let share = items.iter().enumerate().skip(lane).step_by(threads);
                    Ok::<_, Error>(share.map(|(k, item)| (k, plan(&mut planner, k, item))).collect::<Vec<_>>())
                })
            })
            .collect();
        for (k, item) in items.iter().enumerate().step_by(threads) {
            results[k] = Some(plan(planner, k, item));
        }
        for h in handles {
            match h.join() {
                Ok(Ok(out)) => out.into_iter().for_each(|(k, r)| results[k] = Some(r)),
                Ok(Err(e)) => return Err(e),
                Err(_) => return Err(Error::invalid("planner", "a parallel planning thread panicked")),
            }
        }
        Ok(())
    })?;
    results.into_iter().map(|r| r.ok_or_else(|| Error::invalid("planner", "a start was not planned"))).collect()
}
