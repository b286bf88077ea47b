//! Welch's averaged-periodogram estimate of a one-sided power spectral
//! density, streamed sample by sample over disjoint segments.
//!
//! # Estimate
//! A [`Welch`] estimator keeps the last `n` samples ([`WelchSettings::segment`])
//! of the current segment. Every `hop = n − overlap` samples, once `n`
//! samples of one segment have arrived, it takes the window
//! `x_0 … x_{n−1}`, removes its trend ([`Detrend`]: nothing, the mean, or
//! the least-squares line), multiplies it by the periodic Hann window
//! `w_j = sin²(π j / n)` and adds its periodogram to the average:
//!
//! `P_k = c_k |X_k|² / (f_s Σ_j w_j²)`, `X_k = Σ_j w_j x_j e^{−2πi jk/n}`,
//! `k = 0 … n/2`, with `c_k = 2` except `c_0 = 1` and, for even `n`,
//! `c_{n/2} = 1`; bin `k` is at `k f_s / n` \[Hz\], `Δf = f_s / n`.
//!
//! With this scaling `Σ_k P_k Δf = Σ_j (w_j x_j)² / Σ_j w_j²`, the
//! window-weighted mean square of the detrended window (Parseval): the
//! estimate integrates to the signal's power, in the signal's units
//! squared. A sinusoid of amplitude `A` centred on a bin gives `A²/2`
//! summed over the three bins of the Hann main lobe.
//!
//! # Segments (edge rule)
//! [`Welch::restart`] ends a segment (e.g. a gait phase). Windows never
//! straddle a boundary, so a jump between segments is not counted; a
//! segment shorter than `n` samples contributes no window, and the last
//! `< hop` samples of a segment are not used.
//!
//! # Cost
//! Memory is fixed at construction; [`Welch::push`] allocates nothing. A
//! window costs one real FFT of length `n` (scalar `realfft`/`rustfft`,
//! no run-time SIMD dispatch, so the same input gives the same bits on
//! every x86-64 machine), so about `O(log n)` per sample.

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;

/// How a window's trend is removed before its periodogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detrend {
    /// Nothing removed.
    None,
    /// The window's mean removed.
    Constant,
    /// The window's least-squares line removed (default): a ramp, such as a
    /// slowly varying torque, leaves no power.
    #[default]
    Linear,
}

/// Parameters of a [`Welch`] estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchSettings {
    /// Sample rate `f_s` \[Hz\], finite and `> 0`.
    pub rate_hz: f64,
    /// Window length `n` \[samples\], `2 ≤ n ≤` [`Welch::MAX_SEGMENT`].
    pub segment: usize,
    /// Samples shared by consecutive windows, `< n` (`n/2` is the usual).
    pub overlap: usize,
    /// Trend removal.
    pub detrend: Detrend,
}

impl WelchSettings {
    /// Windows of `segment` samples at `rate_hz`, half overlapping, with the
    /// linear trend removed.
    #[must_use]
    pub fn new(rate_hz: f64, segment: usize) -> Self {
        WelchSettings { rate_hz, segment, overlap: segment / 2, detrend: Detrend::Linear }
    }
}

/// A [`WelchSettings`] field out of range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum WelchError {
    /// The sample rate is not finite and `> 0`.
    Rate {
        /// The rejected rate \[Hz\].
        value: f64,
    },
    /// The window length is below 2 or above [`Welch::MAX_SEGMENT`].
    Segment {
        /// The rejected length.
        value: usize,
    },
    /// The overlap is not below the window length.
    Overlap {
        /// The rejected overlap.
        value: usize,
        /// The window length.
        segment: usize,
    },
}

impl WelchError {
    /// The offending field of [`WelchSettings`].
    #[must_use]
    pub fn field(&self) -> &'static str {
        match self {
            WelchError::Rate { .. } => "rate_hz",
            WelchError::Segment { .. } => "segment",
            WelchError::Overlap { .. } => "overlap",
        }
    }
}

impl fmt::Display for WelchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WelchError::Rate { value } => write!(f, "rate_hz = {value}: must be finite and > 0"),
            WelchError::Segment { value } => {
                write!(f, "segment = {value}: must be between 2 and {} samples", Welch::MAX_SEGMENT)
            }
            WelchError::Overlap { value, segment } => {
                write!(f, "overlap = {value}: must be below the segment length {segment}")
            }
        }
    }
}

impl std::error::Error for WelchError {}

/// A one-sided power spectral density estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Bin spacing `Δf = f_s / n` \[Hz\]; bin `k` is at `k Δf`.
    pub df: f64,
    /// Density per bin, `k = 0 … n/2` [units²/Hz]; all 0 when no window
    /// was averaged.
    pub psd: Vec<f64>,
    /// Windows averaged.
    pub windows: usize,
}

impl Spectrum {
    /// The bins' frequencies \[Hz\].
    #[must_use]
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.psd.len()).map(|k| k as f64 * self.df).collect()
    }

    /// Power in the bins whose frequency lies in `[lo, hi]` \[units²\]:
    /// `Σ P_k Δf`.
    #[must_use]
    pub fn band_power(&self, lo: f64, hi: f64) -> f64 {
        self.psd
            .iter()
            .enumerate()
            .filter(|&(k, _)| {
                let f = k as f64 * self.df;
                f >= lo && f <= hi
            })
            .map(|(_, p)| p * self.df)
            .sum()
    }

    /// Power of every bin \[units²\].
    #[must_use]
    pub fn total_power(&self) -> f64 {
        self.psd.iter().map(|p| p * self.df).sum()
    }

    /// Power of the bins at or above `f` \[units²\].
    #[must_use]
    pub fn power_above(&self, f: f64) -> f64 {
        self.band_power(f, f64::INFINITY)
    }

    /// The share of the power at or above `f` (0 when the total is 0).
    #[must_use]
    pub fn share_above(&self, f: f64) -> f64 {
        let total = self.total_power();
        if total > 0.0 { self.power_above(f) / total } else { 0.0 }
    }
}

/// Streamed Welch estimator (see the module docs).
#[derive(Clone)]
pub struct Welch {
    settings: WelchSettings,
    hop: usize,
    window: Vec<f64>,
    window_power: f64,
    /// Ring of the last `n` samples of the segment.
    ring: Vec<f64>,
    /// Next write position in `ring`.
    head: usize,
    /// Samples of the current segment so far.
    filled: usize,
    /// Samples since the last window of this segment.
    since: usize,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    output: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    sum: Vec<f64>,
    windows: usize,
}

impl fmt::Debug for Welch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Welch").field("settings", &self.settings).field("windows", &self.windows).finish()
    }
}

impl Welch {
    /// The longest window accepted \[samples\].
    pub const MAX_SEGMENT: usize = 1 << 20;

    /// An estimator with nothing averaged yet.
    ///
    /// # Errors
    /// A field of `settings` out of range.
    pub fn new(settings: WelchSettings) -> Result<Welch, WelchError> {
        let WelchSettings { rate_hz, segment: n, overlap, .. } = settings;
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(WelchError::Rate { value: rate_hz });
        }
        if !(2..=Self::MAX_SEGMENT).contains(&n) {
            return Err(WelchError::Segment { value: n });
        }
        if overlap >= n {
            return Err(WelchError::Overlap { value: overlap, segment: n });
        }
        let window: Vec<f64> = (0..n).map(|j| (PI * j as f64 / n as f64).sin().powi(2)).collect();
        let window_power = window.iter().map(|w| w * w).sum();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let (input, output, scratch) = (fft.make_input_vec(), fft.make_output_vec(), fft.make_scratch_vec());
        Ok(Welch {
            settings,
            hop: n - overlap,
            window,
            window_power,
            ring: vec![0.0; n],
            head: 0,
            filled: 0,
            since: 0,
            fft,
            input,
            output,
            scratch,
            sum: vec![0.0; n / 2 + 1],
            windows: 0,
        })
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &WelchSettings {
        &self.settings
    }

    /// Adds one sample to the current segment.
    pub fn push(&mut self, x: f64) {
        let n = self.ring.len();
        self.ring[self.head] = x;
        self.head = (self.head + 1) % n;
        self.filled += 1;
        self.since += 1;
        if self.filled == n || (self.filled > n && self.since == self.hop) {
            self.since = 0;
            self.window();
        }
    }

    /// Ends the current segment: the next sample starts a new one.
    pub fn restart(&mut self) {
        self.filled = 0;
        self.since = 0;
        self.head = 0;
    }

    /// Windows averaged so far.
    #[must_use]
    pub fn windows(&self) -> usize {
        self.windows
    }

    /// The estimate so far.
    #[must_use]
    pub fn spectrum(&self) -> Spectrum {
        let n = self.ring.len();
        let df = self.settings.rate_hz / n as f64;
        let psd = if self.windows == 0 {
            vec![0.0; self.sum.len()]
        } else {
            let m = self.windows as f64;
            self.sum.iter().map(|s| s / m).collect()
        };
        Spectrum { df, psd, windows: self.windows }
    }

    fn window(&mut self) {
        let n = self.ring.len();
        // the window in time order: the ring from its oldest sample
        for j in 0..n {
            self.input[j] = self.ring[(self.head + j) % n];
        }
        detrend(&mut self.input, self.settings.detrend);
        for (x, w) in self.input.iter_mut().zip(&self.window) {
            *x *= w;
        }
        // lengths are the planner's own: the call cannot fail
        if self.fft.process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch).is_err() {
            return;
        }
        let scale = 1.0 / (self.settings.rate_hz * self.window_power);
        let last = self.sum.len() - 1;
        for (k, (s, x)) in self.sum.iter_mut().zip(&self.output).enumerate() {
            let c = if k == 0 || (n.is_multiple_of(2) && k == last) { 1.0 } else { 2.0 };
            *s += c * scale * x.norm_sqr();
        }
        self.windows += 1;
    }
}

/// Removes the trend of `x` in place.
fn detrend(x: &mut [f64], how: Detrend) {
    let n = x.len() as f64;
    match how {
        Detrend::None => {}
        Detrend::Constant => {
            let mean = x.iter().sum::<f64>() / n;
            x.iter_mut().for_each(|v| *v -= mean);
        }
        Detrend::Linear => {
            // centred abscissa u_j = j − (n−1)/2: the slope and the mean decouple
            let c = (n - 1.0) / 2.0;
            let mean = x.iter().sum::<f64>() / n;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (j, v) in x.iter().enumerate() {
                let u = j as f64 - c;
                sxy += u * (v - mean);
                sxx += u * u;
            }
            let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
            for (j, v) in x.iter_mut().enumerate() {
                *v -= mean + slope * (j as f64 - c);
            }
        }
    }
}

/// The Welch estimate of `x` as one segment.
///
/// # Errors
/// A field of `settings` out of range.
pub fn welch(x: &[f64], settings: WelchSettings) -> Result<Spectrum, WelchError> {
    let mut w = Welch::new(settings)?;
    x.iter().for_each(|&v| w.push(v));
    Ok(w.spectrum())
}
