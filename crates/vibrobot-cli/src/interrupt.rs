//! SIGINT, SIGTERM and SIGHUP: remove the unfinished output directories, then exit (status 130).
//!
//! A sweep asks for [`first_signal_cancels`]: then the first signal only sets a flag, the sweep
//! finishes the points under way and writes what is done, and a second signal exits.

use std::sync::atomic::{AtomicBool, Ordering};

use vibrobot_scenario::outdir;

/// Set by the first signal once [`first_signal_cancels`] has been called.
static CANCEL: AtomicBool = AtomicBool::new(false);
static DEFER: AtomicBool = AtomicBool::new(false);

/// Installs the handler; a failure is reported and otherwise ignored (the next run into the
/// same parent removes what an interrupted run leaves).
pub fn install() {
    if let Err(e) = ctrlc::set_handler(on_signal) {
        eprintln!(
            "note: no handler for SIGINT/SIGTERM ({e}): an interrupted run leaves its temporary directory"
        );
    }
}

/// From now on the first signal sets the returned flag instead of exiting.
pub fn first_signal_cancels() -> &'static AtomicBool {
    DEFER.store(true, Ordering::SeqCst);
    &CANCEL
}

fn on_signal() {
    if DEFER.load(Ordering::SeqCst) && !CANCEL.swap(true, Ordering::SeqCst) {
        eprintln!("\ninterrupted: finishing the points under way, then writing what is done");
        return;
    }
    outdir::exit_discarding_unfinished(130);
}
