//! Sliding-mode control with `sgn`, with a boundary layer, and with the
//! fuzzy-regulated switching gain (the paper's regulator in closed form,
//! `biped_fuzzy::PaperRegulator`, equal to the general exact engine).

use crate::params::{EtaRule, FuzzyScope, ModelBound, SlidingModeParams, Switching, bounds};
use crate::{ControlError, Controller, Diagnostics, DynamicsTerms, Setpoint, State};
use biped_fuzzy::{PaperRegulator, Regulator};
use nalgebra::{SMatrix, SVector};
use std::sync::Arc;

/// The regulator of a fuzzy sliding mode: the paper's in closed form (the
/// default, inline), or any [`Regulator`] given by the user.
#[derive(Debug, Clone)]
enum Eta {
    Paper(PaperRegulator),
    Custom(Arc<dyn Regulator>),
}

impl Eta {
    #[inline]
    fn eval(&self, x: f64) -> f64 {
        match self {
            Eta::Paper(r) => r.eval(x),
            Eta::Custom(r) => r.eval(x),
        }
    }
}

/// `|A| |x|` (entrywise absolute values), summed as `A.abs() * x.abs()` is
/// (over the columns in order), without forming `|A|`.
#[inline]
fn abs_mul<const N: usize>(a: &SMatrix<f64, N, N>, x: &SVector<f64, N>) -> SVector<f64, N> {
    SVector::from_fn(|i, _| {
        let mut s = a[(i, 0)].abs() * x[0].abs();
        for j in 1..N {
            s += a[(i, j)].abs() * x[j].abs();
        }
        s
    })
}

#[derive(Debug, Clone)]
enum Bound<const N: usize> {
    Constant(SVector<f64, N>),
    Relative(f64),
}

#[derive(Debug, Clone)]
struct Fuzzy<const N: usize> {
    regulator: Eta,
    inv_phi: SVector<f64, N>,
    /// 1 / η̂(saturated) if normalising, else 1.
    scale: f64,
    scope: FuzzyScope,
}

/// Sliding-mode controller (Eq. 43–53) with the switching-gain rule of §5.
///
/// With `e = q − q_d` and the integral `∫e` kept by the controller:
/// `s = ė + 2Λe + Λ²∫e`, `q̇_r = q̇_d − 2Λe − Λ²∫e`, `q̈_r = q̈_d − 2Λė − Λ²e`,
/// `τ = M q̈_r + C q̇_r + G − K ∘ switch(s)`, `K = F + η` (or, with the
/// fuzzy rule, `F + η_max η̂(s/φ)` or `(F + η_max) η̂(s/φ)`).
/// The integral is advanced with the step's `dt` (forward Euler) before `s`
/// is formed.
#[derive(Debug, Clone)]
pub struct SlidingMode<const N: usize> {
    lambda: SVector<f64, N>,
    eta: SVector<f64, N>,
    bound: Bound<N>,
    /// `1/φ` of the boundary layer, `None` for `sgn`.
    inv_layer: Option<SVector<f64, N>>,
    fuzzy: Option<Fuzzy<N>>,
    integral: SVector<f64, N>,
    last: Diagnostics<N>,
}

impl<const N: usize> SlidingMode<N> {
    /// Validates the parameters and builds the fuzzy regulator if any.
    pub fn new(p: &SlidingModeParams) -> Result<Self, ControlError> {
        let bound = match &p.bound {
            ModelBound::Constant(f) => Bound::Constant(f.resolve("bound", bounds::BOUND)?),
            ModelBound::Relative(r) => {
                if !bounds::RELATIVE.contains(*r) {
                    return Err(ControlError::InvalidGain {
                        field: "bound".into(),
                        value: *r,
                        allowed: bounds::RELATIVE.text,
                    });
                }
                Bound::Relative(*r)
            }
        };
        let inv_layer = match &p.switching {
            Switching::Sign => None,
            Switching::Saturation { phi } => {
                Some(phi.resolve::<N>("switching.phi", bounds::PHI)?.map(|x| 1.0 / x))
            }
        };
        let fuzzy = match &p.eta_rule {
            EtaRule::Constant => None,
            EtaRule::Fuzzy { phi, sets, normalize, scope } => {
                let mut sets = *sets;
                sets.phi = 1.0;
                let regulator = Eta::Paper(PaperRegulator::new(sets)?);
                let top = regulator.eval(1.0e3);
                let scale = if *normalize { 1.0 / top } else { 1.0 };
                Some(Fuzzy {
                    regulator,
                    inv_phi: phi.resolve::<N>("eta_rule.phi", bounds::PHI)?.map(|x| 1.0 / x),
                    scale,
                    scope: *scope,
                })
            }
        };
        Ok(SlidingMode {
            lambda: p.lambda.resolve("lambda", bounds::LAMBDA)?,
            eta: p.eta.resolve("eta", bounds::ETA)?,
            bound,
            inv_layer,
            fuzzy,
            integral: SVector::zeros(),
            last: Diagnostics::default(),
        })
    }

    /// Like [`SlidingMode::new`] with the fuzzy rule's regulator replaced
    /// by `regulator` (e.g. a user's `biped_fuzzy::Engine<1>` over `s/φ`):
    /// `p.eta_rule` must be [`EtaRule::Fuzzy`], whose `phi`, `normalize`
    /// (dividing by `regulator(1000)`) and `scope` apply; its `sets` are
    /// not used.
    ///
    /// # Errors
    /// As [`SlidingMode::new`]; [`ControlError::InvalidGain`] (field
    /// `eta_rule`) if the rule is not fuzzy or the regulator's saturated
    /// output to normalise by is not finite and `> 0`.
    pub fn with_regulator(
        p: &SlidingModeParams,
        regulator: Arc<dyn Regulator>,
    ) -> Result<Self, ControlError> {
        let mut c = Self::new(p)?;
        let Some(fz) = c.fuzzy.as_mut() else {
            return Err(ControlError::InvalidGain {
                field: "eta_rule".into(),
                value: f64::NAN,
                allowed: "the fuzzy rule (a regulator needs its φ, normalisation and scope)",
            });
        };
        let top = regulator.eval(1.0e3);
        if matches!(p.eta_rule, EtaRule::Fuzzy { normalize: true, .. }) {
            if !(top.is_finite() && top > 0.0) {
                return Err(ControlError::InvalidGain {
                    field: "eta_rule".into(),
                    value: top,
                    allowed: "a regulator whose output at s/φ = 1000 is finite and > 0 (to normalise by)",
                });
            }
            fz.scale = 1.0 / top;
        }
        fz.regulator = Eta::Custom(regulator);
        Ok(c)
    }

    /// The error integral `∫e`.
    #[must_use]
    pub fn integral(&self) -> &SVector<f64, N> {
        &self.integral
    }

    /// Replaces the error integral (e.g. to map it across a phase switch;
    /// [`Controller::reset`] zeroes it).
    pub fn set_integral(&mut self, integral: SVector<f64, N>) {
        self.integral = integral;
    }

    /// Applies `policy` at a phase switch: `Reset` zeroes the integral;
    /// `Carry` leaves it.
    pub fn on_switch(&mut self, policy: crate::IntegralPolicy) {
        if policy == crate::IntegralPolicy::Reset {
            self.integral = SVector::zeros();
        }
    }

    /// The normalised fuzzy output `η̂(s)` for `s` in units of `φ`
    /// (`None` without the fuzzy rule).
    #[must_use]
    pub fn fuzzy_eta(&self, s_over_phi: f64) -> Option<f64> {
        self.fuzzy.as_ref().map(|f| f.regulator.eval(s_over_phi) * f.scale)
    }
}

impl<const N: usize> Controller<N> for SlidingMode<N> {
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, dt: f64) -> SVector<f64, N> {
        let e = x.q - r.q;
        let ed = x.qd - r.qd;
        self.integral += e * dt;
        let l = &self.lambda;
        let l2 = l.component_mul(l);
        let qd_r = r.qd - (e.component_mul(l) * 2.0) - l2.component_mul(&self.integral);
        let qdd_r = r.qdd - (ed.component_mul(l) * 2.0) - l2.component_mul(&e);
        let s = x.qd - qd_r;
        let equivalent = terms.torque(&qdd_r, &qd_r);
        let f = match &self.bound {
            Bound::Constant(f) => *f,
            Bound::Relative(rho) => {
                (abs_mul(&terms.mass, &qdd_r) + abs_mul(&terms.coriolis, &qd_r) + terms.gravity.abs()) * *rho
            }
        };
        let mut eta = self.eta;
        let mut gain = f + eta;
        if let Some(fz) = &self.fuzzy {
            for i in 0..N {
                let h = fz.regulator.eval(s[i] * fz.inv_phi[i]) * fz.scale;
                match fz.scope {
                    FuzzyScope::Eta => {
                        eta[i] = self.eta[i] * h;
                        gain[i] = f[i] + eta[i];
                    }
                    FuzzyScope::Gain => {
                        eta[i] = self.eta[i] * h;
                        gain[i] = (f[i] + self.eta[i]) * h;
                    }
                }
            }
        }
        let switch = match &self.inv_layer {
            None => s.map(|v| {
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }),
            Some(inv) => s.component_mul(inv).map(|v| v.clamp(-1.0, 1.0)),
        };
        let tau = equivalent - gain.component_mul(&switch);
        self.last = Diagnostics { s, eta, gain, equivalent };
        tau
    }

    fn reset(&mut self) {
        self.integral = SVector::zeros();
        self.last = Diagnostics::default();
    }

    fn diagnostics(&self) -> Diagnostics<N> {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `abs_mul` is `A.abs() * x.abs()` bit for bit.
    #[test]
    fn abs_mul_equals_the_dense_product_bit_for_bit() {
        let a = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
            ((i * 7 + j * 13) % 11) as f64 * 0.37 - 1.9 + (j as f64).sin()
        });
        let x = SVector::<f64, 6>::from_fn(|i, _| (i as f64 * 1.3).cos() * 3.1);
        let (p, q) = (abs_mul(&a, &x), a.abs() * x.abs());
        assert!(p.iter().zip(q.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "{p} vs {q}");
    }
}
