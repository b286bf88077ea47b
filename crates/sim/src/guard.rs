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
//! and, with the motors' limits (`motors`), every motor within its limit,
//! exactly, by Goldfarb and Idnani's dual active-set method (to
//! [`TOLERANCE`]). The metric `W` ([`GuardMetric`]) says what gives way: `gauss`
//! (Gauss's principle, the least change of the accelerations in the
//! kinetic metric, `W = M⁻¹` in the single support), `torque` (the least
//! change of the torques), or the weighted accelerations of `ankle` and
//! `task`. When nothing is violated the torque passes unchanged, and the
//! cost is one prediction: in the single support the forward dynamics
//! with the ankle moment from the foot's balance
//! ([`biped_model::SspPredictor`], its mass matrix factored once for every
//! torque tried at the sample), in the double support the reduced model's
//! ([`biped_model::DspPredictor`]).
//!
//! The guard does not know the real robot: under a model error, or a push
//! the layer has not estimated yet, the real CoP differs from the
//! predicted one, which is what `margin` is for.

use biped_core::linalg::SmallCholesky;
use biped_core::{ParamError, check_range};
use biped_model::{Body, ChainState, DspPredictor, Landmark, PointForce, Reduced, SupportPolygon};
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
    /// the guard; where no torque within the motors meets every
    /// condition, conditions are left out and the motors kept
    /// (docs/robust.md). `false`: the conditions alone (the clip comes
    /// after).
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
    /// The least change of the task accelerations, the CoM's horizontal
    /// one the cheapest and every other [`TASK_RATIO`] times dearer (per
    /// m/s² and per rad/s²): the CoM gives way to the contact's
    /// conditions while its height, the trunk's angle and the feet keep
    /// their motion. Single support: the CoM (`x`, `z`), the swing ankle
    /// (`x`, `z`), the swing foot's and the trunk's angles; double support
    /// (in the reduced coordinates, the split's free direction costing
    /// almost nothing, as with `gauss`): the CoM (`x`, `z`), the trunk's,
    /// the rear foot's and the front foot's angles. Where these tasks do
    /// not determine the accelerations (a singular task Jacobian), the
    /// `gauss` metric.
    Task,
}

/// How much dearer the other tasks' accelerations are than the CoM's
/// horizontal one with [`GuardMetric::Task`].
pub const TASK_RATIO: f64 = 100.0;

/// With [`GuardMetric::Task`], the task accelerations' weights and their
/// Jacobian (rows: the CoM's `x`, `z`, then, per `angles` and `points`,
/// those bodies' angles and those landmarks' `x`, `z`), as the
/// acceleration metric `A = JᵀW J` in the coordinates `q` (singular where
/// the tasks do not determine the accelerations: the callers check).
fn task_metric<const N: usize>(
    st: &ChainState<'_, N>,
    angles: &[Body],
    points: &[Landmark],
) -> SMatrix<f64, N, N> {
    let com = st.com_jacobian();
    let mut a = com.row(0).transpose() * com.row(0) + com.row(1).transpose() * com.row(1) * TASK_RATIO;
    for &b in angles {
        // a body's angle is linear in q: its row is its angle at each unit q
        let row = SVector::<f64, N>::from_fn(|j, _| {
            let mut e = SVector::<f64, N>::zeros();
            e[j] = 1.0;
            st.chain().body_angle(b, &e)
        });
        a += row * row.transpose() * TASK_RATIO;
    }
    for &p in points {
        let j = st.landmark_jacobian(p);
        a += j.transpose() * j * TASK_RATIO;
    }
    a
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
/// A condition is met when it is at most this times `1 + max |y(u_c)|`
/// (the largest of the contact conditions' values at the commanded
/// torque, violated or met: the scale of the forces involved); the guard's
/// solver ends when no condition and no motor's limit is violated by more.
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
        // (where the mass matrix is singular the prediction is NaN, and
        // the torque passes as it is)
        let prediction = st.predictor(external, origin);
        let conditions = |u: &Vector6<f64>| {
            let (r, _) = prediction.reactions(u);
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
                GuardMetric::Task => {
                    let a = task_metric(st, &[Body::SwingFoot, Body::Trunk], &[Landmark::SwingAnkle]);
                    match SmallCholesky::new(&a) {
                        Some(c) => mass * c.inverse() * mass,
                        None => *mass,
                    }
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
            GuardMetric::Gauss | GuardMetric::Ankle | GuardMetric::Task => {
                // W = Bᵀ M̂⁻¹ A M̂⁻¹ B + ε I (A the acceleration weights,
                // Δβ̈ = M̂⁻¹ B Δu): the split's free direction (B n = 0)
                // costs ε only
                let b = &reduced.input;
                let acc = SmallCholesky::new(&reduced.mass)?.solve_matrix(b);
                let diagonal = || {
                    SMatrix::<f64, 5, 5>::from_diagonal(&SVector::from_fn(|i, _| {
                        if self.metric == GuardMetric::Ankle && i >= 2 { ANKLE_RATIO } else { 1.0 }
                    }))
                };
                let a = match self.metric {
                    GuardMetric::Task => {
                        // the task metric in q (q̈ = Ψ β̈ + Ψ̇ β̇: Δq̈ = Ψ Δβ̈)
                        let psi = &reduced.psi;
                        let tasks = [Body::Trunk, Body::StanceFoot, Body::SwingFoot];
                        let a = psi.transpose() * task_metric(st, &tasks, &[]) * psi;
                        if SmallCholesky::new(&a).is_some() { a } else { diagonal() }
                    }
                    _ => diagonal(),
                };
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
/// available. The motors' limits are two rows per motor (`±m_j − L_j ≤ 0`)
/// after the `K` conditions: `KM` is `K + 12`.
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
    // every row: the conditions, then (with limits) motor r / 2 on the
    // side `+` (m_j ≤ L_j) for even r, `−` (−m_j ≤ L_j) for odd r; without
    // limits a bound row is always met and has no gradient
    let mut y = SVector::<f64, KM>::from_element(-1.0);
    y.fixed_rows_mut::<K>(0).copy_from(&y0);
    let side = |r: usize| if r.is_multiple_of(2) { 1.0 } else { -1.0 };
    if let Some(limits) = limits {
        let m = biped_model::motor_torques(&(*u).into());
        for r in 0..12 {
            y[K + r] = side(r) * m[r / 2] - limits[r / 2];
        }
    }
    if y.max() <= 0.0 {
        return unchanged(u);
    }
    let mut g = SMatrix::<f64, KM, 6>::zeros();
    if limits.is_some() {
        // ∂m/∂u: the motor map is linear, its column i the motors of e_i
        for i in 0..6 {
            let mut e = [0.0; 6];
            e[i] = 1.0;
            let column = biped_model::motor_torques(&e);
            for r in 0..12 {
                g[(K + r, i)] = side(r) * column[r / 2];
            }
        }
    }
    let Some(w_inv) = w_inv() else { return unchanged(u) };
    for j in 0..6 {
        let mut e = *u;
        e[j] += STEP;
        g.fixed_view_mut::<K, 1>(0, j).copy_from(&((conditions(&e) - y0) / STEP));
    }
    if !g.iter().all(|v| v.is_finite()) {
        return unchanged(u);
    }
    // the tolerance from the contact's conditions alone, so that a motor's
    // limit far from the torque changes nothing
    let tol = TOLERANCE * (1.0 + y0.amax());
    match solve(&y, &g, &w_inv, K, tol) {
        Some(du) => Guarded { u: u + du, change: du.norm() },
        None => unchanged(u),
    }
}

/// A row whose `G W⁻¹ Gᵀ` diagonal is at most this has no gradient: no
/// torque changes it.
const NO_GRADIENT: f64 = 1e-12;
/// A row is held only if its gradient's part outside the held rows' span
/// (in the metric `W⁻¹`) is more than this fraction of it, squared: the
/// held rows stay independent.
const DEPENDENT: f64 = 1e-10;

/// The least `½ Δuᵀ W Δu` with `y0 + G Δu ≤ 0` (`W⁻¹` given), exactly, by
/// Goldfarb and Idnani's dual active-set method (Math. Programming 27,
/// 1983) on the dual variables `λ ≥ 0` (`Δu = −W⁻¹ Gᵀ λ`): starting from
/// `Δu = 0`, a violated row is added to the held set (rows met as
/// equalities), its multiplier raised until it is met, the held rows'
/// multipliers following to keep them met; a held row whose multiplier
/// would go negative is dropped on the way. The dual objective never
/// decreases and every held set is the optimum of its rows, so the end,
/// no row violated by more than `tol`, is the optimum. The rows before
/// `hard` (the contact's conditions) are added first, the most violated
/// first, then the rows from `hard` on (the motors' limits) likewise:
/// where the optimum of the first rows meets the others, the result is
/// theirs bit for bit, so a limit the torque does not reach changes
/// nothing.
///
/// Where no torque meets every row, rows before `hard` are left out: one
/// that cannot be met together with the rows held, or, when a hard row
/// cannot be, the held row before `hard` that opposes it most (then the
/// solve starts again without it). The result is the optimum of the rows
/// left; the hard rows, which alone can always be met (a box of motor
/// torques), are kept. A row that no torque changes is left out too.
/// `None` if the result is not finite.
fn solve<const N: usize>(
    y0: &SVector<f64, N>,
    g: &SMatrix<f64, N, 6>,
    w_inv: &SMatrix<f64, 6, 6>,
    hard: usize,
    tol: f64,
) -> Option<Vector6<f64>> {
    let gw = g * w_inv;
    let h = |i: usize, j: usize| gw.row(i).dot(&g.row(j));
    let mut left_out = [false; N];
    // each start leaves a row before `hard` out for good
    'start: for _ in 0..=hard {
        let mut lambda = SVector::<f64, N>::zeros();
        let mut du = Vector6::zeros();
        // the held rows (independent gradients in six dimensions: at most six)
        let (mut held, mut k) = ([0usize; 6], 0);
        // each round holds a row or leaves one out (a row is left out once,
        // and the dual objective grows with every row held)
        for _ in 0..4 * N {
            let y = y0 + g * du;
            let violated = |i: &usize| !left_out[*i] && !held[..k].contains(i) && y[*i] > tol;
            let most = |a: &usize, b: &usize| y[*a].total_cmp(&y[*b]);
            let Some(p) =
                (0..hard).filter(violated).max_by(most).or_else(|| (hard..N).filter(violated).max_by(most))
            else {
                return du.iter().all(|v| v.is_finite()).then_some(du);
            };
            let hpp = h(p, p);
            if !(hpp > NO_GRADIENT) {
                left_out[p] = true;
                continue;
            }
            let before = (lambda, du, held, k);
            // raise λ_p; each partial step drops a held row (at most six)
            for _ in 0..=6 {
                let mut haa = SMatrix::<f64, 6, 6>::identity();
                let mut hap = Vector6::zeros();
                for a in 0..k {
                    hap[a] = h(held[a], p);
                    for c in 0..k {
                        haa[(a, c)] = h(held[a], held[c]);
                    }
                }
                // per unit of λ_p the held multipliers change by −d, and
                // the row p by −s (s ≥ 0: its gradient outside the held
                // rows' span)
                let Some(d) = SmallCholesky::new(&haa).map(|c| c.solve(&hap)) else {
                    (lambda, du, held, k) = before;
                    left_out[p] = true;
                    break;
                };
                let s = hpp - (0..k).map(|a| hap[a] * d[a]).sum::<f64>();
                let full = if k < 6 && s > DEPENDENT * hpp {
                    (y0[p] + g.row(p).dot(&du.transpose())) / s
                } else {
                    f64::INFINITY
                };
                let (mut part, mut drop) = (f64::INFINITY, 0);
                for a in (0..k).filter(|&a| d[a] > 0.0) {
                    let t = lambda[held[a]] / d[a];
                    if t < part {
                        (part, drop) = (t, a);
                    }
                }
                let t = full.min(part);
                if !t.is_finite() {
                    // no torque meets p with the rows held
                    if p >= hard {
                        // the held soft row that opposes p most goes
                        let opposing = (0..k).filter(|&a| held[a] < hard && d[a] < 0.0);
                        if let Some(a) = opposing.min_by(|&a, &b| d[a].total_cmp(&d[b])) {
                            left_out[held[a]] = true;
                            continue 'start;
                        }
                    }
                    (lambda, du, held, k) = before;
                    left_out[p] = true;
                    break;
                }
                for a in 0..k {
                    lambda[held[a]] = (lambda[held[a]] - t * d[a]).max(0.0);
                }
                lambda[p] += t;
                du = -(gw.transpose() * lambda);
                if full <= part {
                    held[k] = p;
                    k += 1;
                    break;
                }
                lambda[held[drop]] = 0.0;
                held.copy_within(drop + 1..k, drop);
                k -= 1;
            }
        }
        return du.iter().all(|v| v.is_finite()).then_some(du);
    }
    None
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

    /// The second formulation: the optimum as the least-cost KKT point
    /// among every active set of at most six rows that have a gradient
    /// (multipliers ≥ 0 solving `H_SS λ_S = y0_S`, every row met; six
    /// suffice in six dimensions, Carathéodory), by enumeration.
    fn enumerated<const N: usize>(
        y0: &SVector<f64, N>,
        g: &SMatrix<f64, N, 6>,
        w_inv: &SMatrix<f64, 6, 6>,
    ) -> Option<Vector6<f64>> {
        let gw = g * w_inv;
        let h: SMatrix<f64, N, N> = gw * g.transpose();
        let tol = 1e-9 * (1.0 + y0.amax());
        let rows: Vec<usize> = (0..N).filter(|&i| h[(i, i)] > NO_GRADIENT).collect();
        let mut best: Option<(f64, SVector<f64, N>)> = None;
        let n = rows.len();
        for mask in 0u32..(1 << n) {
            let set: Vec<usize> = (0..n).filter(|&b| mask & (1 << b) != 0).map(|b| rows[b]).collect();
            if set.len() > 6 {
                continue;
            }
            let mut l = SVector::<f64, N>::zeros();
            if !set.is_empty() {
                let k = set.len();
                let ha = nalgebra::DMatrix::from_fn(k, k, |a, c| h[(set[a], set[c])]);
                let ya = nalgebra::DVector::from_fn(k, |a, _| y0[set[a]]);
                let Some(ls) = ha.lu().solve(&ya) else { continue };
                if !ls.iter().all(|v| v.is_finite() && *v >= 0.0) {
                    continue;
                }
                for (a, &i) in set.iter().enumerate() {
                    l[i] = ls[a];
                }
            }
            if (y0 - h * l).iter().any(|v| *v > tol) {
                continue;
            }
            let cost = 0.5 * (l.transpose() * h * l)[0];
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, l));
            }
        }
        best.map(|(_, l)| -(gw.transpose() * l))
    }

    /// On random feasible problems (twelve rows in six dimensions, in a
    /// random metric, with repeated rows, rows without a gradient and
    /// up to all rows violated at the start) the dual active-set method
    /// finds the enumeration's optimum, and meets every row.
    #[test]
    fn the_dual_active_set_method_finds_the_enumerated_optimum() {
        const N: usize = 12;
        // standard normal draws, a deterministic stream
        let mut rng = crate::noise::Gaussian::new(17);
        let mut held_max = 0;
        for case in 0..300 {
            let a = SMatrix::<f64, 6, 6>::from_fn(|_, _| rng.sample());
            let w_inv = a * a.transpose() + SMatrix::identity() * 0.05;
            let mut g = SMatrix::<f64, N, 6>::from_fn(|_, _| rng.sample() * 10.0);
            // a repeated row, a scaled one, and one without a gradient
            let (r0, r1) = (case % N, (case + 5) % N);
            let row = g.row(r0).into_owned();
            g.set_row(r1, &(row * if case % 2 == 0 { 1.0 } else { 3.0 }));
            if case % 3 == 0 {
                g.set_row((case + 7) % N, &nalgebra::RowVector6::zeros());
            }
            // feasible: a point x* meets every row with a slack ≥ 0
            let x = Vector6::from_fn(|_, _| rng.sample() * 2.0);
            let slack = SVector::<f64, N>::from_fn(|_, _| (rng.sample() + 0.3).max(0.0) * 4.0);
            let y0 = -(g * x) - slack;
            let exact = solve(&y0, &g, &w_inv, N, 1e-9 * (1.0 + y0.amax())).expect("finite");
            let reference = enumerated(&y0, &g, &w_inv).expect("a feasible problem has an optimum");
            let scale = 1.0 + reference.norm();
            assert!((exact - reference).norm() < 1e-7 * scale, "case {case}: {exact} against {reference}");
            let after = y0 + g * exact;
            assert!(after.max() <= 1e-9 * (1.0 + y0.amax()), "case {case}: a row is {} after", after.max());
            held_max =
                held_max.max((y0 + g * exact).iter().filter(|v| v.abs() < 1e-9 * (1.0 + y0.amax())).count());
        }
        assert!(held_max >= 4, "the cases hold at most {held_max} rows at once");
    }

    /// A row no torque can meet with the rows held is left out, and the
    /// result is the optimum of the others: `x1 ≤ −1.5` (violated most,
    /// held first), `x0 ≤ −1` (held next), then `x0 ≥ 0`, violated by 1
    /// and against the held `x0 ≤ −1`, left out.
    #[test]
    fn an_infeasible_row_is_left_out() {
        let id = SMatrix::<f64, 6, 6>::identity();
        let mut g = SMatrix::<f64, 3, 6>::zeros();
        g[(0, 0)] = -1.0; // −x0 ≤ 0, met at the start
        g[(1, 1)] = 1.0; // x1 + 1.5 ≤ 0
        g[(2, 0)] = 1.0; // x0 + 1 ≤ 0
        let y0 = SVector::<f64, 3>::new(0.0, 1.5, 1.0);
        let du = solve(&y0, &g, &id, 3, 1e-9).expect("finite");
        assert_eq!(du, Vector6::new(-1.0, -1.5, 0.0, 0.0, 0.0, 0.0));
        let after = y0 + g * du;
        assert_eq!([after[0], after[1], after[2]], [1.0, 0.0, 0.0]);
    }

    /// A hard row (a motor's limit) that a held soft row (a contact's
    /// condition) opposes keeps its place: the soft row is left out. The
    /// soft `x1 ≤ −2` and `x0 ≤ −1` are violated at the start and held;
    /// then the hard `x0 ≥ −0.5` is violated, and `x0 ≤ −1` goes.
    #[test]
    fn a_hard_row_is_kept_against_a_soft_one() {
        let id = SMatrix::<f64, 6, 6>::identity();
        let mut g = SMatrix::<f64, 3, 6>::zeros();
        g[(0, 0)] = 1.0; // soft: x0 + 1 ≤ 0
        g[(1, 1)] = 1.0; // soft: x1 + 2 ≤ 0, met by itself
        g[(2, 0)] = -1.0; // hard: −x0 − 0.5 ≤ 0
        let y0 = SVector::<f64, 3>::new(1.0, 2.0, -0.5);
        let du = solve(&y0, &g, &id, 2, 1e-9).expect("finite");
        assert_eq!(du, Vector6::new(0.0, -2.0, 0.0, 0.0, 0.0, 0.0));
        // all soft: the first held (the most violated, x1) and then x0 ≤ −1
        // are kept, the third is left out
        let du = solve(&y0, &g, &id, 3, 1e-9).expect("finite");
        assert_eq!(du, Vector6::new(-1.0, -2.0, 0.0, 0.0, 0.0, 0.0));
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
