//! A small, exact Mamdani fuzzy inference engine.
//!
//! The crate models a fuzzy system with `N` crisp inputs and one crisp output:
//!
//! * [`Membership`] — continuous piecewise-linear membership functions
//!   (triangle, trapezoid, linear S and Z shapes; coincident breakpoints give
//!   shoulders), validated when wrapped in a named [`FuzzySet`];
//! * [`LinguisticVariable`] — named sets over a finite universe `[lo, hi]`;
//! * [`Rule`] — `IF x₁ is A₁ AND … THEN y is B`, by set index, with any input
//!   left out ("don't care"); the single-input case is [`Rule::siso`];
//! * [`Engine`] — the validated system, with an [`InferenceConfig`]: AND
//!   operator ([`AndOperator`]: min or product), [`Implication`] (min or
//!   product), max aggregation, and a [`Defuzzifier`] (centroid, bisector,
//!   mean of maximum).
//!
//! # Exactness
//!
//! The aggregated output set is piecewise linear, so the engine does not
//! sample it on a grid: it finds every kink (set breakpoints, clip points of
//! the min implication, and crossings between the implied sets) and
//! integrates each straight piece in closed form. The centroid, bisector and
//! mean of maximum are therefore exact up to floating-point rounding. See the
//! [`Aggregate`] for the algorithm.
//!
//! # Evaluation guarantees
//!
//! Construction validates everything and may allocate. After that,
//! [`Engine::eval`] is infallible, never panics, never returns NaN and does
//! not allocate: scratch space is fixed-size stack arrays, which is why the
//! output variable may hold at most [`MAX_OUTPUT_SETS`] sets. When no rule
//! fires (all firing strengths 0, e.g. for a NaN input) `eval` returns the
//! user-chosen [`InferenceConfig::fallback`].
//!
//! # Example
//!
//! ```
//! use biped_fuzzy::{Engine, InferenceConfig, LinguisticVariable, Membership};
//!
//! # fn main() -> Result<(), biped_fuzzy::FuzzyError> {
//! let error = LinguisticVariable::from_memberships(
//!     "error",
//!     -1.0,
//!     1.0,
//!     [
//!         ("neg", Membership::ZShape { a: -1.0, b: 0.0 }),
//!         ("zero", Membership::Triangle { a: -1.0, b: 0.0, c: 1.0 }),
//!         ("pos", Membership::SShape { a: 0.0, b: 1.0 }),
//!     ],
//! )?;
//! let gain = LinguisticVariable::from_memberships(
//!     "gain",
//!     0.0,
//!     1.0,
//!     [
//!         ("low", Membership::Triangle { a: 0.0, b: 0.0, c: 1.0 }),
//!         ("high", Membership::Triangle { a: 0.0, b: 1.0, c: 1.0 }),
//!     ],
//! )?;
//! let engine = Engine::siso(
//!     error,
//!     gain,
//!     &[("neg", "high"), ("zero", "low"), ("pos", "high")],
//!     InferenceConfig::product_max(0.0),
//! )?;
//! // At 0 only "zero" fires, fully: the centroid of the "low" half-triangle.
//! assert!((engine.eval_scalar(0.0) - 1.0 / 3.0).abs() < 1e-12);
//! // A NaN input fires nothing: the fallback.
//! assert_eq!(engine.eval_scalar(f64::NAN), 0.0);
//! # Ok(())
//! # }
//! ```
//!
//! The [`paper_eta_regulator`] preset builds the 11-rule single-input
//! regulator of the switching gain of a fuzzy sliding-mode controller.

mod aggregate;
mod engine;
mod error;
mod membership;
mod paper;
mod regulator;
mod variable;

pub use aggregate::{Aggregate, Piece};
pub use engine::{AndOperator, Defuzzifier, Engine, Implication, InferenceConfig, Rule};
pub use error::{Allowed, FuzzyError};
pub use membership::{FuzzySet, Membership};
pub use paper::{
    INPUT_SET_NAMES, OUTPUT_SET_NAMES, PAPER_RULES, PaperEtaParams, PaperRegulator, paper_eta_regulator,
};
pub use regulator::Regulator;
pub use variable::LinguisticVariable;

/// Largest number of sets the output variable of an [`Engine`] may have
/// (the size of the stack buffers used during evaluation).
pub const MAX_OUTPUT_SETS: usize = 32;

/// Largest number of candidate kinks of one aggregated output set: the two
/// universe ends plus, per output set, up to four breakpoints and two clip
/// points of the min implication.
pub const MAX_BREAKPOINTS: usize = 2 + 6 * MAX_OUTPUT_SETS;
