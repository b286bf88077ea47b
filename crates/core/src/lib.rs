//! Shared vocabulary of the `biped` workspace.
//!
//! This crate is deliberately tiny and knows nothing about a particular robot:
//! it holds the names every other crate agrees on ([`Side`], [`Phase`]), the
//! planar geometry helpers of the sagittal model ([`e`], [`e_perp`],
//! [`cross`]), angle wrapping, and the [`Validate`] contract through which
//! parameter structs report a non-physical value ([`ParamError`]).
//!
//! Conventions (see `docs/conventions.md` in the repository): world axes x
//! forward and z up, every angle counter-clockwise in the x–z plane from +x
//! toward +z, `e(a) = (cos a, sin a)`.

pub mod dynamics;
pub mod linalg;

pub use dynamics::{Dynamics, DynamicsTerms};

use nalgebra::Vector2;
use std::f64::consts::{PI, TAU};
use std::fmt;

/// Which physical leg a role (stance, swing) is played by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Side {
    /// The left leg.
    Left,
    /// The right leg.
    Right,
}

impl Side {
    /// The other leg.
    #[must_use]
    pub fn other(self) -> Self {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::Left => "left",
            Side::Right => "right",
        })
    }
}

/// Phase of the gait cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Phase {
    /// Single support: one foot flat on the ground, six coordinates.
    Ssp,
    /// Double support: rear foot on its toe, front foot on its heel, seven
    /// coordinates with two holonomic constraints.
    Dsp,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Ssp => "ssp",
            Phase::Dsp => "dsp",
        })
    }
}

/// Unit vector at angle `a`: `(cos a, sin a)`.
#[inline]
#[must_use]
pub fn e(a: f64) -> Vector2<f64> {
    let (s, c) = a.sin_cos();
    Vector2::new(c, s)
}

/// Unit vector at angle `a + π/2`: `(−sin a, cos a)`, the derivative of
/// [`e`] with respect to `a`.
#[inline]
#[must_use]
pub fn e_perp(a: f64) -> Vector2<f64> {
    let (s, c) = a.sin_cos();
    Vector2::new(-s, c)
}

/// Planar cross product `a_x b_z − a_z b_x`: the counter-clockwise moment of
/// force `b` applied at lever arm `a`.
#[inline]
#[must_use]
pub fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `a + 2πk` for the integer `k` that puts the result in `[center − π, center + π)`.
#[inline]
#[must_use]
pub fn wrap_near(a: f64, center: f64) -> f64 {
    let d = (a - center + PI).rem_euclid(TAU) - PI;
    center + d
}

/// A parameter value that is not allowed, located by its field path.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Dotted path of the field, e.g. `left.thigh.length`.
    pub field: String,
    /// The offending value, as written.
    pub value: String,
    /// What is allowed, e.g. `> 0`.
    pub allowed: String,
}

impl ParamError {
    /// Builds an error for `field` holding `value`, which must satisfy `allowed`.
    pub fn new(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }

    /// Prefixes the field path with `parent.`.
    #[must_use]
    pub fn within(mut self, parent: &str) -> Self {
        self.field =
            if self.field.is_empty() { parent.to_owned() } else { format!("{parent}.{}", self.field) };
        self
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field `{}` = {}: allowed {}", self.field, self.value, self.allowed)
    }
}

impl std::error::Error for ParamError {}

/// A parameter struct that can check its own values.
pub trait Validate {
    /// Returns the first non-physical or inconsistent value found.
    fn validate(&self) -> Result<(), ParamError>;
}

/// A number as a message shows it: plain (`0.5`, `100`), or in exponent
/// form beyond 1e16 and below 1e-5 (`1e308`, `1e-300`, not 309 digits).
#[must_use]
pub fn format_value(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-5..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, format_value(value), "a finite value > 0"))
    }
}

/// Checks that `value` is finite and not negative.
pub fn check_non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, format_value(value), "a finite value >= 0"))
    }
}

/// Checks that `value` lies in the closed interval `[lo, hi]`.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format_value(value),
            format!("a finite value in [{}, {}]", format_value(lo), format_value(hi)),
        ))
    }
}

/// A request for more work or memory than a documented resource limit
/// allows, refused before anything is allocated.
///
/// Its message names the quantity, the amount requested, the limit (and the
/// constant that holds it) and how to get under it, e.g. `3.5e9 control
/// samples per run exceed the limit of 4000000 (biped_study::MAX_SAMPLES_PER_RUN,
/// fixed): lower `cycles` or raise `settings.control_dt``.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitExceeded {
    /// What is counted, e.g. `plan samples`.
    pub what: String,
    /// The amount requested (a float: it may not fit any integer type).
    pub requested: f64,
    /// The largest amount allowed.
    pub limit: u64,
    /// The constant holding the limit, e.g. `biped_gait::MAX_CYCLES`.
    pub name: &'static str,
    /// How to stay within it: the flag or field to change.
    pub remedy: String,
}

impl LimitExceeded {
    /// Checks `requested <= limit` (a NaN request is refused too).
    pub fn check(
        what: &str,
        requested: f64,
        limit: u64,
        name: &'static str,
        remedy: impl FnOnce() -> String,
    ) -> Result<(), LimitExceeded> {
        if requested <= limit as f64 {
            Ok(())
        } else {
            Err(LimitExceeded { what: what.to_owned(), requested, limit, name, remedy: remedy() })
        }
    }
}

impl fmt::Display for LimitExceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.requested;
        if r.is_finite() && r.abs() < 1e15 {
            write!(f, "{:.0}", r.ceil())?;
        } else {
            write!(f, "{r:e}")?;
        }
        write!(
            f,
            " {} exceed the limit of {} ({}, fixed at build time): {}",
            self.what, self.limit, self.name, self.remedy
        )
    }
}

impl std::error::Error for LimitExceeded {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_near_puts_angle_in_window() {
        for &(a, c) in &[(7.0, 0.0), (-7.0, PI), (3.0 * PI, PI / 2.0), (0.1, 0.0)] {
            let w = wrap_near(a, c);
            assert!(w >= c - PI && w < c + PI, "{a} near {c} gave {w}");
            let k = (w - a) / TAU;
            assert!((k - k.round()).abs() < 1e-12);
        }
    }

    #[test]
    fn e_perp_is_derivative_of_e() {
        let a = 0.7_f64;
        let h = 1e-6;
        let fd = (e(a + h) - e(a - h)) / (2.0 * h);
        assert!((fd - e_perp(a)).norm() < 1e-9);
        assert!((cross(&e(a), &e_perp(a)) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn param_error_paths_nest() {
        let err = ParamError::new("length", -1.0, "> 0").within("thigh").within("left");
        assert_eq!(err.field, "left.thigh.length");
        assert_eq!(err.to_string(), "field `left.thigh.length` = -1: allowed > 0");
    }

    #[test]
    fn values_are_shown_short() {
        assert_eq!(format_value(1e308), "1e308");
        assert_eq!(format_value(-1e-300), "-1e-300");
        assert_eq!(format_value(1e-6), "1e-6");
        assert_eq!(format_value(0.001), "0.001");
        assert_eq!(format_value(100.0), "100");
        assert_eq!(format_value(-0.5), "-0.5");
        assert_eq!(format_value(f64::NAN), "NaN");
        let e = check_range("m", 1e308, 1e-3, 1e4).unwrap_err();
        assert_eq!(e.to_string(), "field `m` = 1e308: allowed a finite value in [0.001, 10000]");
    }

    #[test]
    fn limits_name_request_limit_and_remedy() {
        assert!(LimitExceeded::check("samples", 10.0, 10, "X", String::new).is_ok());
        let e = LimitExceeded::check("samples", 3.5e9, 4_000_000, "crate::MAX", || "raise `dt`".into())
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "3500000000 samples exceed the limit of 4000000 (crate::MAX, fixed at build time): raise `dt`"
        );
        let e = LimitExceeded::check("samples", f64::INFINITY, 1, "X", String::new).unwrap_err();
        assert!(e.to_string().starts_with("inf samples"), "{e}");
        assert!(LimitExceeded::check("samples", f64::NAN, 1, "X", String::new).is_err());
        assert!(
            LimitExceeded::check("samples", 1e300, 1, "X", String::new)
                .unwrap_err()
                .to_string()
                .starts_with("1e300")
        );
    }
}
