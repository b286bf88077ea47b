//! A scalar regulator: the map `x ↦ η̂(x)` a fuzzy-regulated sliding mode
//! evaluates at `x = s/φ` for each joint.

use crate::{Engine, PaperRegulator};
use std::fmt::Debug;

/// A single-input map evaluated on the hot path of a controller: finite
/// output for finite input, no allocation. Implemented by the paper's
/// closed-form [`PaperRegulator`], by any single-input [`Engine<1>`] (a
/// user's own Mamdani system), and by anything else a user writes.
pub trait Regulator: Debug + Send + Sync {
    /// `η̂(x)`.
    fn eval(&self, x: f64) -> f64;
}

impl Regulator for PaperRegulator {
    #[inline]
    fn eval(&self, x: f64) -> f64 {
        PaperRegulator::eval(self, x)
    }
}

impl Regulator for Engine<1> {
    #[inline]
    fn eval(&self, x: f64) -> f64 {
        self.eval_scalar(x)
    }
}
