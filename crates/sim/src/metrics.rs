//! Streamed tracking metrics: O(1) memory per run.

use biped_core::Phase;

/// RMS and maximum of one joint's tracking error in one phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointStats {
    /// Samples.
    pub samples: usize,
    /// Sum of squared errors (for the RMS).
    sum_sq: f64,
    /// Max |error| [rad].
    pub max: f64,
}

impl JointStats {
    fn push(&mut self, e: f64) {
        self.samples += 1;
        self.sum_sq += e * e;
        self.max = self.max.max(e.abs());
    }

    /// RMS error [rad].
    #[must_use]
    pub fn rms(&self) -> f64 {
        if self.samples == 0 { 0.0 } else { (self.sum_sq / self.samples as f64).sqrt() }
    }
}

/// Tracking error per joint and phase, SSP coordinates `[θ1..θ5, θ0]` and
/// DSP independent coordinates `[φ1, θ1, θ2, θ3, θ0]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrackingMetrics {
    /// Single support, per coordinate.
    pub ssp: [JointStats; 6],
    /// Double support, per independent coordinate.
    pub dsp: [JointStats; 5],
    /// Largest distance of the real front heel from where it struck during
    /// the double supports (constraint drift of the integration) [m].
    pub max_heel_drift: f64,
}

impl TrackingMetrics {
    pub(crate) fn push(&mut self, phase: Phase, error: &[f64]) {
        match phase {
            Phase::Ssp => self.ssp.iter_mut().zip(error).for_each(|(s, e)| s.push(*e)),
            Phase::Dsp => self.dsp.iter_mut().zip(error).for_each(|(s, e)| s.push(*e)),
        }
    }

    /// Largest error over every joint and phase [rad].
    #[must_use]
    pub fn max(&self) -> f64 {
        self.ssp.iter().chain(&self.dsp).map(|s| s.max).fold(0.0, f64::max)
    }
}
