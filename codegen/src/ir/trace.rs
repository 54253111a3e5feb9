//! The tracing context: the algorithm runs against [`super::Mat`] values,
//! whose operators add nodes to the graph being traced on this thread.

use super::graph::{Graph, Pass, Settings};
use std::cell::RefCell;

thread_local! {
    static CURRENT: RefCell<Option<Graph>> = const { RefCell::new(None) };
}

/// Runs `f` with the graph being traced.
///
/// # Panics
/// Outside [`trace`]: IR values exist only while a trace runs.
pub fn with<T>(f: impl FnOnce(&mut Graph) -> T) -> T {
    CURRENT.with(|c| {
        let mut g = c.borrow_mut();
        f(g.as_mut().expect("IR values are made inside ir::trace"))
    })
}

/// Traces `f`: every value it makes becomes part of the returned graph.
pub fn trace<R>(settings: Settings, f: impl FnOnce() -> R) -> (Graph, R) {
    CURRENT.with(|c| {
        let previous = c.replace(Some(Graph::new(settings)));
        assert!(previous.is_none(), "ir::trace does not nest");
    });
    // Leave the thread clean even if `f` panics (tests catch panics).
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            CURRENT.with(|c| c.replace(None));
        }
    }
    let reset = Reset;
    let r = f();
    let g = CURRENT.with(|c| c.replace(None)).expect("the trace's graph");
    drop(reset);
    (g, r)
}

/// Starts a new region of the current trace (one step of a pass).
pub fn region(pass: Pass, label: &str, doc: &str) {
    with(|g| g.begin_region(pass, label, doc));
}
