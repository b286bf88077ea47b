//! Linguistic variables: named fuzzy sets over a universe of discourse.

use crate::error::FuzzyError;
use crate::membership::{FuzzySet, Membership};

/// A linguistic variable: a name, a finite universe of discourse `[lo, hi]`
/// and a list of named fuzzy sets (the linguistic terms).
///
/// The universe plays a different role on each side of a rule base:
///
/// * for an **input** variable it is informative only: inputs outside
///   `[lo, hi]` are evaluated as they are (not clamped), so a set with a
///   shoulder (e.g. [`Membership::SShape`]) keeps its value beyond the
///   universe;
/// * for the **output** variable it is the interval on which the aggregated
///   output set is built and defuzzified: every output set is clipped to
///   `[lo, hi]`, and each must have some area inside it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawVariable", into = "RawVariable"))]
pub struct LinguisticVariable {
    name: String,
    lo: f64,
    hi: f64,
    sets: Vec<FuzzySet>,
}

impl LinguisticVariable {
    /// A variable named `name` over `[lo, hi]` with the terms `sets`.
    ///
    /// # Errors
    /// [`FuzzyError::InvalidUniverse`] unless `lo < hi` are both finite,
    /// [`FuzzyError::NoSets`] for an empty `sets`, [`FuzzyError::DuplicateSet`]
    /// when two sets share a name.
    pub fn new(name: impl Into<String>, lo: f64, hi: f64, sets: Vec<FuzzySet>) -> Result<Self, FuzzyError> {
        let name = name.into();
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(FuzzyError::InvalidUniverse { variable: name, lo, hi });
        }
        if sets.is_empty() {
            return Err(FuzzyError::NoSets { variable: name });
        }
        for (i, s) in sets.iter().enumerate() {
            if sets[..i].iter().any(|t| t.name() == s.name()) {
                return Err(FuzzyError::DuplicateSet { variable: name, set: s.name().to_owned() });
            }
        }
        Ok(Self { name, lo, hi, sets })
    }

    /// Convenience constructor from `(name, membership)` pairs, each validated
    /// as by [`FuzzySet::new`].
    ///
    /// # Errors
    /// As [`FuzzySet::new`] and [`LinguisticVariable::new`].
    pub fn from_memberships<'a>(
        name: impl Into<String>,
        lo: f64,
        hi: f64,
        sets: impl IntoIterator<Item = (&'a str, Membership)>,
    ) -> Result<Self, FuzzyError> {
        let sets = sets.into_iter().map(|(n, m)| FuzzySet::new(n, m)).collect::<Result<Vec<_>, _>>()?;
        Self::new(name, lo, hi, sets)
    }

    /// The variable's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The universe of discourse `(lo, hi)`.
    #[must_use]
    pub fn universe(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// The fuzzy sets, in the order given at construction.
    #[must_use]
    pub fn sets(&self) -> &[FuzzySet] {
        &self.sets
    }

    /// Index of the set named `set`.
    ///
    /// # Errors
    /// [`FuzzyError::UnknownSet`] when there is none.
    pub fn index_of(&self, set: &str) -> Result<usize, FuzzyError> {
        self.sets
            .iter()
            .position(|s| s.name() == set)
            .ok_or_else(|| FuzzyError::UnknownSet { variable: self.name.clone(), set: set.to_owned() })
    }

    /// Degree of membership of `x` in every set, in order (allocates; meant for
    /// inspection, not for the hot path).
    #[must_use]
    pub fn fuzzify(&self, x: f64) -> Vec<f64> {
        self.sets.iter().map(|s| s.mu(x)).collect()
    }
}

/// Unvalidated serde image of [`LinguisticVariable`].
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct RawVariable {
    name: String,
    lo: f64,
    hi: f64,
    sets: Vec<FuzzySet>,
}

#[cfg(feature = "serde")]
impl TryFrom<RawVariable> for LinguisticVariable {
    type Error = FuzzyError;
    fn try_from(raw: RawVariable) -> Result<Self, FuzzyError> {
        LinguisticVariable::new(raw.name, raw.lo, raw.hi, raw.sets)
    }
}

#[cfg(feature = "serde")]
impl From<LinguisticVariable> for RawVariable {
    fn from(v: LinguisticVariable) -> Self {
        RawVariable { name: v.name, lo: v.lo, hi: v.hi, sets: v.sets }
    }
}
