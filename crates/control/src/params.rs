//! Controller parameters (RON-friendly), validated when a controller is built.

use crate::ControlError;
use biped_fuzzy::PaperEtaParams;
use nalgebra::SVector;

/// A gain for every joint: one value for all, or one per joint.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(untagged))]
pub enum PerJoint {
    /// The same value for every joint.
    All(f64),
    /// One value per joint (length must match the phase's coordinates).
    Each(Vec<f64>),
}

impl PerJoint {
    /// The `N` values, checked: finite and `> 0` (or `≥ 0` with `allow_zero`).
    pub fn resolve<const N: usize>(
        &self,
        field: &str,
        range: Range,
    ) -> Result<SVector<f64, N>, ControlError> {
        let v: SVector<f64, N> = match self {
            PerJoint::All(x) => SVector::repeat(*x),
            PerJoint::Each(xs) => {
                if xs.len() != N {
                    return Err(ControlError::WrongLength {
                        field: field.into(),
                        len: xs.len(),
                        expected: N,
                    });
                }
                SVector::from_column_slice(xs)
            }
        };
        for (i, &x) in v.iter().enumerate() {
            if !range.contains(x) {
                return Err(ControlError::InvalidGain {
                    field: format!("{field}[{i}]"),
                    value: x,
                    allowed: range.text,
                });
            }
        }
        Ok(v)
    }

    fn values(&self) -> &[f64] {
        match self {
            PerJoint::All(x) => std::slice::from_ref(x),
            PerJoint::Each(v) => v,
        }
    }
}

/// An allowed range of a gain (inclusive), with its text for messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lowest value.
    pub lo: f64,
    /// Highest value.
    pub hi: f64,
    /// `"a finite value in [lo, hi]"`, with the unit.
    pub text: &'static str,
}

impl Range {
    /// Whether `x` is finite and in the range.
    #[must_use]
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite() && x >= self.lo && x <= self.hi
    }
}

/// Bounds of every gain: wide enough for any sensible design, tight
/// enough that a typo (1e300) is an error and not a diverging run.
pub mod bounds {
    use super::Range;
    /// CTM position gain `K_p` [1/s²].
    pub const KP: Range = Range { lo: 1e-3, hi: 1e6, text: "a finite value in [1e-3, 1e6] 1/s²" };
    /// CTM velocity gain `K_v` [1/s].
    pub const KV: Range = Range { lo: 1e-3, hi: 1e4, text: "a finite value in [1e-3, 1e4] 1/s" };
    /// Sliding-surface slope `Λ` [1/s] (`Λ·dt ≤ 1` at 1 kHz).
    pub const LAMBDA: Range = Range { lo: 1e-3, hi: 1e3, text: "a finite value in [1e-3, 1e3] 1/s" };
    /// Switching gain `η` [N·m] (0: none).
    pub const ETA: Range = Range { lo: 0.0, hi: 1e4, text: "a finite value in [0, 1e4] N m" };
    /// Constant model-error bound `F` [N·m].
    pub const BOUND: Range = Range { lo: 0.0, hi: 1e4, text: "a finite value in [0, 1e4] N m" };
    /// Relative model-error bound `ρ` (a fraction of the model terms).
    pub const RELATIVE: Range = Range { lo: 0.0, hi: 10.0, text: "a finite value in [0, 10]" };
    /// Boundary-layer or fuzzy-scale width `φ` [rad/s].
    pub const PHI: Range = Range { lo: 1e-6, hi: 1e3, text: "a finite value in [1e-6, 1e3] rad/s" };
    /// Adaptation gain `γ` [1/(N m rad)] (0: the scale stays at its initial value).
    pub const GAMMA: Range = Range { lo: 0.0, hi: 1e4, text: "a finite value in [0, 1e4] 1/(N m rad)" };
    /// Model scale `a` and its bounds `a_min`, `a_max` (dimensionless, `> 0`).
    pub const SCALE: Range = Range { lo: 1e-3, hi: 1e3, text: "a finite value in [1e-3, 1e3]" };
}

/// Computed torque: `τ = M(q̈_d − K_v ė − K_p e) + C q̇ + G`, `e = q − q_d`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ComputedTorqueParams {
    /// Position gain `K_p` [1/s²].
    pub kp: PerJoint,
    /// Velocity gain `K_v` [1/s].
    pub kv: PerJoint,
}

/// The bound `F` of the model error in Eq. 51, `k_i ≥ F_i + η_i`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ModelBound {
    /// A constant bound per joint [N·m].
    Constant(PerJoint),
    /// An assumed relative parameter error `ρ` applied to the model's own
    /// terms: `F = ρ (|M| |q̈_r| + |C| |q̇_r| + |G|)`, element-wise absolute
    /// values (exact if every entry of `M`, `C`, `G` is off by at most `ρ`).
    Relative(f64),
}

/// The discontinuity of the switching term.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Switching {
    /// `sgn(s)` (Eq. 47).
    Sign,
    /// `sat(s/φ)` inside a boundary layer of thickness `φ` (Eq. 52–53).
    Saturation {
        /// Boundary-layer thickness `φ` [rad/s].
        phi: PerJoint,
    },
}

/// Which gain the fuzzy output scales (the paper is ambiguous).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum FuzzyScope {
    /// `K = F + η_max η̂(s)`: only `η` is regulated, the model-error bound
    /// `F` always switches in full (the literal reading of §5).
    Eta,
    /// `K = (F + η_max) η̂(s)`: the whole switching gain is regulated.
    Gain,
}

/// How the sliding condition's `η` is chosen.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EtaRule {
    /// `η = η_max`, constant (ordinary SMC).
    Constant,
    /// The paper's fuzzy regulator: `η̂(s_i / φ_i)` on `[0, 1]` from the 11
    /// input sets and Table 1's rules.
    Fuzzy {
        /// Scale of `s` for the fuzzy input sets [rad/s].
        phi: PerJoint,
        /// Membership functions (in units of `φ`).
        sets: PaperEtaParams,
        /// Divide `η̂` by its value for `|s| ≥ φ` (0.933 with the default
        /// sets), so that the gain outside the layer is `η_max` exactly, as
        /// for the other variants (fair comparison).
        normalize: bool,
        /// What the fuzzy output scales.
        scope: FuzzyScope,
    },
}

/// Sliding-mode control (Eq. 43–53): `s = ė + 2Λe + Λ²∫e`,
/// `τ = M q̈_r + C q̇_r + G − K ∘ switch(s)`, `K = F + η`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SlidingModeParams {
    /// `Λ` [1/s].
    pub lambda: PerJoint,
    /// `η` (constant) or `η_max` (fuzzy) [N·m].
    pub eta: PerJoint,
    /// Model-error bound `F`.
    pub bound: ModelBound,
    /// `sgn` or `sat`.
    pub switching: Switching,
    /// Constant or fuzzy `η`.
    pub eta_rule: EtaRule,
}

/// The adaptation of one model scale `a` (real dynamics `a·(M0, C0, G0)`):
/// `â̇ = −γ Yᵀs` projected onto `[min, max]`, starting at `initial`
/// (`crate::Adaptive`, docs/control.md).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ScaleAdaptation {
    /// Adaptation gain `γ` [1/(N m rad)], in [`bounds::GAMMA`].
    pub gain: f64,
    /// `â` at the start of a run (1: the nominal model), in `[min, max]`.
    pub initial: f64,
    /// `a_min`, in [`bounds::SCALE`].
    pub min: f64,
    /// `a_max`, in [`bounds::SCALE`] and `≥ min`.
    pub max: f64,
}

impl ScaleAdaptation {
    /// The first field out of its range: `(field, value, allowed)`.
    fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        if !bounds::GAMMA.contains(self.gain) {
            return Some(("gain", self.gain, bounds::GAMMA.text));
        }
        if !bounds::SCALE.contains(self.min) {
            return Some(("min", self.min, bounds::SCALE.text));
        }
        if !(bounds::SCALE.contains(self.max) && self.max >= self.min) {
            return Some(("max", self.max, "a finite value in [1e-3, 1e3], at least `min`"));
        }
        if !(self.initial >= self.min && self.initial <= self.max) {
            return Some(("initial", self.initial, "a value in [min, max]"));
        }
        None
    }

    /// Checks the gain and the bounds (field names as in the file).
    ///
    /// # Errors
    /// [`ControlError::InvalidGain`] naming the first field out of range.
    pub fn check(&self) -> Result<(), ControlError> {
        match self.invalid() {
            None => Ok(()),
            Some((field, value, allowed)) => {
                Err(ControlError::InvalidGain { field: field.into(), value, allowed })
            }
        }
    }

    /// A new estimate at `initial`.
    #[must_use]
    pub fn scale(&self) -> crate::SharedScale {
        crate::SharedScale::new(self.initial)
    }
}

impl biped_core::Validate for ScaleAdaptation {
    fn validate(&self) -> Result<(), biped_core::ParamError> {
        match self.invalid() {
            None => Ok(()),
            Some((field, value, allowed)) => Err(biped_core::ParamError::new(field, value, allowed)),
        }
    }
}

/// The Slotine–Li adaptive controller (`crate::SlotineLi`):
/// `τ = â(Y − k_D M0 s) − K ∘ sat(s/φ)`, `Y = M0 q̈_r + C0 q̇_r + G0`,
/// `s = ė + Λe`, with `â` adapted by `adaptation` on the same `s`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SlotineLiParams {
    /// `Λ` [1/s].
    pub lambda: PerJoint,
    /// Damping rate `k_D` [1/s] (`K_D = k_D M`), in [`bounds::KV`].
    pub damping: f64,
    /// Switching gain `K` [N·m] (0: none).
    pub eta: PerJoint,
    /// Boundary layer `φ` [rad/s] of the switching term.
    pub phi: PerJoint,
    /// The scale's adaptation.
    pub adaptation: ScaleAdaptation,
}

/// Any controller of this crate, as read from a file.
// Read once per run: the size difference between variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ControllerParams {
    /// Computed torque.
    ComputedTorque(ComputedTorqueParams),
    /// Sliding mode (ordinary, boundary layer or fuzzy, by its fields).
    SlidingMode(SlidingModeParams),
    /// Slotine–Li adaptive control of one model scale.
    SlotineLi(SlotineLiParams),
}

impl biped_core::Validate for ControllerParams {
    /// Checks what does not depend on the number of joints (scalar gains
    /// and the fuzzy sets); lengths are checked when a controller is built.
    fn validate(&self) -> Result<(), biped_core::ParamError> {
        let check = |g: &PerJoint, field: &str, range: Range| -> Result<(), biped_core::ParamError> {
            for (i, x) in g.values().iter().enumerate() {
                if !range.contains(*x) {
                    return Err(biped_core::ParamError::new(format!("{field}[{i}]"), x, range.text));
                }
            }
            Ok(())
        };
        match self {
            ControllerParams::ComputedTorque(p) => {
                check(&p.kp, "kp", bounds::KP)?;
                check(&p.kv, "kv", bounds::KV)
            }
            ControllerParams::SlidingMode(p) => {
                check(&p.lambda, "lambda", bounds::LAMBDA)?;
                check(&p.eta, "eta", bounds::ETA)?;
                match &p.bound {
                    ModelBound::Constant(f) => check(f, "bound", bounds::BOUND)?,
                    ModelBound::Relative(r) => {
                        if !bounds::RELATIVE.contains(*r) {
                            return Err(biped_core::ParamError::new("bound", r, bounds::RELATIVE.text));
                        }
                    }
                }
                if let Switching::Saturation { phi } = &p.switching {
                    check(phi, "switching.phi", bounds::PHI)?;
                }
                if let EtaRule::Fuzzy { phi, sets, .. } = &p.eta_rule {
                    check(phi, "eta_rule.phi", bounds::PHI)?;
                    biped_fuzzy::paper_eta_regulator(*sets).map_err(|e| {
                        biped_core::ParamError::new("eta_rule.sets", e, "a valid set of memberships")
                    })?;
                }
                Ok(())
            }
            ControllerParams::SlotineLi(p) => {
                check(&p.lambda, "lambda", bounds::LAMBDA)?;
                if !bounds::KV.contains(p.damping) {
                    return Err(biped_core::ParamError::new("damping", p.damping, bounds::KV.text));
                }
                check(&p.eta, "eta", bounds::ETA)?;
                check(&p.phi, "phi", bounds::PHI)?;
                p.adaptation.validate().map_err(|e| e.within("adaptation"))
            }
        }
    }
}

/// What happens to a controller's error integral at a phase switch or leg
/// swap, when the coordinates change meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum IntegralPolicy {
    /// Start from zero in every phase (default): no memory of errors
    /// measured in other coordinates.
    #[default]
    Reset,
    /// Keep the integral of each phase's controller from its previous
    /// occurrence (same coordinates, other leg).
    Carry,
}

#[cfg(test)]
mod bound_tests {
    use super::*;
    use biped_core::Validate;

    /// Every gain is refused just outside its range, by name and with the
    /// range in the message, at load and when a controller is built.
    #[test]
    fn gains_outside_their_bounds_are_refused_by_name() {
        let ctm = |kp: f64, kv: f64| {
            ControllerParams::ComputedTorque(ComputedTorqueParams {
                kp: PerJoint::All(kp),
                kv: PerJoint::All(kv),
            })
        };
        assert!(ctm(100.0, 20.0).validate().is_ok());
        for (p, field) in
            [(ctm(2e6, 20.0), "kp[0]"), (ctm(100.0, 0.0), "kv[0]"), (ctm(f64::NAN, 1.0), "kp[0]")]
        {
            let e = p.validate().unwrap_err();
            assert_eq!(e.field, field);
            assert!(e.allowed.contains('['), "{e}");
            assert!(crate::AnyController::<2>::new(&p).is_err());
        }
        assert!(bounds::LAMBDA.contains(1e3) && !bounds::LAMBDA.contains(1.0001e3));
        assert!(bounds::ETA.contains(0.0) && !bounds::ETA.contains(-1e-12));
        assert!(!bounds::PHI.contains(0.0) && !bounds::RELATIVE.contains(f64::INFINITY));
    }
}
