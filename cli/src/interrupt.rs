//! Ctrl-C and SIGTERM during a simulation: the run ends at its next sample
//! as at its end time, and the command keeps and reports what it computed.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The status of a command that Ctrl-C ended: 128 + SIGINT, as a shell
/// reports a process that signal ended.
pub const STATUS: u8 = 130;

/// Catches Ctrl-C and SIGTERM from now on: they set a flag instead of
/// ending the process. A process that waits for a solver binary catches
/// them too, so that the binary (which got the same signal) can finish.
pub fn catch() {
    // Only fails when a handler is already set (a second run in one
    // process): that one sets the same flag.
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
}

/// Whether Ctrl-C or SIGTERM came since [`catch`].
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}
