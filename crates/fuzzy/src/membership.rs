//! Piecewise-linear membership functions and named fuzzy sets.

use crate::error::{Allowed, FuzzyError};

/// A piecewise-linear, continuous membership function μ: ℝ → [0, 1].
///
/// Every shape is *continuous*: coincident breakpoints never create a vertical
/// edge, they create a **shoulder**, i.e. the set stays at 1 forever on that
/// side.
///
/// | shape | μ(x) |
/// |---|---|
/// | `Triangle { a, b, c }` | 0 for x ≤ a, rises linearly to 1 at b, falls linearly to 0 at c, 0 for x ≥ c |
/// | `Triangle { a, a, c }` | left shoulder: 1 for x ≤ a, falls to 0 at c (same as `ZShape { a, b: c }`) |
/// | `Triangle { a, c, c }` | right shoulder: rises from 0 at a to 1 at c, 1 for x ≥ c (same as `SShape { a, b: c }`) |
/// | `Trapezoid { a, b, c, d }` | 0 for x ≤ a, rises to 1 at b, 1 on [b, c], falls to 0 at d; `a == b` / `c == d` are shoulders |
/// | `SShape { a, b }` | 0 for x ≤ a, rises linearly to 1 at b, 1 for x ≥ b |
/// | `ZShape { a, b }` | 1 for x ≤ a, falls linearly to 0 at b, 0 for x ≥ b |
///
/// Allowed parameters (checked by [`Membership::validate`] and therefore by
/// [`FuzzySet::new`]): all finite; `a ≤ b ≤ c` with `a < c` for a triangle,
/// `a ≤ b ≤ c ≤ d` with `a < d` for a trapezoid, `a < b` for the S and Z
/// shapes. A value of this enum that was built by hand without validation still
/// evaluates to a number in [0, 1], but the meaning is unspecified.
///
/// μ(NaN) is 0 for every shape.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Membership {
    /// Triangle with feet `a`, `c` and peak `b` (`a == b` or `b == c` make a shoulder).
    Triangle {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// Trapezoid with feet `a`, `d` and core `[b, c]` (`a == b` or `c == d` make a shoulder).
    Trapezoid {
        /// Left foot.
        a: f64,
        /// Left end of the core.
        b: f64,
        /// Right end of the core.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// Linear S shape: 0 below `a`, linear rise to 1 at `b`, 1 above.
    SShape {
        /// Where the rise starts (μ = 0).
        a: f64,
        /// Where the rise ends (μ = 1).
        b: f64,
    },
    /// Linear Z shape: 1 below `a`, linear fall to 0 at `b`, 0 above.
    ZShape {
        /// Where the fall starts (μ = 1).
        a: f64,
        /// Where the fall ends (μ = 0).
        b: f64,
    },
}

/// Rising edge from 0 at `a` to 1 at `b`, evaluated at `x < b`; `a == b` is a
/// shoulder (1 everywhere left of `b`).
#[inline]
fn rising(x: f64, a: f64, b: f64) -> f64 {
    if a == b {
        1.0
    } else if x <= a {
        0.0
    } else {
        (x - a) / (b - a)
    }
}

/// Falling edge from 1 at `c` to 0 at `d`, evaluated at `x > c`; `c == d` is a
/// shoulder (1 everywhere right of `c`).
#[inline]
fn falling(x: f64, c: f64, d: f64) -> f64 {
    if c == d {
        1.0
    } else if x >= d {
        0.0
    } else {
        (d - x) / (d - c)
    }
}

impl Membership {
    /// Degree of membership μ(x) ∈ [0, 1]; 0 for NaN.
    #[inline]
    #[must_use]
    pub fn mu(&self, x: f64) -> f64 {
        if x.is_nan() {
            return 0.0;
        }
        match *self {
            Membership::Triangle { a, b, c } => {
                if x < b {
                    rising(x, a, b)
                } else if x > b {
                    falling(x, b, c)
                } else {
                    1.0
                }
            }
            Membership::Trapezoid { a, b, c, d } => {
                if x < b {
                    rising(x, a, b)
                } else if x > c {
                    falling(x, c, d)
                } else {
                    1.0
                }
            }
            Membership::SShape { a, b } => {
                if x >= b {
                    1.0
                } else {
                    rising(x, a, b)
                }
            }
            Membership::ZShape { a, b } => {
                if x <= a {
                    1.0
                } else {
                    falling(x, a, b)
                }
            }
        }
    }

    /// Checks the parameters (see the type-level documentation); `set` names
    /// the set in the error.
    ///
    /// # Errors
    /// [`FuzzyError::InvalidBreakpoint`] for the first offending parameter.
    pub fn validate(&self, set: &str) -> Result<(), FuzzyError> {
        let bad = |param: &'static str, value: f64, allowed: Allowed| FuzzyError::InvalidBreakpoint {
            set: set.to_owned(),
            param,
            value,
            allowed,
        };
        let (names, values): (&[&'static str], [f64; 4]) = match *self {
            Membership::Triangle { a, b, c } => (&["a", "b", "c"], [a, b, c, 0.0]),
            Membership::Trapezoid { a, b, c, d } => (&["a", "b", "c", "d"], [a, b, c, d]),
            Membership::SShape { a, b } | Membership::ZShape { a, b } => (&["a", "b"], [a, b, 0.0, 0.0]),
        };
        let n = names.len();
        for i in 0..n {
            if !values[i].is_finite() {
                return Err(bad(names[i], values[i], Allowed::Finite));
            }
        }
        // S and Z shapes need a strict rise; the others only need order, with
        // the first and last breakpoints distinct.
        let strict = matches!(self, Membership::SShape { .. } | Membership::ZShape { .. });
        for i in 1..n {
            let (prev, cur) = (values[i - 1], values[i]);
            if strict {
                if cur <= prev {
                    return Err(bad(
                        names[i],
                        cur,
                        Allowed::GreaterThan { param: names[i - 1], value: prev },
                    ));
                }
            } else if cur < prev {
                return Err(bad(names[i], cur, Allowed::AtLeast { param: names[i - 1], value: prev }));
            }
        }
        if values[n - 1] <= values[0] {
            return Err(bad(
                names[n - 1],
                values[n - 1],
                Allowed::GreaterThan { param: names[0], value: values[0] },
            ));
        }
        Ok(())
    }

    /// The breakpoints (kinks) of μ, ascending; only the first `len` entries
    /// of the array are meaningful.
    #[inline]
    pub(crate) fn breakpoints(&self) -> ([f64; 4], usize) {
        match *self {
            Membership::Triangle { a, b, c } => ([a, b, c, 0.0], 3),
            Membership::Trapezoid { a, b, c, d } => ([a, b, c, d], 4),
            Membership::SShape { a, b } | Membership::ZShape { a, b } => ([a, b, 0.0, 0.0], 2),
        }
    }

    /// The points where μ crosses the level `w` (0 < w < 1) on a sloped
    /// edge: at most one on the rising edge and one on the falling edge.
    #[inline]
    pub(crate) fn level_points(&self, w: f64) -> ([f64; 2], usize) {
        // (foot, top) of the rising edge and (top, foot) of the falling edge;
        // a shoulder has no sloped edge on its side.
        let (rise, fall) = match *self {
            Membership::Triangle { a, b, c } => ((a, b), (b, c)),
            Membership::Trapezoid { a, b, c, d } => ((a, b), (c, d)),
            Membership::SShape { a, b } => ((a, b), (b, b)),
            Membership::ZShape { a, b } => ((a, a), (a, b)),
        };
        let mut out = [0.0; 2];
        let mut n = 0;
        if rise.0 < rise.1 {
            out[n] = rise.0 + w * (rise.1 - rise.0);
            n += 1;
        }
        if fall.0 < fall.1 {
            out[n] = fall.1 - w * (fall.1 - fall.0);
            n += 1;
        }
        (out, n)
    }

    /// The open support `(lo, hi)` = {x : μ(x) > 0} (may be infinite).
    pub(crate) fn support(&self) -> (f64, f64) {
        let (bp, n) = self.breakpoints();
        let (first, last) = (bp[0], bp[n - 1]);
        match *self {
            Membership::Triangle { a, b, c } => {
                (if a == b { f64::NEG_INFINITY } else { first }, if b == c { f64::INFINITY } else { last })
            }
            Membership::Trapezoid { a, b, c, d } => {
                (if a == b { f64::NEG_INFINITY } else { first }, if c == d { f64::INFINITY } else { last })
            }
            Membership::SShape { .. } => (first, f64::INFINITY),
            Membership::ZShape { .. } => (f64::NEG_INFINITY, last),
        }
    }

    /// The core {x : μ(x) = 1} as a closed interval (may be infinite).
    pub(crate) fn core(&self) -> (f64, f64) {
        match *self {
            Membership::Triangle { a, b, c } => {
                (if a == b { f64::NEG_INFINITY } else { b }, if b == c { f64::INFINITY } else { b })
            }
            Membership::Trapezoid { a, b, c, d } => {
                (if a == b { f64::NEG_INFINITY } else { b }, if c == d { f64::INFINITY } else { c })
            }
            Membership::SShape { b, .. } => (b, f64::INFINITY),
            Membership::ZShape { a, .. } => (f64::NEG_INFINITY, a),
        }
    }

    /// sup of μ over the closed interval `[lo, hi]` (μ is quasi-concave, so
    /// away from the core the supremum sits at the end nearer the core).
    pub(crate) fn peak_on(&self, lo: f64, hi: f64) -> f64 {
        let (clo, chi) = self.core();
        if clo <= hi && chi >= lo { 1.0 } else { self.mu(lo).max(self.mu(hi)) }
    }
}

/// A named, validated fuzzy set.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawFuzzySet", into = "RawFuzzySet"))]
pub struct FuzzySet {
    name: String,
    membership: Membership,
}

impl FuzzySet {
    /// A named set with the membership function `membership`.
    ///
    /// # Errors
    /// [`FuzzyError::InvalidBreakpoint`] when the breakpoints are non-finite or
    /// out of order (see [`Membership`]).
    pub fn new(name: impl Into<String>, membership: Membership) -> Result<Self, FuzzyError> {
        let name = name.into();
        membership.validate(&name)?;
        Ok(Self { name, membership })
    }

    /// The set's name (e.g. `"PS"`).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The set's membership function.
    #[must_use]
    pub fn membership(&self) -> &Membership {
        &self.membership
    }

    /// μ(x), see [`Membership::mu`].
    #[inline]
    #[must_use]
    pub fn mu(&self, x: f64) -> f64 {
        self.membership.mu(x)
    }
}

/// Unvalidated serde image of [`FuzzySet`].
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct RawFuzzySet {
    name: String,
    membership: Membership,
}

#[cfg(feature = "serde")]
impl TryFrom<RawFuzzySet> for FuzzySet {
    type Error = FuzzyError;
    fn try_from(raw: RawFuzzySet) -> Result<Self, FuzzyError> {
        FuzzySet::new(raw.name, raw.membership)
    }
}

#[cfg(feature = "serde")]
impl From<FuzzySet> for RawFuzzySet {
    fn from(set: FuzzySet) -> Self {
        RawFuzzySet { name: set.name, membership: set.membership }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-15;

    #[test]
    fn triangle_values() {
        let m = Membership::Triangle { a: 0.0, b: 1.0, c: 3.0 };
        for (x, want) in [(-1.0, 0.0), (0.0, 0.0), (0.5, 0.5), (1.0, 1.0), (2.0, 0.5), (3.0, 0.0), (9.0, 0.0)]
        {
            assert!((m.mu(x) - want).abs() < EPS, "mu({x}) = {} != {want}", m.mu(x));
        }
        assert_eq!(m.mu(f64::NAN), 0.0);
    }

    #[test]
    fn shoulders_saturate() {
        let left = Membership::Triangle { a: 0.0, b: 0.0, c: 0.2 };
        assert_eq!(left.mu(-5.0), 1.0);
        assert_eq!(left.mu(0.0), 1.0);
        assert!((left.mu(0.1) - 0.5).abs() < EPS);
        assert_eq!(left.mu(0.2), 0.0);
        let right = Membership::Triangle { a: 0.8, b: 1.0, c: 1.0 };
        assert_eq!(right.mu(0.8), 0.0);
        assert!((right.mu(0.9) - 0.5).abs() < EPS);
        assert_eq!(right.mu(7.0), 1.0);
        let z = Membership::ZShape { a: 0.0, b: 0.2 };
        let s = Membership::SShape { a: 0.8, b: 1.0 };
        for i in -10..=30 {
            let x = f64::from(i) * 0.05;
            assert_eq!(left.mu(x), z.mu(x), "x = {x}");
            assert_eq!(right.mu(x), s.mu(x), "x = {x}");
        }
        assert_eq!(s.mu(f64::INFINITY), 1.0);
        assert_eq!(s.mu(f64::NEG_INFINITY), 0.0);
        assert_eq!(z.mu(f64::NEG_INFINITY), 1.0);
    }

    #[test]
    fn trapezoid_values() {
        let m = Membership::Trapezoid { a: 0.0, b: 1.0, c: 2.0, d: 4.0 };
        for (x, want) in [(-1.0, 0.0), (0.5, 0.5), (1.0, 1.0), (1.5, 1.0), (2.0, 1.0), (3.0, 0.5), (4.0, 0.0)]
        {
            assert!((m.mu(x) - want).abs() < EPS, "mu({x})");
        }
        let sh = Membership::Trapezoid { a: 1.0, b: 1.0, c: 2.0, d: 2.0 };
        assert_eq!(sh.mu(-100.0), 1.0);
        assert_eq!(sh.mu(100.0), 1.0);
    }

    #[test]
    fn level_points_hit_the_level() {
        let shapes = [
            Membership::Triangle { a: 0.0, b: 1.0, c: 3.0 },
            Membership::Triangle { a: 0.0, b: 0.0, c: 3.0 },
            Membership::Trapezoid { a: -1.0, b: 1.0, c: 2.0, d: 4.0 },
            Membership::SShape { a: 0.5, b: 1.5 },
            Membership::ZShape { a: 0.5, b: 1.5 },
        ];
        for m in shapes {
            for w in [0.1, 0.5, 0.9] {
                let (p, n) = m.level_points(w);
                assert!(n >= 1);
                for &x in &p[..n] {
                    assert!((m.mu(x) - w).abs() < 1e-12, "{m:?} at level {w}: mu({x}) = {}", m.mu(x));
                }
            }
        }
    }

    #[test]
    fn validation() {
        assert!(Membership::Triangle { a: 0.0, b: 0.0, c: 1.0 }.validate("t").is_ok());
        assert!(Membership::Triangle { a: 0.0, b: 1.0, c: 1.0 }.validate("t").is_ok());
        assert_eq!(
            Membership::Triangle { a: 0.0, b: 2.0, c: 1.0 }.validate("t"),
            Err(FuzzyError::InvalidBreakpoint {
                set: "t".into(),
                param: "c",
                value: 1.0,
                allowed: Allowed::AtLeast { param: "b", value: 2.0 }
            })
        );
        assert_eq!(
            Membership::Triangle { a: 1.0, b: 1.0, c: 1.0 }.validate("t"),
            Err(FuzzyError::InvalidBreakpoint {
                set: "t".into(),
                param: "c",
                value: 1.0,
                allowed: Allowed::GreaterThan { param: "a", value: 1.0 }
            })
        );
        assert!(matches!(
            Membership::SShape { a: 1.0, b: 1.0 }.validate("s"),
            Err(FuzzyError::InvalidBreakpoint {
                param: "b",
                allowed: Allowed::GreaterThan { param: "a", .. },
                ..
            })
        ));
        assert!(matches!(
            Membership::Trapezoid { a: 0.0, b: f64::NAN, c: 1.0, d: 2.0 }.validate("p"),
            Err(FuzzyError::InvalidBreakpoint { param: "b", allowed: Allowed::Finite, .. })
        ));
    }

    #[test]
    fn peak_on_interval() {
        let m = Membership::Triangle { a: 0.0, b: 1.0, c: 2.0 };
        assert_eq!(m.peak_on(0.0, 5.0), 1.0);
        assert!((m.peak_on(1.5, 5.0) - 0.5).abs() < EPS);
        assert!((m.peak_on(-3.0, 0.25) - 0.25).abs() < EPS);
    }
}
