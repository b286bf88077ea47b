//! A ready-made single-input regulator for the switching gain η of a
//! fuzzy sliding-mode controller (Takhmar et al., 2013, section 5 and
//! Table 1): input the sliding variable `s`, output a normalised gain
//! `η ∈ [0, 1]` that grows with the distance `|s|` from the sliding surface.

use crate::engine::{Engine, InferenceConfig, Rule};
use crate::error::{Allowed, FuzzyError};
use crate::membership::{FuzzySet, Membership};
use crate::variable::LinguisticVariable;

/// Names of the 11 input sets, from most negative to most positive.
pub const INPUT_SET_NAMES: [&str; 11] = ["NBB", "NB", "NM", "NS", "NSS", "Z", "PSS", "PS", "PM", "PB", "PBB"];

/// Names of the 6 output sets, from smallest to largest.
pub const OUTPUT_SET_NAMES: [&str; 6] = ["Z", "PSS", "PS", "PM", "PB", "PBB"];

/// The 11 rules of Table 1, `IF s is A THEN η is B`, as `(A, B)`: symmetric in
/// the sign of `s`.
pub const PAPER_RULES: [(&str, &str); 11] = [
    ("NBB", "PBB"),
    ("NB", "PB"),
    ("NM", "PM"),
    ("NS", "PS"),
    ("NSS", "PSS"),
    ("Z", "Z"),
    ("PSS", "PSS"),
    ("PS", "PS"),
    ("PM", "PM"),
    ("PB", "PB"),
    ("PBB", "PBB"),
];

/// Placement of the sets of [`paper_eta_regulator`].
///
/// The [`Default`] is the evenly spaced layout:
///
/// * input centres, in units of φ, `−1, −0.8, …, 0.8, 1` (`k · 0.2`,
///   k = −5 … 5). NB … PB (indices 1 … 9) are triangles peaked at their
///   centre with their feet at the neighbours' centres; NBB is the linear
///   Z shape that is 1 up to its centre (−1) and 0 from NB's centre (−0.8)
///   on; PBB is the mirror linear S shape (0 up to 0.8, 1 from 1 on);
/// * output centres `0, 0.2, 0.4, 0.6, 0.8, 1` on the universe `[0, 1]`,
///   triangles with feet at the neighbours' centres; Z and PBB are
///   half-triangles (shoulder triangles cut by the universe ends);
/// * φ = 1 (the input is `s / φ`), fallback 0.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PaperEtaParams {
    /// Centres of NBB, NB, NM, NS, NSS, Z, PSS, PS, PM, PB, PBB in units of
    /// φ; strictly increasing. For NBB and PBB, the point where the shoulder
    /// reaches 1.
    pub input_centres: [f64; 11],
    /// Centres of the output sets Z, PSS, PS, PM, PB, PBB; strictly
    /// increasing. The first and last are also the ends of the output universe.
    pub output_centres: [f64; 6],
    /// Boundary-layer thickness φ > 0: the input sets are scaled by it, so the
    /// engine takes `s` itself.
    pub phi: f64,
    /// Output when no rule fires (only possible for a NaN input, since the
    /// shoulders cover the whole line).
    pub fallback: f64,
    /// Make the output set Z a full triangle centred on the first output
    /// centre (its left foot mirrored below it, the output universe extended
    /// to there) instead of the half-triangle cut by the universe: then
    /// `η̂(0)` equals that centre (0 by default) and the regulated gain
    /// vanishes on the sliding surface. Off by default (the paper's sets give
    /// `η̂(0) = 0.0667`); a variant to test the paper's "elimination" as
    /// intended.
    #[cfg_attr(feature = "serde", serde(default))]
    pub symmetric_zero: bool,
}

impl Default for PaperEtaParams {
    fn default() -> Self {
        Self {
            input_centres: [-1.0, -0.8, -0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
            output_centres: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
            phi: 1.0,
            fallback: 0.0,
            symmetric_zero: false,
        }
    }
}

impl PaperEtaParams {
    /// Evenly spaced input centres `k · step` (k = −5 … 5, in units of φ;
    /// the shoulders reach 1 at `±5 step`), other fields as in the default.
    #[must_use]
    pub fn evenly_spaced(step: f64) -> Self {
        let mut input_centres = [0.0; 11];
        for (k, c) in (-5_i32..=5).zip(input_centres.iter_mut()) {
            *c = f64::from(k) * step;
        }
        Self { input_centres, ..Self::default() }
    }

    fn validate(&self) -> Result<(), FuzzyError> {
        if !(self.phi.is_finite() && self.phi > 0.0) {
            return Err(FuzzyError::InvalidParameter {
                param: "phi",
                index: None,
                value: self.phi,
                allowed: Allowed::Positive,
            });
        }
        increasing("input_centres", &self.input_centres)?;
        increasing("output_centres", &self.output_centres)
    }
}

fn increasing(param: &'static str, c: &[f64]) -> Result<(), FuzzyError> {
    for (i, &v) in c.iter().enumerate() {
        let allowed = if !v.is_finite() {
            Allowed::Finite
        } else if i > 0 && v <= c[i - 1] {
            Allowed::GreaterThan { param: "the previous centre", value: c[i - 1] }
        } else {
            continue;
        };
        return Err(FuzzyError::InvalidParameter { param, index: Some(i), value: v, allowed });
    }
    Ok(())
}

/// The η regulator of the paper: one input `s` with the sets
/// [`INPUT_SET_NAMES`], one output `η` with the sets [`OUTPUT_SET_NAMES`],
/// the rules [`PAPER_RULES`], product implication, max aggregation and
/// centroid defuzzification ("inference system using product max").
///
/// With the default parameters η is even in `s`, non-decreasing in `|s|`,
/// η(0) = 0.2/3 (centroid of the Z half-triangle) and η(s) = 1 − 0.2/3 for
/// `|s| ≥ φ` (centroid of the PBB half-triangle).
///
/// # Errors
/// [`FuzzyError::InvalidParameter`] when φ is not positive or the centres are
/// not finite and strictly increasing.
pub fn paper_eta_regulator(params: PaperEtaParams) -> Result<Engine<1>, FuzzyError> {
    params.validate()?;
    let c = params.input_centres.map(|v| v * params.phi);
    let mut input_sets = Vec::with_capacity(11);
    for (i, name) in INPUT_SET_NAMES.iter().enumerate() {
        let m = match i {
            0 => Membership::ZShape { a: c[0], b: c[1] },
            10 => Membership::SShape { a: c[9], b: c[10] },
            _ => Membership::Triangle { a: c[i - 1], b: c[i], c: c[i + 1] },
        };
        input_sets.push(FuzzySet::new(*name, m)?);
    }
    let o = params.output_centres;
    let mut output_sets = Vec::with_capacity(6);
    for (i, name) in OUTPUT_SET_NAMES.iter().enumerate() {
        let m = match i {
            0 if params.symmetric_zero => Membership::Triangle { a: 2.0 * o[0] - o[1], b: o[0], c: o[1] },
            0 => Membership::Triangle { a: o[0], b: o[0], c: o[1] },
            5 => Membership::Triangle { a: o[4], b: o[5], c: o[5] },
            _ => Membership::Triangle { a: o[i - 1], b: o[i], c: o[i + 1] },
        };
        output_sets.push(FuzzySet::new(*name, m)?);
    }
    let input = LinguisticVariable::new("s", c[0], c[10], input_sets)?;
    let lo = if params.symmetric_zero { 2.0 * o[0] - o[1] } else { o[0] };
    let output = LinguisticVariable::new("eta", lo, o[5], output_sets)?;
    let rules = PAPER_RULES
        .iter()
        .map(|&(a, b)| Ok(Rule::siso(input.index_of(a)?, output.index_of(b)?)))
        .collect::<Result<Vec<_>, FuzzyError>>()?;
    Engine::new([input], output, rules, InferenceConfig::product_max(params.fallback))
}

/// The paper's regulator evaluated in closed form: the same result as
/// [`paper_eta_regulator`] (to rounding), about ten times cheaper.
///
/// It uses the structure the regulator always has: at most two adjacent
/// input sets fire, with memberships summing to one, and Table 1 sends them
/// to two adjacent output triangles. The aggregate `max(w₁T_a, w₂T_b)` is
/// then at most five linear pieces (the two scaled edges cross once between
/// the peaks), integrated exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRegulator {
    c: [f64; 11],
    o: [f64; 6],
    fallback: f64,
    symmetric_zero: bool,
}

impl PaperRegulator {
    /// Validates the parameters as [`paper_eta_regulator`] does.
    ///
    /// # Errors
    /// As [`paper_eta_regulator`].
    pub fn new(params: PaperEtaParams) -> Result<Self, FuzzyError> {
        params.validate()?;
        Ok(PaperRegulator {
            c: params.input_centres.map(|v| v * params.phi),
            o: params.output_centres,
            fallback: params.fallback,
            symmetric_zero: params.symmetric_zero,
        })
    }

    /// `η(s)`: centroid of the aggregated output. Allocation-free.
    #[must_use]
    pub fn eval(&self, s: f64) -> f64 {
        if s.is_nan() {
            return self.fallback;
        }
        let c = &self.c;
        // firing input sets k, k + 1 with weights (1 − u, u)
        let (k, u) = if s <= c[0] {
            (0, 0.0)
        } else if s >= c[10] {
            (9, 1.0)
        } else {
            let k = c[1..10].partition_point(|&x| x <= s);
            (k, (s - c[k]) / (c[k + 1] - c[k]))
        };
        // Table 1: input set i → output set |i − 5|
        let (ja, jb) = ((k as i32 - 5).unsigned_abs() as usize, (k as i32 - 4).unsigned_abs() as usize);
        let (lo, hi, w_lo, w_hi) = if ja < jb { (ja, jb, 1.0 - u, u) } else { (jb, ja, u, 1.0 - u) };
        let o = &self.o;
        let (mut area, mut moment) = (0.0, 0.0);
        let mut piece = |x0: f64, y0: f64, x1: f64, y1: f64| {
            let h = x1 - x0;
            area += 0.5 * h * (y0 + y1);
            moment += h / 6.0 * (y0 * (2.0 * x0 + x1) + y1 * (x0 + 2.0 * x1));
        };
        if lo > 0 {
            piece(o[lo - 1], 0.0, o[lo], w_lo);
        } else if self.symmetric_zero {
            piece(2.0 * o[0] - o[1], 0.0, o[0], w_lo);
        }
        if w_lo > 0.0 && w_hi > 0.0 {
            let f = w_lo / (w_lo + w_hi);
            let (x, y) = (o[lo] + f * (o[hi] - o[lo]), w_lo * w_hi / (w_lo + w_hi));
            piece(o[lo], w_lo, x, y);
            piece(x, y, o[hi], w_hi);
        } else {
            piece(o[lo], w_lo, o[hi], w_hi);
        }
        if hi < 5 {
            piece(o[hi], w_hi, o[hi + 1], 0.0);
        }
        if area > 0.0 { moment / area } else { self.fallback }
    }
}
