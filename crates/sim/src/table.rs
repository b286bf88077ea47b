//! The plan tabulated at the control rate.

use crate::SimError;
use biped_gait::{GaitPlan, Reference};

/// The references of a plan at every control sample `t_k = k·dt`,
/// `k = 0 … round(duration/dt) − 1`: evaluate the plan once and run it as
/// often as needed (sweeps, benchmarks); a run on a table is bit-identical
/// to a run that evaluates the plan live.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceTable {
    dt: f64,
    refs: Vec<Reference>,
}

impl ReferenceTable {
    /// Tabulates `plan` at period `dt` \[s\].
    pub fn new(plan: &GaitPlan, dt: f64) -> Result<Self, SimError> {
        biped_core::check_range("control_dt", dt, 1e-6, 0.1)?;
        let n = (plan.duration() / dt).round() as usize;
        let refs = (0..n).map(|k| plan.reference(k as f64 * dt)).collect::<Result<Vec<_>, _>>()?;
        Ok(ReferenceTable { dt, refs })
    }

    /// The control period \[s\].
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The references, one per sample.
    #[must_use]
    pub fn references(&self) -> &[Reference] {
        &self.refs
    }
}
