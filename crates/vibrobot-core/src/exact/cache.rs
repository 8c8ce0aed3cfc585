//! The mode flows built lately on this thread, by their affine data and largest substep:
//! a run that meets a mode another run has met (the same model and parameters, as in a
//! sweep's repeated runs or a shooting method's Newton iterations) reuses its flow instead of
//! computing the Taylor matrices again. The key is the exact bit pattern of `A`, `C` and
//! `h_max`, so a reused flow is the one that would be built.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use super::flow::ModeFlow;
use super::system::Affine;

/// Flows kept per thread; the oldest is dropped first.
const KEPT: usize = 32;

thread_local! {
    static BUILT: RefCell<VecDeque<(Vec<u64>, Rc<ModeFlow>)>> = const { RefCell::new(VecDeque::new()) };
}

/// The flow of `affine` on substeps of at most `h_max`, built or found.
pub fn flow(affine: &Affine, h_max: f64) -> Rc<ModeFlow> {
    // The lengths first, so that no two systems share a key.
    let lengths = [affine.a.len() as u64, affine.c.len() as u64];
    let key: Vec<u64> = lengths
        .into_iter()
        .chain(affine.a.iter().chain(&affine.c).chain([&h_max]).map(|v| v.to_bits()))
        .collect();
    BUILT.with_borrow_mut(|built| {
        if let Some((_, f)) = built.iter().find(|(k, _)| *k == key) {
            return f.clone();
        }
        let f = Rc::new(ModeFlow::new(affine, h_max));
        if built.len() == KEPT {
            built.pop_front();
        }
        built.push_back((key, f.clone()));
        f
    })
}
