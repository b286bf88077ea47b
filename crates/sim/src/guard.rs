//! The support guard (beyond the paper): a ZMP-consistent saturation of
//! the commanded motor torques. Whatever the controller asks for, the
//! torque applied is the one nearest to it whose predicted contact forces
//! keep the centre of pressure (CoP) `margin` inside the support and the
//! friction ratio below `friction`, in both phases.
//!
//! The prediction is made on the *nominal* model at the measured state,
//! with the push-response layer's hip-force estimate if the layer is on
//! (`settings.replan`), else with no external force. Each condition is
//! affine in the motor torques `u`:
//!
//! ```text
//! single support:  M_a − (x_hi − x_a − m) F_z ≤ 0,   −M_a + (x_lo − x_a + m) F_z ≤ 0,
//!                  ±F_x − f F_z ≤ 0,
//! double support:  (x_lo + m) Z − P ≤ 0,   P − (x_hi − m) Z ≤ 0,   ±F_x,i − f F_z,i ≤ 0,
//! ```
//!
//! (`M_a` the ground's moment about the stance ankle `x_a`, `F` the ground
//! force; `P = Σ x_i F_z,i` and `Z = Σ F_z,i` over the rear toe and front
//! heel, so `P/Z` is their CoP; in the double support the margin is at
//! most 40 % of the support's length), so the guard solves
//!
//! ```text
//! min ½ (u − u_c)ᵀ W (u − u_c)   subject to   y(u_c) + G (u − u_c) ≤ 0
//! ```
//!
//! with `G` the conditions' gradient (exact: the conditions are affine),
//! by Hildreth's dual coordinate ascent, and where its iterate misses a
//! condition by more than [`TOLERANCE`], exactly (the least-cost KKT point
//! among the active sets). The metric `W` ([`GuardMetric`]) says what gives way: `gauss`
//! (Gauss's principle, the least change of the accelerations in the
//! kinetic metric, `W = M⁻¹` in the single support) or `torque` (the least
//! change of the torques). When nothing is violated the torque passes
//! unchanged, and the cost is one prediction: in the single support the
//! forward dynamics with the ankle moment from the foot's balance
//! ([`biped_model::ChainState::ground_reaction_of_torque`]), in the double
//! support the reduced model's ([`biped_model::DspPredictor`]).
//!
//! The guard does not know the real robot: under a model error, or a push
//! the layer has not estimated yet, the real CoP differs from the
//! predicted one, which is what `margin` is for.

use biped_core::linalg::{SmallCholesky, SmallLu};
use biped_core::{ParamError, check_range};
use biped_model::{ChainState, DspPredictor, PointForce, Reduced, SupportPolygon};
use nalgebra::{SMatrix, SVector, Vector6};
use serde::{Deserialize, Serialize};

/// The support guard's settings (docs/robust.md). Missing fields take
/// their defaults when read from a file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupportGuard {
    /// The predicted CoP is kept this far inside the support \[m\] (default
    /// 0.01; in the double support at most 40 % of the support's length).
    pub margin: f64,
    /// The predicted friction ratio `|F_t| / F_n` of each contact is kept
    /// below this (default 0.5, under the default floor's 0.6).
    pub friction: f64,
    /// The predicted total normal force is kept above this fraction of
    /// the nominal weight `m g` (default 0.5: the CoM does not fall faster
    /// than half of gravity, which would unload the feet).
    pub min_normal: f64,
    /// What gives way when a condition is active (default `gauss`).
    pub metric: GuardMetric,
    /// Keep every motor within its limit too (the robot's motors,
    /// docs/model.md "Motors"; default true): the guarded torque is then
    /// the nearest one that the motors can give *and* whose predicted
    /// contact meets the conditions, so the actuator's clip does not undo
    /// the guard. `false`: the conditions alone (the clip comes after).
    pub motors: bool,
}

impl Default for SupportGuard {
    fn default() -> Self {
        SupportGuard {
            margin: 0.01,
            friction: 0.5,
            min_normal: 0.5,
            metric: GuardMetric::Gauss,
            motors: true,
        }
    }
}

impl SupportGuard {
    /// Validates (field names relative to the settings: `margin`, ...).
    pub(crate) fn validate(&self) -> Result<(), ParamError> {
        check_range("margin", self.margin, 0.0, 1.0)?;
        check_range("friction", self.friction, 1e-3, 10.0)?;
        check_range("min_normal", self.min_normal, 0.0, 1.0)
    }
}

/// The metric of the guard's correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GuardMetric {
    /// The least change of the accelerations, `Δq̈ᵀ M Δq̈` (Gauss's
    /// principle; in the double support in the reduced coordinates, the
    /// torque split's free direction costing almost nothing).
    Gauss,
    /// The least change of the motor torques, `Δuᵀ Δu`.
    Torque,
    /// As `gauss`, with the accelerations of the coordinates other than
    /// the stance ankle (single support: `θ1`; double support: `φ1`, `θ1`)
    /// [`ANKLE_RATIO`] times dearer: the body turns about the ankle and
    /// the rest keeps tracking (an ankle-torque saturation).
    Ankle,
}

/// How much dearer the other coordinates' accelerations are than the
/// stance ankle's with [`GuardMetric::Ankle`].
pub const ANKLE_RATIO: f64 = 100.0;

/// Conditions per phase: two CoP bounds and two friction bounds per
/// contact, and the total normal force; then (`…_M`) two rows per motor
/// for its limits, each in play once the motor is over it.
const K_SSP: usize = 5;
const K_DSP: usize = 7;
const K_SSP_M: usize = K_SSP + 12;
const K_DSP_M: usize = K_DSP + 12;
/// Sweeps of Hildreth's iteration.
const SWEEPS: usize = 60;
/// A condition is met when it is at most this times `1 + max |y(u_c)|`
/// (the largest of the conditions' values at the commanded torque,
/// violated or met: the scale of the forces involved): Hildreth's iterate is
/// kept if it meets every condition so, otherwise the exact optimum is
/// found among the active sets.
pub const TOLERANCE: f64 = 1e-9;
/// The finite step of the gradient [N·m] (the conditions are affine, so
/// the step only sets the rounding).
const STEP: f64 = 1.0;

/// What the guard did at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Guarded {
    /// The motor torques to apply.
    pub u: Vector6<f64>,
    /// `|u − u_c|` [N·m] (0: nothing was violated).
    pub change: f64,
}

impl Guarded {
    /// The guard's result for a robot `a` times the model, whose torques
    /// were judged as `u/a` on the model: `u` and `change` times `a`.
    pub(crate) fn scaled(self, a: f64) -> Guarded {
        Guarded { u: self.u * a, change: self.change * a }
    }
}

impl SupportGuard {
    /// The single-support guard: `tau` commanded (`[τ1..τ5, τ0]`), `st`
    /// the model at the measured state with the stance ankle at `origin`,
    /// `mass` its mass matrix, `external` the forces it should expect,
    /// `support` the stance foot's sole, `limits` the motors' limits
    /// ([`biped_model::MotorLimits::per_motor`] order; used when
    /// [`SupportGuard::motors`] is on).
    #[must_use]
    #[allow(clippy::too_many_arguments)]
    pub fn ssp(
        &self,
        st: &ChainState<'_, 6>,
        mass: &SMatrix<f64, 6, 6>,
        tau: &Vector6<f64>,
        external: &[PointForce],
        origin: f64,
        support: SupportPolygon,
        limits: Option<&[f64; 6]>,
    ) -> Guarded {
        let (lo, hi) = (support.lo, support.hi);
        let (m, f) = (self.margin, self.friction);
        let weight = self.min_normal * st.chain().total_mass() * st.chain().gravity_constant();
        let conditions = |u: &Vector6<f64>| {
            let qdd = st.forward_dynamics(u, external);
            let r = st.ground_reaction_of_torque(u, &qdd, external, origin);
            let (fx, fz, ma) = (r.force.x, r.force.y, r.ankle_moment);
            SVector::<f64, K_SSP>::from_column_slice(&[
                ma - (hi - origin - m) * fz,
                -ma + (lo - origin + m) * fz,
                fx - f * fz,
                -fx - f * fz,
                weight - fz,
            ])
        };
        // W⁻¹ = M A⁻¹ M with A the acceleration weights (Δτ = M Δq̈)
        let w_inv = || {
            Some(match self.metric {
                GuardMetric::Gauss => *mass,
                GuardMetric::Torque => SMatrix::identity(),
                GuardMetric::Ankle => {
                    let a_inv = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::from_fn(|i, _| {
                        if i == 0 { 1.0 } else { 1.0 / ANKLE_RATIO }
                    }));
                    mass * a_inv * mass
                }
            })
        };
        project::<K_SSP, K_SSP_M>(tau, conditions, w_inv, self.limits(limits))
    }

    fn limits<'a>(&self, limits: Option<&'a [f64; 6]>) -> Option<&'a [f64; 6]> {
        limits.filter(|_| self.motors)
    }

    /// The double-support guard: `u` commanded (the six motor torques
    /// after the split), `st` the model at the measured state with the rear
    /// toe at `origin` (the front heel where `st` puts it), `reduced` its
    /// reduced model, `external` the forces it should expect, `limits` the
    /// motors' limits as for [`SupportGuard::ssp`].
    #[must_use]
    pub fn dsp(
        &self,
        st: &ChainState<'_, 7>,
        reduced: &Reduced,
        u: &Vector6<f64>,
        external: &[PointForce],
        origin: f64,
        limits: Option<&[f64; 6]>,
    ) -> Guarded {
        match st.predictor(reduced, external, origin) {
            Some(prediction) => self.dsp_predicted(&prediction, u, limits),
            None => unchanged(u),
        }
    }

    /// [`SupportGuard::dsp`] with the model's predictor at the measured
    /// state already made, with the forces the guard should expect
    /// (`DspPredictor::with_external`): the same torques, bit for bit.
    #[must_use]
    pub fn dsp_predicted(
        &self,
        prediction: &DspPredictor<'_, '_>,
        u: &Vector6<f64>,
        limits: Option<&[f64; 6]>,
    ) -> Guarded {
        let (st, reduced, origin) = (prediction.state(), prediction.reduced(), prediction.origin());
        let heel_x = prediction.heel().x;
        let (lo, hi) = (origin.min(heel_x), origin.max(heel_x));
        let m = self.margin.min(0.4 * (hi - lo));
        let f = self.friction;
        let weight = self.min_normal * st.chain().total_mass() * st.chain().gravity_constant();
        let conditions = |u: &Vector6<f64>| {
            let r = prediction.reactions(u);
            let z = r.toe.y + r.heel.y;
            let p = r.cop * z;
            SVector::<f64, K_DSP>::from_column_slice(&[
                (lo + m) * z - p,
                p - (hi - m) * z,
                r.toe.x - f * r.toe.y,
                -r.toe.x - f * r.toe.y,
                r.heel.x - f * r.heel.y,
                -r.heel.x - f * r.heel.y,
                weight - z,
            ])
        };
        let w_inv = || match self.metric {
            GuardMetric::Gauss | GuardMetric::Ankle => {
                // W = Bᵀ M̂⁻¹ A M̂⁻¹ B + ε I (A the acceleration weights,
                // Δβ̈ = M̂⁻¹ B Δu): the split's free direction (B n = 0)
                // costs ε only
                let b = &reduced.input;
                let acc = SmallCholesky::new(&reduced.mass)?.solve_matrix(b);
                let a = SMatrix::<f64, 5, 5>::from_diagonal(&SVector::from_fn(|i, _| {
                    if self.metric == GuardMetric::Ankle && i >= 2 { ANKLE_RATIO } else { 1.0 }
                }));
                let w = acc.transpose() * a * acc;
                let eps = 1e-6 * w.trace().max(1e-12);
                Some(SmallCholesky::new(&(w + SMatrix::<f64, 6, 6>::identity() * eps))?.inverse())
            }
            GuardMetric::Torque => Some(SMatrix::identity()),
        };
        project::<K_DSP, K_DSP_M>(u, conditions, w_inv, self.limits(limits))
    }
}

fn unchanged(u: &Vector6<f64>) -> Guarded {
    Guarded { u: *u, change: 0.0 }
}

/// The torque nearest to `u` in the metric `W` (`w_inv` gives `W⁻¹`, asked
/// for only when a condition is violated) with the affine `conditions`
/// non-positive and, with `limits`, every motor's torque
/// ([`biped_model::motor_torques`]) within its limit; `u` itself if it
/// already meets them all, or if the prediction or the metric is not
/// available.
///
/// The motors' limits enter as an active set: a motor's bound on one side
/// (`±m_j − L_j ≤ 0`) is put in play when the torque of the last solve had
/// the motor over it (every such bound at once), and the problem is solved
/// again from `u`, at most once per bound. A solve meets the bounds in play at least cost, so
/// when it meets the others too it is the optimum of them all. `KM` is
/// `K + 12`.
fn project<const K: usize, const KM: usize>(
    u: &Vector6<f64>,
    conditions: impl Fn(&Vector6<f64>) -> SVector<f64, K>,
    w_inv: impl FnOnce() -> Option<SMatrix<f64, 6, 6>>,
    limits: Option<&[f64; 6]>,
) -> Guarded {
    debug_assert_eq!(KM, K + 12);
    let y0 = conditions(u);
    if !y0.iter().all(|v| v.is_finite()) {
        return unchanged(u);
    }
    // bound row r: motor r / 2, on the side `+` (m_j ≤ L_j) for even r,
    // `−` (−m_j ≤ L_j) for odd r
    let bound = |r: usize| (r / 2, if r.is_multiple_of(2) { 1.0 } else { -1.0 });
    // the bounds not in play that `v` is over, put in play; false if there
    // is none
    let over = |v: &Vector6<f64>, play: &mut [bool; 12]| -> bool {
        let Some(limits) = limits else { return false };
        let m = biped_model::motor_torques(&(*v).into());
        let mut any = false;
        for (r, p) in play.iter_mut().enumerate() {
            let (j, side) = bound(r);
            if !*p && side * m[j] > limits[j] {
                *p = true;
                any = true;
            }
        }
        any
    };
    let mut play = [false; 12];
    if y0.max() <= 0.0 && !over(u, &mut play) {
        return unchanged(u);
    }
    let Some(w_inv) = w_inv() else { return unchanged(u) };
    let mut g = SMatrix::<f64, K, 6>::zeros();
    for j in 0..6 {
        let mut e = *u;
        e[j] += STEP;
        g.set_column(j, &((conditions(&e) - y0) / STEP));
    }
    if !g.iter().all(|v| v.is_finite()) {
        return unchanged(u);
    }
    let mut result = unchanged(u);
    for _ in 0..=12 {
        let du = match limits.filter(|_| play.contains(&true)) {
            // the contact's conditions alone: the small problem
            None => solve(&y0, &g, &w_inv),
            // with the motors' bounds in play; a bound not in play is a row
            // that is always met and has no gradient
            Some(limits) => {
                let mut yk = SVector::<f64, KM>::from_element(-1.0);
                let mut gk = SMatrix::<f64, KM, 6>::zeros();
                yk.fixed_rows_mut::<K>(0).copy_from(&y0);
                gk.fixed_rows_mut::<K>(0).copy_from(&g);
                let m = biped_model::motor_torques(&(*u).into());
                for r in (0..12).filter(|&r| play[r]) {
                    let (j, side) = bound(r);
                    yk[K + r] = side * m[j] - limits[j];
                    // ∂m_j/∂u: the motor map is linear, its row j
                    for i in 0..6 {
                        let mut e = [0.0; 6];
                        e[i] = 1.0;
                        gk[(K + r, i)] = side * biped_model::motor_torques(&e)[j];
                    }
                }
                solve(&yk, &gk, &w_inv)
            }
        };
        let Some(du) = du else { return result };
        result = Guarded { u: u + du, change: du.norm() };
        if !over(&result.u, &mut play) {
            break;
        }
    }
    result
}

/// The least `½ Δuᵀ W Δu` with `y0 + G Δu ≤ 0` (`W⁻¹` given), by
/// Hildreth's dual coordinate ascent and, where its iterate misses a
/// condition by more than [`TOLERANCE`], exactly: for the contact's
/// conditions alone (`N` ≤ 7) among all their active sets, with the motors'
/// bounds (`N` = `K + 12`) among the active sets of at most six rows that
/// have a gradient ([`best_active_set`]); `None` if it is not finite.
fn solve<const N: usize>(
    y0: &SVector<f64, N>,
    g: &SMatrix<f64, N, 6>,
    w_inv: &SMatrix<f64, 6, 6>,
) -> Option<Vector6<f64>> {
    // dual: max −½ λᵀHλ − λᵀb, λ ≥ 0, H = G W⁻¹ Gᵀ, b = −y0; Δu = −W⁻¹Gᵀλ
    let gw = g * w_inv;
    let h: SMatrix<f64, N, N> = gw * g.transpose();
    let b = -y0;
    let mut lambda = SVector::<f64, N>::zeros();
    for _ in 0..SWEEPS {
        for i in 0..N {
            if !(h[(i, i)] > 1e-12) {
                continue;
            }
            let rest = (h.row(i) * lambda)[0] - h[(i, i)] * lambda[i];
            lambda[i] = (-(b[i] + rest) / h[(i, i)]).max(0.0);
        }
    }
    // Hildreth's iterate, if it meets every condition within the
    // tolerance; otherwise the exact optimum among the active sets (the
    // KKT point of least cost: multipliers ≥ 0, every condition met)
    let tol = TOLERANCE * (1.0 + y0.amax());
    let met = |l: &SVector<f64, N>| (y0 - h * l).iter().all(|v| *v <= tol);
    if N > K_DSP && !met(&lambda) {
        // with motor bounds in play: the active sets of at most six rows
        // (the gradients live in six dimensions, so a KKT point needs no
        // more: Carathéodory), first among the rows the iterate has active
        // or violated (the usual case: a few), then among all
        let resid = y0 - h * lambda;
        let likely = |i: usize| lambda[i] > 0.0 || resid[i] > tol;
        if let Some(l) =
            best_active_set(y0, &h, &met, likely).or_else(|| best_active_set(y0, &h, &met, |_| true))
        {
            lambda = l;
        }
    } else if !met(&lambda) {
        // the contact's conditions alone (at most 2⁷ active sets)
        let mut best: Option<(f64, SVector<f64, N>)> = None;
        for mask in 1u32..(1 << N) {
            let on = |i: usize| mask & (1 << i) != 0;
            let mut ha = SMatrix::<f64, N, N>::identity();
            let mut ya = SVector::<f64, N>::zeros();
            for i in (0..N).filter(|&i| on(i)) {
                ya[i] = y0[i];
                for j in (0..N).filter(|&j| on(j)) {
                    ha[(i, j)] = h[(i, j)];
                }
            }
            let Some(l) = SmallLu::new(&ha).map(|lu| lu.solve(&ya)) else { continue };
            if !l.iter().all(|v| v.is_finite() && *v >= 0.0) || !met(&l) {
                continue;
            }
            let cost = 0.5 * (l.transpose() * h * l)[0];
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, l));
            }
        }
        if let Some((_, l)) = best {
            lambda = l;
        }
    }
    let du = -(gw.transpose() * lambda);
    du.iter().all(|v| v.is_finite()).then_some(du)
}

/// The least-cost KKT point of the dual over the active sets of at most
/// six rows that have a gradient, taken `among` the rows: multipliers ≥ 0
/// solving `H_SS λ_S = y0_S`, every condition `met`.
fn best_active_set<const N: usize>(
    y0: &SVector<f64, N>,
    h: &SMatrix<f64, N, N>,
    met: &impl Fn(&SVector<f64, N>) -> bool,
    among: impl Fn(usize) -> bool,
) -> Option<SVector<f64, N>> {
    let mut rows = [0usize; N];
    let mut n = 0;
    for i in (0..N).filter(|&i| h[(i, i)] > 1e-12 && among(i)) {
        rows[n] = i;
        n += 1;
    }
    let rows = &rows[..n];
    let mut best: Option<(f64, SVector<f64, N>)> = None;
    let mut set = [0usize; 6];
    // every subset of `rows` of size 1..=6, in lexicographic order
    for k in 1..=rows.len().min(6) {
        let mut idx = [0usize; 6];
        for (a, i) in idx.iter_mut().enumerate() {
            *i = a;
        }
        loop {
            for (s, &i) in set.iter_mut().zip(&idx[..k]) {
                *s = rows[i];
            }
            let mut ha = SMatrix::<f64, 6, 6>::identity();
            let mut ya = SVector::<f64, 6>::zeros();
            for a in 0..k {
                ya[a] = y0[set[a]];
                for c in 0..k {
                    ha[(a, c)] = h[(set[a], set[c])];
                }
            }
            if let Some(ls) = SmallLu::new(&ha).map(|lu| lu.solve(&ya))
                && ls.iter().take(k).all(|v| v.is_finite() && *v >= 0.0)
            {
                let mut l = SVector::<f64, N>::zeros();
                for a in 0..k {
                    l[set[a]] = ls[a];
                }
                if met(&l) {
                    let cost = 0.5 * (0..k).map(|a| ls[a] * ya[a]).sum::<f64>();
                    if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                        best = Some((cost, l));
                    }
                }
            }
            // the next combination
            let Some(p) = (0..k).rev().find(|&p| idx[p] < rows.len() - k + p) else { break };
            idx[p] += 1;
            for q in p + 1..k {
                idx[q] = idx[q - 1] + 1;
            }
        }
    }
    best.map(|(_, l)| l)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The projection onto one half-space in the Euclidean metric is the
    /// textbook one, and onto two the corner.
    #[test]
    fn projection_onto_half_spaces() {
        let u = Vector6::new(1.0, 2.0, 0.0, 0.0, 0.0, 0.0);
        let id = SMatrix::<f64, 6, 6>::identity();
        // x0 ≤ 0.5
        let one =
            project::<1, 13>(&u, |v: &Vector6<f64>| SVector::<f64, 1>::new(v[0] - 0.5), || Some(id), None);
        assert!((one.u - Vector6::new(0.5, 2.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((one.change - 0.5).abs() < 1e-12);
        // x0 + x1 ≤ 1 and x1 ≤ 0.2: the corner (0.8, 0.2)
        let two = project::<2, 14>(
            &u,
            |v: &Vector6<f64>| SVector::<f64, 2>::new(v[0] + v[1] - 1.0, v[1] - 0.2),
            || Some(id),
            None,
        );
        assert!((two.u - Vector6::new(0.8, 0.2, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-9, "{}", two.u);
        // inside: unchanged
        let none =
            project::<1, 13>(&u, |v: &Vector6<f64>| SVector::<f64, 1>::new(v[0] - 5.0), || Some(id), None);
        assert_eq!(none.u, u);
        assert_eq!(none.change, 0.0);
    }

    /// In a weighted metric the correction goes along `W⁻¹ g`.
    #[test]
    fn the_metric_sets_the_direction() {
        let u = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut w_inv = SMatrix::<f64, 6, 6>::identity();
        w_inv[(0, 1)] = 0.5;
        w_inv[(1, 0)] = 0.5;
        let r = project::<1, 13>(&u, |v: &Vector6<f64>| SVector::<f64, 1>::new(v[0]), || Some(w_inv), None);
        // Δu ∥ W⁻¹ e0 = (1, 0.5, 0, ...), with Δu0 = −1
        assert!((r.u - Vector6::new(0.0, -0.5, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-12, "{}", r.u);
    }
}
