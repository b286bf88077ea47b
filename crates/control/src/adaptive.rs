//! Adaptation of one model scale: the real dynamics taken as
//! `a·(M0, C0, G0)` of the nominal terms (every mass and inertia off by the
//! same factor `a`, which makes the dynamics linear in `a`).
//!
//! With `e = q − q_d`, `s = ė + Λe`, `q̇_r = q̇_d − Λe`, `q̈_r = q̈_d − Λė`
//! and the regressor `Y = M0 q̈_r + C0 q̇_r + G0`, the estimate follows the
//! Slotine–Li law `â̇ = −γ Yᵀs`, projected onto `[a_min, a_max]`
//! (`a_min > 0`). Sampled: at every step `â ← clamp(â − γ dt Yᵀs)` with the
//! step's `dt` (forward Euler), before the torque is formed.
//!
//! - [`Adaptive`] wraps any controller and feeds it `â·terms`.
//! - [`SlotineLi`] is the fixed-model law `τ = M q̈_r + C q̇_r + G − k_D M s −
//!   K sat(s/φ)`; wrapped in [`Adaptive`] with the same `Λ` it is the
//!   Slotine–Li adaptive controller (`ControllerParams::SlotineLi`).
//! - [`SharedScale`] holds `â`: one handle per run, cloned into the SSP and
//!   DSP controllers, so that the estimate — a property of the robot, not of
//!   a phase's coordinates — carries across phase switches.

use crate::params::{ScaleAdaptation, SlotineLiParams, bounds};
use crate::{ControlError, Controller, Diagnostics, DynamicsTerms, PerJoint, Setpoint, State};
use nalgebra::SVector;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// The estimate `â` shared by the controllers of one run (an `f64` in an
/// atomic, `Relaxed`: a run steps its controllers on one thread, so the
/// order is the program's and the run is deterministic). A clone shares the
/// value; [`SharedScale::new`] makes an independent one.
#[derive(Clone)]
pub struct SharedScale {
    bits: Arc<AtomicU64>,
    initial: f64,
}

impl SharedScale {
    /// An estimate starting at `initial` (checked by the controllers that
    /// use it against their `[a_min, a_max]`).
    #[must_use]
    pub fn new(initial: f64) -> Self {
        SharedScale { bits: Arc::new(AtomicU64::new(initial.to_bits())), initial }
    }

    /// The current estimate `â`.
    #[must_use]
    pub fn get(&self) -> f64 {
        f64::from_bits(self.bits.load(Ordering::Relaxed))
    }

    /// The value it started at (and returns to with [`SharedScale::reset`]).
    #[must_use]
    pub fn initial(&self) -> f64 {
        self.initial
    }

    /// Restores the initial value (for every holder of the handle).
    pub fn reset(&self) {
        self.set(self.initial);
    }

    fn set(&self, a: f64) {
        self.bits.store(a.to_bits(), Ordering::Relaxed);
    }

    /// Whether `self` and `other` are the same estimate.
    #[must_use]
    pub fn shares(&self, other: &SharedScale) -> bool {
        Arc::ptr_eq(&self.bits, &other.bits)
    }
}

impl std::fmt::Debug for SharedScale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SharedScale").field("value", &self.get()).field("initial", &self.initial).finish()
    }
}

/// The sliding variable of the adaptation: `(s, q̇_r, q̈_r)` for `s = ė + Λe`.
#[inline]
fn sliding<const N: usize>(
    lambda: &SVector<f64, N>,
    x: &State<N>,
    r: &Setpoint<N>,
) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>) {
    let e = x.q - r.q;
    let ed = x.qd - r.qd;
    let le = lambda.component_mul(&e);
    (ed + le, r.qd - le, r.qdd - lambda.component_mul(&ed))
}

/// The nominal terms scaled by `a`.
#[inline]
fn scaled<const N: usize>(terms: &DynamicsTerms<N>, a: f64) -> DynamicsTerms<N> {
    DynamicsTerms { mass: terms.mass * a, coriolis: terms.coriolis * a, gravity: terms.gravity * a }
}

/// A controller whose model is scaled by an adapted `â` (see the module
/// docs): at each step `â ← clamp(â − γ dt Yᵀs, a_min, a_max)`, then the
/// inner controller steps with `â·terms`.
///
/// [`Controller::reset`] and [`Controller::on_phase_start`] pass to the
/// inner controller and keep `â`: the simulator resets its controllers at
/// every phase switch under the default `IntegralPolicy::Reset`, and the
/// estimate must survive a switch. A fresh estimate is a new handle (a
/// scenario run makes one) or [`SharedScale::reset`].
#[derive(Debug, Clone)]
pub struct Adaptive<C, const N: usize> {
    inner: C,
    lambda: SVector<f64, N>,
    gain: f64,
    min: f64,
    max: f64,
    scale: SharedScale,
}

impl<C: Controller<N>, const N: usize> Adaptive<C, N> {
    /// `inner` with its model scaled by the estimate in `scale`, adapted
    /// with `law` (`gain`, `min`, `max`; its `initial` is the handle's
    /// business, see [`ScaleAdaptation::scale`]) on `s = ė + Λe`.
    ///
    /// # Errors
    /// A gain or bound out of its range ([`ScaleAdaptation`]), `Λ` out of
    /// [`bounds::LAMBDA`] or of the wrong length, or a handle whose value is
    /// outside `[min, max]`.
    pub fn new(
        inner: C,
        law: &ScaleAdaptation,
        lambda: &PerJoint,
        scale: SharedScale,
    ) -> Result<Self, ControlError> {
        law.check()?;
        let lambda = lambda.resolve("lambda", bounds::LAMBDA)?;
        let a = scale.get();
        if !(a >= law.min && a <= law.max) {
            return Err(ControlError::InvalidGain {
                field: "initial".into(),
                value: a,
                allowed: "an estimate within [min, max]",
            });
        }
        Ok(Adaptive { inner, lambda, gain: law.gain, min: law.min, max: law.max, scale })
    }

    /// The estimate's handle (clone it to read `â` after a run).
    #[must_use]
    pub fn scale(&self) -> &SharedScale {
        &self.scale
    }

    /// Uses `scale` from now on (the other phase controller's, so that
    /// both adapt one estimate: `AnyController::share_scale`).
    pub(crate) fn share(&mut self, scale: &SharedScale) {
        self.scale = scale.clone();
    }

    /// The wrapped controller.
    #[must_use]
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Controller<N>, const N: usize> Controller<N> for Adaptive<C, N> {
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, dt: f64) -> SVector<f64, N> {
        let (s, qd_r, qdd_r) = sliding(&self.lambda, x, r);
        let y = terms.torque(&qdd_r, &qd_r);
        let mut a = self.scale.get();
        let next = a - self.gain * dt * y.dot(&s);
        // a period that is not positive, or a non-finite regressor, keeps â
        if dt > 0.0 && next.is_finite() {
            a = next.clamp(self.min, self.max);
            self.scale.set(a);
        }
        self.inner.step(&scaled(terms, a), x, r, dt)
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn on_phase_start(&mut self) {
        self.inner.on_phase_start();
    }

    fn diagnostics(&self) -> Diagnostics<N> {
        self.inner.diagnostics()
    }
}

/// The fixed-model law of Slotine and Li (1987) with mass-weighted
/// damping: `τ = M (q̈_r − k_D s) + C q̇_r + G − K ∘ sat(s/φ)`, `s = ė + Λe`.
///
/// The damping `K_D = k_D M(q)` is symmetric positive definite, as the
/// Lyapunov argument needs, and gives every coordinate the same rate
/// `k_D` [1/s] — a constant torque gain cannot, when the biped's joint
/// inertias span four decades (the swing foot's 1e-3 kg m² against the
/// stance ankle's ~10). With `M, C, G` scaled by `â` (in [`Adaptive`]):
/// `τ = â(Y − k_D M0 s) − K sat(s/φ)`.
#[derive(Debug, Clone)]
pub struct SlotineLi<const N: usize> {
    lambda: SVector<f64, N>,
    damping: f64,
    eta: SVector<f64, N>,
    inv_phi: SVector<f64, N>,
    last: Diagnostics<N>,
}

impl<const N: usize> SlotineLi<N> {
    /// The fixed-model law of `p` (its `adaptation` is not used here).
    ///
    /// # Errors
    /// A gain out of its range, or a per-joint list of the wrong length.
    pub fn new(p: &SlotineLiParams) -> Result<Self, ControlError> {
        if !bounds::KV.contains(p.damping) {
            return Err(ControlError::InvalidGain {
                field: "damping".into(),
                value: p.damping,
                allowed: bounds::KV.text,
            });
        }
        Ok(SlotineLi {
            lambda: p.lambda.resolve("lambda", bounds::LAMBDA)?,
            damping: p.damping,
            eta: p.eta.resolve("eta", bounds::ETA)?,
            inv_phi: p.phi.resolve::<N>("phi", bounds::PHI)?.map(|x| 1.0 / x),
            last: Diagnostics::default(),
        })
    }

    /// The Slotine–Li adaptive controller of `p`: this law in [`Adaptive`]
    /// with the same `Λ` and an estimate of its own (in an
    /// [`AnyController`](crate::AnyController), share it with
    /// `AnyController::share_scale`).
    ///
    /// # Errors
    /// As [`SlotineLi::new`] and [`Adaptive::new`].
    pub fn adaptive(p: &SlotineLiParams) -> Result<Adaptive<Self, N>, ControlError> {
        Adaptive::new(Self::new(p)?, &p.adaptation, &p.lambda, p.adaptation.scale())
            .map_err(|e| e.within("adaptation"))
    }
}

impl<const N: usize> Controller<N> for SlotineLi<N> {
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, _dt: f64) -> SVector<f64, N> {
        let (s, qd_r, qdd_r) = sliding(&self.lambda, x, r);
        let equivalent = terms.torque(&(qdd_r - s * self.damping), &qd_r);
        let switch = s.component_mul(&self.inv_phi).map(|v| v.clamp(-1.0, 1.0));
        let tau = equivalent - self.eta.component_mul(&switch);
        self.last = Diagnostics { s, eta: self.eta, gain: self.eta, equivalent };
        tau
    }

    fn reset(&mut self) {
        self.last = Diagnostics::default();
    }

    fn diagnostics(&self) -> Diagnostics<N> {
        self.last
    }
}
