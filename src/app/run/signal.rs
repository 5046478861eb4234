//! SIGINT and SIGTERM during a run: the handler only records which signal came (an atomic
//! store, all a signal handler may safely do); the stepping loop reads it between steps,
//! stops at that step boundary, writes a final checkpoint and closes every output. A second
//! signal of the same kind while the run is closing is ignored in the same way; the program
//! exits with 128 + the signal's number (130, 143), as a shell reports a process killed by it.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// SIGINT's number.
pub const SIGINT: i32 = signal_hook::consts::SIGINT;
/// SIGTERM's number.
pub const SIGTERM: i32 = signal_hook::consts::SIGTERM;

/// The signal received (0: none), shared by every run of the process.
fn received() -> &'static Arc<AtomicUsize> {
    static FLAG: OnceLock<Arc<AtomicUsize>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicUsize::new(0)))
}

/// Installs the handlers (once per process; later calls do nothing). From then on SIGINT
/// and SIGTERM no longer end the process at once: a run stops at its next step boundary.
pub fn install() -> std::io::Result<()> {
    static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
    let result = INSTALLED.get_or_init(|| {
        for signal in [SIGINT, SIGTERM] {
            signal_hook::flag::register_usize(signal, received().clone(), signal as usize)
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    });
    result.clone().map_err(std::io::Error::other)
}

/// The signal received since the handlers were installed, if any.
pub fn pending() -> Option<i32> {
    match received().load(Ordering::Relaxed) {
        0 => None,
        s => Some(s as i32),
    }
}

/// The usual name of a signal.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "signal",
    }
}
