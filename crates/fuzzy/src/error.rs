//! The error type returned by every fallible constructor of the crate.

use std::fmt;

/// What a rejected value would have had to satisfy.
///
/// Carried by [`FuzzyError`] so that a caller can report (or fix) a bad
/// parameter without parsing the error message.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Allowed {
    /// Any finite number (not NaN, not ±∞).
    Finite,
    /// A number greater than or equal to the parameter `param`, whose value is `value`.
    AtLeast {
        /// Name of the parameter that bounds the rejected one from below.
        param: &'static str,
        /// Value of that parameter.
        value: f64,
    },
    /// A number strictly greater than the parameter `param`, whose value is `value`.
    GreaterThan {
        /// Name of the parameter that bounds the rejected one from below.
        param: &'static str,
        /// Value of that parameter.
        value: f64,
    },
    /// A finite number strictly greater than zero.
    Positive,
}

impl fmt::Display for Allowed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Allowed::Finite => f.write_str("a finite number"),
            Allowed::AtLeast { param, value } => write!(f, "a number >= `{param}` (= {value})"),
            Allowed::GreaterThan { param, value } => write!(f, "a number > `{param}` (= {value})"),
            Allowed::Positive => f.write_str("a finite number > 0"),
        }
    }
}

/// Everything that can be wrong with a fuzzy system at construction time.
///
/// Evaluation of a constructed [`Engine`](crate::Engine) never fails, so this
/// type only appears in constructors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FuzzyError {
    /// A breakpoint of a membership function is non-finite or out of order.
    #[error("fuzzy set `{set}`: parameter `{param}` = {value} is not allowed; expected {allowed}")]
    InvalidBreakpoint {
        /// Name of the fuzzy set.
        set: String,
        /// Name of the offending breakpoint (`"a"`, `"b"`, `"c"` or `"d"`).
        param: &'static str,
        /// Its value.
        value: f64,
        /// What it would have had to be.
        allowed: Allowed,
    },
    /// The universe of discourse `[lo, hi]` of a variable is not a finite,
    /// non-empty interval.
    #[error("variable `{variable}`: universe [{lo}, {hi}] must be finite with lo < hi")]
    InvalidUniverse {
        /// Name of the variable.
        variable: String,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A variable was given no fuzzy sets.
    #[error("variable `{variable}` has no fuzzy sets")]
    NoSets {
        /// Name of the variable.
        variable: String,
    },
    /// Two sets of one variable share a name.
    #[error("variable `{variable}`: duplicate fuzzy set name `{set}`")]
    DuplicateSet {
        /// Name of the variable.
        variable: String,
        /// The repeated set name.
        set: String,
    },
    /// An output set has no area inside the output universe, so it could never
    /// contribute to the defuzzified value.
    #[error("output variable `{variable}`: set `{set}` has no support inside the universe [{lo}, {hi}]")]
    SetOutsideUniverse {
        /// Name of the output variable.
        variable: String,
        /// Name of the set.
        set: String,
        /// Lower end of the universe.
        lo: f64,
        /// Upper end of the universe.
        hi: f64,
    },
    /// The output variable has more sets than the fixed-capacity evaluation
    /// buffers can hold (see [`MAX_OUTPUT_SETS`](crate::MAX_OUTPUT_SETS)).
    #[error("output variable `{variable}` has {count} sets; at most {max} are supported")]
    TooManyOutputSets {
        /// Name of the output variable.
        variable: String,
        /// Number of sets given.
        count: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A rule refers to a set name that the variable does not have.
    #[error("variable `{variable}` has no fuzzy set named `{set}`")]
    UnknownSet {
        /// Name of the variable.
        variable: String,
        /// The name that was not found.
        set: String,
    },
    /// A rule refers to a set index that the variable does not have.
    #[error("rule {rule}: variable `{variable}` has {count} sets, index {index} is out of range")]
    SetIndexOutOfRange {
        /// Index of the rule in the rule base.
        rule: usize,
        /// Name of the variable.
        variable: String,
        /// The offending index.
        index: usize,
        /// Number of sets of the variable.
        count: usize,
    },
    /// A rule has no antecedent clause (every input is "don't care").
    #[error("rule {rule} has no antecedent clause")]
    EmptyAntecedent {
        /// Index of the rule in the rule base.
        rule: usize,
    },
    /// The rule base is empty.
    #[error("the rule base is empty")]
    NoRules,
    /// A scalar parameter (of the inference configuration or of a preset) is
    /// not allowed.
    #[error("parameter `{param}`{} = {value} is not allowed; expected {allowed}", index.map(|i| format!("[{i}]")).unwrap_or_default())]
    InvalidParameter {
        /// Name of the parameter.
        param: &'static str,
        /// Index inside the parameter, when it is an array.
        index: Option<usize>,
        /// Its value.
        value: f64,
        /// What it would have had to be.
        allowed: Allowed,
    },
}
