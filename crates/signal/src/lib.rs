//! Measures of sampled signals that need no robot: the chattering meters
//! and the spectra `biped-sim` reports, usable on any controller's torques.
//!
//! [`ChatterMeter`] splits a signal with a zero-phase Gaussian low-pass and
//! measures the high-frequency RMS and the total-variation ratio;
//! [`SwitchCounter`] counts the sign changes of a sliding variable with
//! hysteresis. Both stream over disjoint segments with fixed memory.
//!
//! [`Welch`] streams a one-sided power spectral density estimate (Hann
//! windows, trend removed, averaged periodograms) over disjoint segments —
//! windows never straddle a segment boundary, so a jump at a gait phase
//! switch is not counted — with memory fixed at construction and no
//! allocation per sample. [`Spectrum`] integrates it over bands: the power
//! above a frequency, and its share of the whole, are the spectral
//! chattering measures of `biped-sim`.
//!
//! ```
//! use biped_signal::{welch, WelchSettings};
//! // 1 s of a 125 Hz sinusoid of amplitude 2 at 1 kHz, 128-sample windows
//! let x: Vec<f64> = (0..1000).map(|k| 2.0 * (2.0 * std::f64::consts::PI * 125.0 * k as f64 / 1e3).sin()).collect();
//! let s = welch(&x, WelchSettings::new(1e3, 128)).unwrap();
//! // its power A²/2 = 2, all of it above 50 Hz
//! assert!((s.power_above(50.0) - 2.0).abs() < 0.05);
//! assert!(s.share_above(50.0) > 0.999);
//! ```

mod chatter;
mod welch;

pub use chatter::{ChatterError, ChatterMeter, ChatterStats, SwitchCounter};
pub use welch::{Detrend, Spectrum, Welch, WelchError, WelchSettings, welch};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
