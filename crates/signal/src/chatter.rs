//! Streamed chattering metrics for one scalar signal sampled at a fixed
//! rate (e.g. one joint's commanded torque in one gait phase), with memory
//! fixed at construction and no allocation per sample.
//!
//! # Low-pass split
//! [`ChatterMeter`] splits the signal `x` into a smooth part `y` and a
//! high-frequency part `h = x − y` with a zero-phase (symmetric, applied
//! centred) truncated Gaussian FIR kernel:
//!
//! - `σ_t = √(ln 2) / (2π f_c)` \[s\], so that the continuous Gaussian's gain
//!   `H(f) = exp(−2π² σ_t² f²)` is exactly `1/√2` at the cutoff `f_c`
//!   (`−3 dB`); `H(2 f_c) = 1/4`, `H(5 f_c) ≈ 1.7e-4`.
//! - In samples `σ = σ_t · rate`; half-width `H = ⌈3σ⌉`; weights
//!   `w_j ∝ exp(−j² / (2σ²))`, `j = −H ..= H`, normalised to `Σ w_j = 1`.
//! - `y_k = Σ_j w_j x_{k+j}` and `h_k = x_k − y_k`, evaluated as
//!   `h_k = Σ_j w_j (x_k − x_{k+j})` (exactly 0 for a constant signal, no
//!   cancellation against a large mean) and `y_k = x_k − h_k`.
//!
//! The cutoff must satisfy `0 < f_c < rate/2` and `H ≤ 100 000`
//! ([`ChatterMeter::MAX_HALF_WIDTH`]). The truncated, sampled kernel's gain
//! at `f_c` is `1/√2` within 0.7 % (0.6 % high from the 3σ truncation) for
//! `f_c ≤ rate/5`; closer to Nyquist it is only a crude low-pass (gain at
//! `f_c` 5 % high at `rate/4`, 36 % at `0.4 rate`), so keep `f_c` well
//! below the rate.
//! At 1 kHz: `f_c = 20 Hz` → `H = 20`, `f_c = 10 Hz` → `H = 40`.
//!
//! # Metrics ([`ChatterStats`])
//! Over the *centred* samples `k` (all of `k − H ..= k + H` in the same
//! segment, see below):
//!
//! - `hf_rms = √(Σ h_k² / n)`: RMS of the content above `≈ f_c`, in the
//!   signal's units (N·m for a torque).
//! - `tv = Σ |x_k − x_{k−1}|`, `tv_low = Σ |y_k − y_{k−1}|`: total variations
//!   of the raw and the low-passed signal over consecutive centred samples
//!   of one segment; `tv_ratio = tv / tv_low` (1 for a smooth signal, large
//!   when the signal zig-zags; 1 when both are 0, `∞` when only `tv_low` is).
//!
//! `hf_rms` does not scale with the sample rate: it is an amplitude, not a
//! sum over samples. By Parseval, `mean(h²) ≈ ∫ |1 − H(f)|² S(f) df`, the
//! power spectral density of the physical signal weighted by the high-pass
//! response and integrated over physical frequency; sampling the same
//! signal twice as densely (with the same `f_c`, so the kernel is twice as
//! long in samples) leaves that integral unchanged, as long as the signal
//! has no content above the lower Nyquist frequency. A 200 Hz sinusoid of
//! amplitude `A` gives `hf_rms ≈ A/√2` at 1 kHz and at 2 kHz. The total
//! variations, in contrast, sum per-sample increments: `tv` of a smooth
//! signal converges as the rate grows, but that of sample-to-sample
//! zig-zag grows with the rate, and so does `tv_ratio`.
//!
//! Slow content leaks into `h` a little: `1 − H(f) ≈ (ln 2 / 2)(f/f_c)²`,
//! e.g. `2.2e-4` of a 0.5 Hz component for `f_c = 20 Hz`. Linear trends
//! (ramps) pass exactly, since the kernel is symmetric.
//!
//! # Segments (edge rule)
//! A meter is fed several disjoint segments (e.g. every single support of
//! a run); [`ChatterMeter::restart`] ends one. Windows never straddle a
//! segment boundary, so a torque jump at a phase switch is not counted as
//! chattering. Consequently the first and last `H` samples of every segment
//! are never centred: a segment of `L` samples contributes `max(0, L − 2H)`
//! samples to `hf_rms` and `max(0, L − 2H − 1)` increments to `tv` and
//! `tv_low`; a segment shorter than `2H + 1` contributes nothing.
//!
//! Samples should be finite: a NaN or infinity is not filtered out and
//! propagates into the statistics of the windows it falls in (which makes a
//! corrupted signal visible rather than hiding it).
//!
//! # Switching count
//! [`SwitchCounter`] counts the sign changes of a sliding variable `s`
//! with a Schmitt trigger of hysteresis `δ`, and their rate per second.

use std::error::Error;
use std::f64::consts::{LN_2, PI};
use std::fmt;

/// A chattering-metric parameter out of range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ChatterError {
    /// A parameter that must be finite and `> 0` is not.
    NotPositive {
        /// Name of the parameter (`rate_hz` or `cutoff_hz`).
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The cutoff is not below the Nyquist frequency `rate_hz / 2`.
    AboveNyquist {
        /// The rejected cutoff \[Hz\].
        cutoff_hz: f64,
        /// The sample rate \[Hz\].
        rate_hz: f64,
    },
    /// The cutoff is so low relative to the rate that the kernel's
    /// half-width exceeds [`ChatterMeter::MAX_HALF_WIDTH`].
    KernelTooLong {
        /// The rejected cutoff \[Hz\].
        cutoff_hz: f64,
        /// The sample rate \[Hz\].
        rate_hz: f64,
        /// The half-width it would need, `⌈3σ⌉` \[samples\] (may be infinite).
        half_width: f64,
    },
    /// The hysteresis of a [`SwitchCounter`] is negative or not finite.
    BadHysteresis {
        /// The rejected value.
        value: f64,
    },
}

impl ChatterError {
    /// Name of the offending parameter.
    #[must_use]
    pub fn field(&self) -> &'static str {
        match self {
            ChatterError::NotPositive { field, .. } => field,
            ChatterError::AboveNyquist { .. } | ChatterError::KernelTooLong { .. } => "cutoff_hz",
            ChatterError::BadHysteresis { .. } => "hysteresis",
        }
    }
}

impl fmt::Display for ChatterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ChatterError::NotPositive { field, value } => {
                write!(f, "{field} = {value} is not allowed: it must be finite and > 0")
            }
            ChatterError::AboveNyquist { cutoff_hz, rate_hz } => write!(
                f,
                "cutoff_hz = {cutoff_hz} is not allowed: it must be below the Nyquist frequency \
                 rate_hz / 2 = {}",
                0.5 * rate_hz
            ),
            ChatterError::KernelTooLong { cutoff_hz, rate_hz, half_width } => write!(
                f,
                "cutoff_hz = {cutoff_hz} is not allowed at rate_hz = {rate_hz}: the low-pass kernel \
                 would need a half-width of {half_width} samples, at most {} are allowed \
                 (raise the cutoff)",
                ChatterMeter::MAX_HALF_WIDTH
            ),
            ChatterError::BadHysteresis { value } => {
                write!(f, "hysteresis = {value} is not allowed: it must be finite and >= 0")
            }
        }
    }
}

impl Error for ChatterError {}

/// Chattering statistics of one signal (one meter, or several pooled with
/// [`ChatterStats::combine`]).
///
/// The default (no samples) has `tv_ratio = 1`, consistent with
/// `tv = tv_low = 0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ChatterStats {
    /// Number of centred samples (windows entirely inside a segment).
    pub samples: usize,
    /// RMS of the high-frequency part `h = x − y`, `√(Σh²/samples)`, in the
    /// signal's units; 0 without samples.
    pub hf_rms: f64,
    /// Total variation of the raw signal over consecutive centred samples.
    pub tv: f64,
    /// Total variation of the low-passed signal over the same samples.
    pub tv_low: f64,
    /// `tv / tv_low`; 1 when both are 0, `f64::INFINITY` when only `tv_low` is.
    pub tv_ratio: f64,
}

impl Default for ChatterStats {
    fn default() -> Self {
        ChatterStats { samples: 0, hf_rms: 0.0, tv: 0.0, tv_low: 0.0, tv_ratio: 1.0 }
    }
}

impl ChatterStats {
    /// Pools two sets of statistics as if their samples had been fed to
    /// one meter (as separate segments): sample counts, `Σh²` (recovered as
    /// `samples · hf_rms²`, exact up to rounding) and total variations add,
    /// then `hf_rms` and `tv_ratio` are recomputed.
    #[must_use]
    pub fn combine(&self, other: &ChatterStats) -> ChatterStats {
        let samples = self.samples + other.samples;
        let sum_sq = sum_sq(self) + sum_sq(other);
        let tv = self.tv + other.tv;
        let tv_low = self.tv_low + other.tv_low;
        ChatterStats { samples, hf_rms: rms(sum_sq, samples), tv, tv_low, tv_ratio: tv_ratio(tv, tv_low) }
    }
}

/// `Σh²` behind a [`ChatterStats`].
fn sum_sq(s: &ChatterStats) -> f64 {
    if s.samples == 0 { 0.0 } else { s.samples as f64 * s.hf_rms * s.hf_rms }
}

/// `√(sum_sq / n)`, 0 for `n = 0`.
fn rms(sum_sq: f64, n: usize) -> f64 {
    if n == 0 { 0.0 } else { (sum_sq / n as f64).sqrt() }
}

/// `tv / tv_low` with the conventions 0/0 = 1 and x/0 = ∞ (NaN propagates).
fn tv_ratio(tv: f64, tv_low: f64) -> f64 {
    if tv.is_nan() || tv_low.is_nan() {
        f64::NAN
    } else if tv_low > 0.0 {
        tv / tv_low
    } else if tv > 0.0 {
        f64::INFINITY
    } else {
        1.0
    }
}

/// Streamed chattering meter of one signal: zero-phase Gaussian low-pass,
/// high-frequency RMS and total variations (see the module docs).
///
/// Memory (`2 (2H + 1)` floats) is allocated once in [`ChatterMeter::new`];
/// [`push`](ChatterMeter::push) and [`restart`](ChatterMeter::restart) never
/// allocate.
#[derive(Debug, Clone)]
pub struct ChatterMeter {
    /// Sample rate \[Hz\].
    rate_hz: f64,
    /// Cutoff \[Hz\].
    cutoff_hz: f64,
    /// Kernel half-width `H` \[samples\].
    half: usize,
    /// Kernel weights, index `i` ↔ offset `j = i − H`; symmetric, sum 1.
    weights: Vec<f64>,
    /// The last `2H + 1` samples of the current segment (ring buffer).
    ring: Vec<f64>,
    /// Next write position; the oldest sample once the ring is full.
    head: usize,
    /// Samples of the current segment in the ring (saturates at `2H + 1`).
    filled: usize,
    /// Previous centred `(x_k, y_k)` of the current segment.
    prev: Option<(f64, f64)>,
    /// Centred samples over all segments.
    samples: usize,
    /// `Σ h_k²`.
    sum_sq: f64,
    /// `Σ |x_k − x_{k−1}|`.
    tv: f64,
    /// `Σ |y_k − y_{k−1}|`.
    tv_low: f64,
}

impl ChatterMeter {
    /// Largest kernel half-width `H` \[samples\] a meter accepts.
    pub const MAX_HALF_WIDTH: usize = 100_000;

    /// A meter for a signal sampled at `rate_hz` with low-pass cutoff
    /// `cutoff_hz`.
    ///
    /// # Errors
    /// [`ChatterError`] unless both are finite and `> 0`,
    /// `cutoff_hz < rate_hz / 2` and the half-width `⌈3 σ_t rate_hz⌉` is at
    /// most [`ChatterMeter::MAX_HALF_WIDTH`].
    pub fn new(rate_hz: f64, cutoff_hz: f64) -> Result<ChatterMeter, ChatterError> {
        for (field, value) in [("rate_hz", rate_hz), ("cutoff_hz", cutoff_hz)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ChatterError::NotPositive { field, value });
            }
        }
        if cutoff_hz >= 0.5 * rate_hz {
            return Err(ChatterError::AboveNyquist { cutoff_hz, rate_hz });
        }
        // σ in samples; ≥ 2·√(ln 2)/(2π) ≈ 0.265 since cutoff < rate/2.
        let sigma = LN_2.sqrt() / (2.0 * PI * cutoff_hz) * rate_hz;
        let reach = (3.0 * sigma).ceil();
        if reach > Self::MAX_HALF_WIDTH as f64 {
            return Err(ChatterError::KernelTooLong { cutoff_hz, rate_hz, half_width: reach });
        }
        let half = reach as usize;
        let len = 2 * half + 1;
        let mut weights = vec![0.0; len];
        let mut total = 0.0;
        for j in 0..=half {
            let g = (-0.5 * (j as f64 / sigma).powi(2)).exp();
            weights[half + j] = g;
            weights[half - j] = g;
            total += if j == 0 { g } else { 2.0 * g };
        }
        for w in &mut weights {
            *w /= total;
        }
        Ok(ChatterMeter {
            rate_hz,
            cutoff_hz,
            half,
            weights,
            ring: vec![0.0; len],
            head: 0,
            filled: 0,
            prev: None,
            samples: 0,
            sum_sq: 0.0,
            tv: 0.0,
            tv_low: 0.0,
        })
    }

    /// Feeds the next sample of the current segment. Once the window
    /// centred `H` samples back is complete, that sample's `h` and the
    /// increments of `x` and `y` are accumulated. `O(H)` work, no
    /// allocation.
    pub fn push(&mut self, x: f64) {
        let len = self.ring.len();
        self.ring[self.head] = x;
        self.head = if self.head + 1 == len { 0 } else { self.head + 1 };
        if self.filled < len {
            self.filled += 1;
            if self.filled < len {
                return;
            }
        }
        // Chronological order: ring[head..] (oldest first), then ring[..head].
        let xc = self.ring[(self.head + self.half) % len];
        let (newer, older) = self.ring.split_at(self.head);
        let (w_older, w_newer) = self.weights.split_at(older.len());
        // four independent accumulators (the sum is a dependency chain otherwise)
        let mut acc = [0.0; 4];
        for (xs, ws) in [(older, w_older), (newer, w_newer)] {
            let (xc4, wc4) = (xs.chunks_exact(4), ws.chunks_exact(4));
            let (xr, wr) = (xc4.remainder(), wc4.remainder());
            for (x4, w4) in xc4.zip(wc4) {
                for j in 0..4 {
                    acc[j] += w4[j] * (xc - x4[j]);
                }
            }
            for (xi, w) in xr.iter().zip(wr) {
                acc[0] += w * (xc - xi);
            }
        }
        let h = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        let y = xc - h;
        self.samples += 1;
        self.sum_sq += h * h;
        if let Some((px, py)) = self.prev {
            self.tv += (xc - px).abs();
            self.tv_low += (y - py).abs();
        }
        self.prev = Some((xc, y));
    }

    /// Ends the current segment (e.g. at a phase switch): the buffered
    /// samples are discarded (no allocation), so no window and no
    /// increment straddles the boundary; the accumulated sums are kept.
    /// The last `H` samples of the ended segment are never centred.
    pub fn restart(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.prev = None;
    }

    /// Statistics so far (over all segments).
    #[must_use]
    pub fn stats(&self) -> ChatterStats {
        ChatterStats {
            samples: self.samples,
            hf_rms: rms(self.sum_sq, self.samples),
            tv: self.tv,
            tv_low: self.tv_low,
            tv_ratio: tv_ratio(self.tv, self.tv_low),
        }
    }

    /// Kernel half-width `H` \[samples\]: a segment needs `2H + 1` samples to
    /// contribute.
    #[must_use]
    pub fn half_width(&self) -> usize {
        self.half
    }

    /// Low-pass cutoff `f_c` \[Hz\] (gain `1/√2`).
    #[must_use]
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Sample rate \[Hz\].
    #[must_use]
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
}

/// Counts sign changes of a sliding variable `s` with a Schmitt trigger of
/// hysteresis `δ ≥ 0`: the state becomes `+1` when `s > δ`, `−1` when
/// `s < −δ`, and is unchanged inside `[−δ, δ]` (and for NaN). A switch is a
/// change `+1 → −1` or `−1 → +1`; the first time the state is set (at the
/// start or after [`restart`](SwitchCounter::restart)) is not a switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchCounter {
    /// `δ`.
    hysteresis: f64,
    /// `+1`, `−1`, or 0 while unset.
    state: i8,
    /// Switches so far.
    switches: usize,
    /// Samples so far.
    samples: usize,
}

impl SwitchCounter {
    /// A counter with hysteresis `δ` (in the units of `s`).
    ///
    /// # Errors
    /// [`ChatterError::BadHysteresis`] unless `δ` is finite and `≥ 0`.
    pub fn new(hysteresis: f64) -> Result<SwitchCounter, ChatterError> {
        if !(hysteresis.is_finite() && hysteresis >= 0.0) {
            return Err(ChatterError::BadHysteresis { value: hysteresis });
        }
        Ok(SwitchCounter { hysteresis, state: 0, switches: 0, samples: 0 })
    }

    /// Feeds the next value of `s`.
    pub fn push(&mut self, s: f64) {
        self.samples += 1;
        let next = if s > self.hysteresis {
            1
        } else if s < -self.hysteresis {
            -1
        } else {
            return;
        };
        if self.state != 0 && self.state != next {
            self.switches += 1;
        }
        self.state = next;
    }

    /// Forgets the state at a segment boundary (the next state set is not a
    /// switch); counts are kept.
    pub fn restart(&mut self) {
        self.state = 0;
    }

    /// Current state: `+1`, `−1`, or 0 if not set since the start or the
    /// last restart.
    #[must_use]
    pub fn state(&self) -> i8 {
        self.state
    }

    /// Hysteresis `δ`.
    #[must_use]
    pub fn hysteresis(&self) -> f64 {
        self.hysteresis
    }

    /// Switches counted so far.
    #[must_use]
    pub fn switches(&self) -> usize {
        self.switches
    }

    /// Samples fed so far (all segments).
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Switches per second, `switches / (samples · dt)` for a sample period
    /// `dt > 0` \[s\]; 0 without samples.
    #[must_use]
    pub fn rate(&self, dt: f64) -> f64 {
        if self.samples == 0 { 0.0 } else { self.switches as f64 / (self.samples as f64 * dt) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gain of the meter's (zero-phase, real) kernel at `f` \[Hz\].
    fn gain(m: &ChatterMeter, f: f64) -> f64 {
        let h = m.half as f64;
        m.weights.iter().enumerate().map(|(i, w)| w * (2.0 * PI * f * (i as f64 - h) / m.rate_hz).cos()).sum()
    }

    fn feed(m: &mut ChatterMeter, n: usize, rate: f64, f: impl Fn(f64) -> f64) {
        for k in 0..n {
            m.push(f(k as f64 / rate));
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn half_widths() {
        assert_eq!(ChatterMeter::new(1000.0, 20.0).unwrap().half_width(), 20);
        assert_eq!(ChatterMeter::new(1000.0, 10.0).unwrap().half_width(), 40);
        assert_eq!(ChatterMeter::new(2000.0, 20.0).unwrap().half_width(), 40);
        // Near Nyquist the kernel is short but valid.
        assert_eq!(ChatterMeter::new(1000.0, 499.0).unwrap().half_width(), 1);
    }

    #[test]
    fn kernel_normalised_symmetric_and_minus_3db_at_cutoff() {
        for (rate, fc) in [(1000.0, 20.0), (1000.0, 10.0), (2000.0, 20.0), (1000.0, 100.0), (500.0, 3.0)] {
            let m = ChatterMeter::new(rate, fc).unwrap();
            let w = &m.weights;
            assert_eq!(w.len(), 2 * m.half_width() + 1);
            let sum: f64 = w.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "sum {sum}");
            assert!(w.iter().zip(w.iter().rev()).all(|(a, b)| a == b), "not symmetric");
            assert!(w.iter().all(|&x| x > 0.0));
            let g = gain(&m, fc);
            assert!(close(g, std::f64::consts::FRAC_1_SQRT_2, 0.01), "{rate}/{fc}: gain {g}");
            assert!((gain(&m, 0.0) - 1.0).abs() < 1e-12);
            assert!(gain(&m, 5.0 * fc).abs() < 5e-3, "{rate}/{fc}: stop band {}", gain(&m, 5.0 * fc));
        }
    }

    #[test]
    fn constant_signal() {
        let mut m = ChatterMeter::new(1000.0, 20.0).unwrap();
        feed(&mut m, 3500, 1000.0, |_| 37.25);
        let s = m.stats();
        assert_eq!(s.samples, 3500 - 40);
        assert!(s.hf_rms < 1e-12);
        assert_eq!((s.tv, s.tv_low, s.tv_ratio), (0.0, 0.0, 1.0));
    }

    #[test]
    fn empty_meter_and_default() {
        let m = ChatterMeter::new(1000.0, 20.0).unwrap();
        assert_eq!(m.stats(), ChatterStats::default());
        assert_eq!(ChatterStats::default().tv_ratio, 1.0);
        assert_eq!((m.cutoff_hz(), m.rate_hz()), (20.0, 1000.0));
    }

    #[test]
    fn slow_sinusoid_passes() {
        let mut m = ChatterMeter::new(1000.0, 20.0).unwrap();
        feed(&mut m, 4000, 1000.0, |t| 10.0 * (2.0 * PI * t + 0.3).sin());
        let s = m.stats();
        // 1 − H(1 Hz) ≈ 8.7e-4: hf_rms ≈ 10 · 8.7e-4 / √2 ≈ 6.1e-3.
        assert!(s.hf_rms < 1e-3 * 10.0, "{s:?}");
        assert!(s.hf_rms > 1e-3, "the Gaussian leaks a little: {s:?}");
        assert!(close(s.tv_ratio, 1.0, 0.01), "{s:?}");
        // tv ≈ 4 · amplitude per period.
        assert!(close(s.tv, 40.0 * 3.96, 0.02), "{s:?}");
    }

    #[test]
    fn alternating_signal_is_all_chatter() {
        let mut m = ChatterMeter::new(1000.0, 20.0).unwrap();
        feed(&mut m, 3500, 1000.0, |t| if (t * 1000.0).round() as i64 % 2 == 0 { 1.0 } else { -1.0 });
        let s = m.stats();
        assert!(close(s.hf_rms, 1.0, 0.01), "{s:?}");
        assert!(s.tv_ratio > 100.0, "{s:?}");
        assert_eq!(s.tv, 2.0 * (s.samples - 1) as f64);
    }

    #[test]
    fn high_frequency_rms_is_rate_independent() {
        let a = 3.0;
        let signal = |t: f64| 5.0 + 2.0 * (2.0 * PI * 0.7 * t).sin() + a * (2.0 * PI * 200.0 * t + 0.4).sin();
        let mut rms = Vec::new();
        for rate in [1000.0, 2000.0] {
            let mut m = ChatterMeter::new(rate, 20.0).unwrap();
            feed(&mut m, (3.5 * rate) as usize, rate, signal);
            let s = m.stats();
            assert!(close(s.hf_rms, a / 2f64.sqrt(), 0.02), "{rate}: {s:?}");
            rms.push(s.hf_rms);
        }
        assert!(close(rms[0], rms[1], 0.02), "{rms:?}");
    }

    #[test]
    fn restart_keeps_a_phase_step_out() {
        let ramp = |k: usize| 0.5 * k as f64 / 1000.0;
        let run = |restart: bool| {
            let mut m = ChatterMeter::new(1000.0, 20.0).unwrap();
            for k in 0..1000 {
                m.push(ramp(k));
            }
            if restart {
                m.restart();
            }
            for k in 1000..2000 {
                m.push(ramp(k) + 5.0);
            }
            m.stats()
        };
        let with = run(true);
        let without = run(false);
        assert_eq!(with.samples, 2 * (1000 - 40));
        assert_eq!(without.samples, 2000 - 40);
        assert!(with.hf_rms < 1e-9, "{with:?}");
        assert!(close(with.tv_ratio, 1.0, 1e-6), "{with:?}");
        assert!(close(with.tv, 2.0 * 959.0 * 0.5e-3, 1e-9), "{with:?}");
        assert!(without.hf_rms > 0.1, "{without:?}");
        assert!(without.tv > 5.0, "{without:?}");
    }

    #[test]
    fn short_segments_contribute_nothing() {
        let mut m = ChatterMeter::new(1000.0, 20.0).unwrap();
        let n = 2 * m.half_width() + 1;
        for len in [0, 1, n - 1] {
            for k in 0..len {
                m.push((k as f64).sin());
            }
            m.restart();
        }
        assert_eq!(m.stats(), ChatterStats::default());
        feed(&mut m, n, 1000.0, |t| t);
        assert_eq!(m.stats().samples, 1);
        assert_eq!(m.stats().tv, 0.0);
        m.push(1.0);
        assert_eq!(m.stats().samples, 2);
    }

    /// The streamed result equals a direct batch computation, segment by
    /// segment (catches ring-buffer ordering and boundary mistakes).
    #[test]
    fn matches_batch_reference() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut noise = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut m = ChatterMeter::new(1000.0, 50.0).unwrap();
        let hw = m.half_width();
        let (mut n, mut sum_sq, mut tv, mut tv_low) = (0, 0.0, 0.0, 0.0);
        for len in [150, 2 * hw, 2 * hw + 2, 500, 3] {
            let x: Vec<f64> = (0..len).map(|k| (k as f64 * 0.05).sin() + noise()).collect();
            for &v in &x {
                m.push(v);
            }
            m.restart();
            let mut prev: Option<(f64, f64)> = None;
            for k in hw..len.saturating_sub(hw) {
                let y: f64 = (0..=2 * hw).map(|i| m.weights[i] * x[k + i - hw]).sum();
                n += 1;
                sum_sq += (x[k] - y) * (x[k] - y);
                if let Some((px, py)) = prev {
                    tv += (x[k] - px).abs();
                    tv_low += (y - py).abs();
                }
                prev = Some((x[k], y));
            }
        }
        let s = m.stats();
        assert_eq!(s.samples, n);
        assert!(close(s.hf_rms, (sum_sq / n as f64).sqrt(), 1e-9), "{s:?}");
        assert!(close(s.tv, tv, 1e-12) && close(s.tv_low, tv_low, 1e-9), "{s:?} {tv} {tv_low}");
    }

    #[test]
    fn combine_pools_sums() {
        let signal = |t: f64| (2.0 * PI * 3.0 * t).sin() + 0.2 * (2.0 * PI * 150.0 * t).cos();
        let mut a = ChatterMeter::new(1000.0, 20.0).unwrap();
        let mut b = ChatterMeter::new(1000.0, 20.0).unwrap();
        let mut both = ChatterMeter::new(1000.0, 20.0).unwrap();
        feed(&mut a, 2800, 1000.0, signal);
        feed(&mut b, 700, 1000.0, |t| 2.0 * signal(t));
        feed(&mut both, 2800, 1000.0, signal);
        both.restart();
        feed(&mut both, 700, 1000.0, |t| 2.0 * signal(t));
        let (c, d) = (a.stats().combine(&b.stats()), both.stats());
        assert_eq!(c.samples, d.samples);
        for (x, y) in [(c.hf_rms, d.hf_rms), (c.tv, d.tv), (c.tv_low, d.tv_low), (c.tv_ratio, d.tv_ratio)] {
            assert!(close(x, y, 1e-12), "{c:?} {d:?}");
        }
        assert_eq!(ChatterStats::default().combine(&ChatterStats::default()), ChatterStats::default());
        assert_eq!(a.stats().combine(&ChatterStats::default()).samples, a.stats().samples);
    }

    #[test]
    fn tv_ratio_conventions() {
        assert_eq!(tv_ratio(0.0, 0.0), 1.0);
        assert_eq!(tv_ratio(1.0, 0.0), f64::INFINITY);
        assert_eq!(tv_ratio(3.0, 2.0), 1.5);
        assert!(tv_ratio(f64::NAN, 1.0).is_nan() && tv_ratio(1.0, f64::NAN).is_nan());
    }

    #[test]
    fn bad_meter_inputs_name_the_field() {
        let cases = [
            (0.0, 20.0, "rate_hz"),
            (-1000.0, 20.0, "rate_hz"),
            (f64::NAN, 20.0, "rate_hz"),
            (f64::INFINITY, 20.0, "rate_hz"),
            (1000.0, 0.0, "cutoff_hz"),
            (1000.0, -5.0, "cutoff_hz"),
            (1000.0, f64::NAN, "cutoff_hz"),
            (1000.0, 500.0, "cutoff_hz"),
            (1000.0, 800.0, "cutoff_hz"),
            (1000.0, 1e-3, "cutoff_hz"),
            (1e300, 1e-300, "cutoff_hz"),
        ];
        for (rate, fc, field) in cases {
            let e = ChatterMeter::new(rate, fc).unwrap_err();
            assert_eq!(e.field(), field, "{e}");
            let text = e.to_string();
            assert!(text.contains(field) && text.contains("not allowed"), "{text}");
        }
        let e = ChatterMeter::new(1000.0, 500.0).unwrap_err();
        assert_eq!(e, ChatterError::AboveNyquist { cutoff_hz: 500.0, rate_hz: 1000.0 });
        assert!(e.to_string().contains("500"), "{e}");
        let e = ChatterMeter::new(1000.0, 1e-3).unwrap_err();
        assert!(matches!(e, ChatterError::KernelTooLong { .. }), "{e}");
        assert!(e.to_string().contains("100000"), "{e}");
        // Just inside the limit: 3σ·rate = 100 000 → f_c ≈ 3.975 mHz at 1 kHz.
        assert!(ChatterMeter::new(1000.0, 0.004).is_ok());
        let _: &dyn Error = &e;
    }

    #[test]
    fn switch_counter_hysteresis_ignores_small_noise() {
        let delta = 0.1;
        let mut c = SwitchCounter::new(delta).unwrap();
        let mut bare = SwitchCounter::new(0.0).unwrap();
        c.push(0.5);
        bare.push(0.5);
        for k in 0..1000 {
            let s = 0.09 * (k as f64 * 1.7).sin();
            c.push(s);
            bare.push(s);
        }
        assert_eq!((c.switches(), c.state(), c.samples()), (0, 1, 1001));
        assert!(bare.switches() > 100, "without hysteresis the noise switches: {}", bare.switches());
        // Exactly ±δ is inside the band.
        c.push(-delta);
        assert_eq!((c.switches(), c.state()), (0, 1));
    }

    #[test]
    fn switch_counter_square_wave_and_rate() {
        let delta = 1e-3;
        let mut c = SwitchCounter::new(delta).unwrap();
        assert_eq!((c.state(), c.rate(1e-3)), (0, 0.0));
        // 10 periods of 100 samples, ±2δ, starting positive: 20 half periods.
        for k in 0..1000 {
            c.push(if (k / 50) % 2 == 0 { 2.0 * delta } else { -2.0 * delta });
        }
        assert_eq!(c.switches(), 19);
        assert_eq!(c.state(), -1);
        assert!((c.rate(1e-3) - 19.0).abs() < 1e-12, "{}", c.rate(1e-3));
        // Restart forgets the state: a positive value is a first setting, not a switch.
        c.restart();
        assert_eq!(c.state(), 0);
        c.push(-0.5 * delta);
        assert_eq!(c.state(), 0);
        c.push(2.0 * delta);
        assert_eq!((c.switches(), c.state(), c.samples()), (19, 1, 1002));
        c.push(-2.0 * delta);
        assert_eq!(c.switches(), 20);
        assert!((c.rate(1e-3) - 20.0 / 1.003).abs() < 1e-12);
        // NaN leaves the state unchanged.
        c.push(f64::NAN);
        assert_eq!((c.switches(), c.state()), (20, -1));
    }

    #[test]
    fn bad_hysteresis() {
        for bad in [-1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = SwitchCounter::new(bad).unwrap_err();
            assert_eq!(e.field(), "hysteresis");
            assert!(e.to_string().contains("hysteresis"), "{e}");
        }
        assert_eq!(SwitchCounter::new(0.0).unwrap().hysteresis(), 0.0);
    }
}
