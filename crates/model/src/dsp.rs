//! Double support: the rear foot pivots on its toe (passive), the front foot
//! on its heel, which stays where it struck (two holonomic constraints).

use crate::chain::{DspModel, Landmark, PointForce, SupportPolygon};
use biped_core::linalg::SmallCholesky;
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// 7-vector of DSP coordinates `[φ1, θ1, θ2, θ3, θ4, θ5, θ0]`.
pub type Vector7 = SVector<f64, 7>;
/// 5-vector of independent DSP coordinates `β = [φ1, θ1, θ2, θ3, θ0]`.
pub type Vector5 = SVector<f64, 5>;

/// Indices of the independent coordinates `β` within `q`.
pub const INDEPENDENT: [usize; 5] = [0, 1, 2, 3, 6];
/// Indices of the dependent coordinates (front knee and ankle) within `q`.
pub const DEPENDENT: [usize; 2] = [4, 5];

/// Baumgarte stabilisation of the heel constraint: the constraint
/// acceleration is `−Ȧq̇ − 2a (A q̇) − b² (P − P0)` instead of `−Ȧq̇`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Baumgarte {
    /// Where the heel must stay (world frame) \[m\].
    pub heel: Vector2<f64>,
    /// Velocity gain `a` [1/s].
    pub a: f64,
    /// Position gain `b` [1/s].
    pub b: f64,
}

/// Result of the constrained forward dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DspAcceleration {
    /// `q̈` (7).
    pub qdd: Vector7,
    /// Ground reaction on the front heel `λ = (F_x, F_z)` \[N\].
    pub heel_force: Vector2<f64>,
}

/// The natural-orthogonal-complement reduction at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reduced {
    /// `Ψ` (7×5): `q̇ = Ψ β̇`, `A Ψ = 0`.
    pub psi: SMatrix<f64, 7, 5>,
    /// `Ψ̇` (7×5).
    pub psi_dot: SMatrix<f64, 7, 5>,
    /// `M̂ = ΨᵀMΨ`.
    pub mass: SMatrix<f64, 5, 5>,
    /// `Ĉ = ΨᵀMΨ̇ + ΨᵀCΨ`.
    pub coriolis: SMatrix<f64, 5, 5>,
    /// `Ĝ = ΨᵀG`.
    pub gravity: Vector5,
    /// `ΨᵀS` (5×6): maps the six motor torques `u = [τ1..τ5, τ0]` to `τ̂`.
    pub input: SMatrix<f64, 5, 6>,
}

impl Reduced {
    /// `Ĉ β̇ + Ĝ`.
    #[must_use]
    pub fn bias(&self, beta_dot: &Vector5) -> Vector5 {
        self.coriolis * beta_dot + self.gravity
    }

    /// Reduced forward dynamics: `β̈ = M̂⁻¹(ΨᵀS u − Ĉβ̇ − Ĝ)` (NaN if `M̂` is singular).
    #[must_use]
    pub fn forward_dynamics(&self, beta_dot: &Vector5, u: &SVector<f64, 6>) -> Vector5 {
        let rhs = self.input * u - self.bias(beta_dot);
        SmallCholesky::new(&self.mass).map_or(Vector5::repeat(f64::NAN), |c| c.solve(&rhs))
    }
}

/// How the five reduced torques `τ̂` are split over the six motors
/// (`ΨᵀS u = τ̂` has a one-dimensional family of solutions).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TorqueSplit {
    /// Minimise `Σ w_j u_j²`: `u = W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹τ̂`. Motor order
    /// `[τ1, τ2, τ3, τ4, τ5, τ0]`; weights must be positive.
    MinimumNorm {
        /// Weight of each motor.
        weights: [f64; 6],
    },
    /// Prescribe one motor's torque (index in `[τ1, τ2, τ3, τ4, τ5, τ0]`)
    /// and solve the remaining 5×5 system. The trunk motor `τ0` (index 5)
    /// cannot be prescribed: it alone drives `θ0`, so `τ0 = τ̂_θ0`; a
    /// natural choice is the front ankle (index 4) set to zero.
    Prescribed {
        /// Motor index, 0..6.
        motor: usize,
        /// Its torque [N·m].
        torque: f64,
    },
    /// Friction-balanced (beyond the paper): the one free direction of the
    /// split changes only the horizontal force the two point contacts
    /// exert on each other (both lie on the floor, so their normal forces
    /// are fixed by the motion), and this split chooses it so that the rear
    /// toe and the front heel need the same friction coefficient — the
    /// least the pair can need, `|F_x,toe + F_x,heel| / (F_z,toe +
    /// F_z,heel)`. Predicted on the model at the state given
    /// ([`crate::ChainState::split_torque_at`]), without external forces;
    /// the minimum-norm split where a normal force is not positive.
    FrictionBalanced,
}

impl Default for TorqueSplit {
    /// Unweighted minimum norm.
    fn default() -> Self {
        TorqueSplit::MinimumNorm { weights: [1.0; 6] }
    }
}

/// Largest prescribed motor torque [N·m] ([`TorqueSplit::Prescribed`]).
pub const MAX_PRESCRIBED_TORQUE: f64 = 1e5;

/// Range of the [`TorqueSplit::MinimumNorm`] weights, `(lo, hi)` inclusive
/// (a wider ratio makes `BW⁻¹Bᵀ` ill-conditioned).
pub const SPLIT_WEIGHT: (f64, f64) = (1e-6, 1e6);

impl biped_core::Validate for TorqueSplit {
    /// Weights finite and in [`SPLIT_WEIGHT`]; a prescribed motor index in
    /// `0..5` (the trunk motor, index 5, cannot be prescribed) with a
    /// finite torque of at most [`MAX_PRESCRIBED_TORQUE`] in magnitude.
    /// Fields are named relative to the split (`weights[2]`, `motor`).
    fn validate(&self) -> Result<(), biped_core::ParamError> {
        match *self {
            TorqueSplit::MinimumNorm { weights } => {
                for (i, w) in weights.iter().enumerate() {
                    biped_core::check_range(&format!("weights[{i}]"), *w, SPLIT_WEIGHT.0, SPLIT_WEIGHT.1)?;
                }
                Ok(())
            }
            TorqueSplit::FrictionBalanced => Ok(()),
            TorqueSplit::Prescribed { motor, torque } => {
                if motor >= 5 {
                    return Err(biped_core::ParamError::new(
                        "motor",
                        motor,
                        "a motor index in 0..=4 ([τ1, τ2, τ3, τ4, τ5]; the trunk motor τ0, index 5, \
                         cannot be prescribed)",
                    ));
                }
                biped_core::check_range("torque", torque, -MAX_PRESCRIBED_TORQUE, MAX_PRESCRIBED_TORQUE)
            }
        }
    }
}

impl<'a> crate::chain::ChainState<'a, 7> {
    /// The reduced model at this state (see [`DspModel::reduced`]).
    #[must_use]
    pub fn reduced(&self) -> Option<Reduced> {
        let (tree, kin) = (&self.chain.tree, &self.kin);
        let heel = self.chain.coeffs(Landmark::SwingHeel);
        let a = tree.point_jacobian(kin, heel);
        let (psi, ad_inv) = complement(&a)?;
        let adot = tree.columns_to_joints(tree.point_jacobian_alpha_dot(kin, heel));
        let dd = -ad_inv * mul_psi(&adot, &psi);
        let mut psi_dot = SMatrix::<f64, 7, 5>::zeros();
        for (r, &i) in DEPENDENT.iter().enumerate() {
            psi_dot.set_row(i, &dd.row(r));
        }
        let m = tree.congruence(tree.d_matrix(kin));
        let c = tree.congruence(tree.coriolis_matrix_alpha(kin));
        let g = tree.subtree_sum(&tree.gravity_alpha(kin));
        let mut input = SMatrix::<f64, 5, 6>::zeros();
        for j in 0..6 {
            input.set_column(j, &psi.row(j + 1).transpose());
        }
        // ΨᵀMΨ, ΨᵀMΨ̇ + ΨᵀCΨ, ΨᵀG with the structure of Ψ (unit rows at
        // the independent coordinates) and Ψ̇ (zero there): the products of
        // the dense ones without their zero terms, in the same order
        let ptm = psi_t_mul(&psi, &m);
        Some(Reduced {
            psi,
            psi_dot,
            mass: mul_psi(&ptm, &psi),
            coriolis: mul_psi_dot(&ptm, &psi_dot) + mul_psi(&psi_t_mul(&psi, &c), &psi),
            gravity: psi_t_mul(&psi, &g),
            input,
        })
    }

    /// The predictor of the motion and the contact forces at this state
    /// for any motor torques, from `reduced` (the reduced model at this
    /// state) with the external forces `external` and the rear toe at
    /// `origin`. `None` where `M̂` is not positive definite or the heel's
    /// rows are singular.
    #[must_use]
    pub fn predictor<'s>(
        &'s self,
        reduced: &'s Reduced,
        external: &[PointForce],
        origin: f64,
    ) -> Option<DspPredictor<'s, 'a>> {
        let (c, kin) = (self.chain, &self.kin);
        let tree = &c.tree;
        let mass = SmallCholesky::new(&reduced.mass)?;
        let qd = tree.relative(&kin.rate);
        let beta_dot = Vector5::from_fn(|i, _| qd[INDEPENDENT[i]]);
        let bias = reduced.bias(&beta_dot);
        let mut psi_dot_rate = Vector7::zeros();
        for &d in &DEPENDENT {
            psi_dot_rate[d] = (reduced.psi_dot.row(d) * beta_dot)[0];
        }
        // rows k of C_α α̇ and G_α (the dependent coordinates' indices are
        // their segments': `α_k = α_parent + q_k`)
        let bias_rows = Vector2::from_fn(|r, _| {
            let k = DEPENDENT[r];
            tree.coriolis_alpha_row(kin, k) + tree.gravity_alpha_row(kin, k)
        });
        let heel = c.coeffs(Landmark::SwingHeel);
        let lever = |r: usize| kin.e_perp(DEPENDENT[r]) * heel.r[DEPENDENT[r]];
        let (l0, l1) = (lever(0), lever(1));
        // (the 2×2 inverse written out: nalgebra's `try_inverse` counted
        // about 400 instructions per call in callgrind, near a prediction's)
        let det = l0.x * l1.y - l0.y * l1.x;
        let scale = l0.abs().max().max(l1.abs().max());
        if !(det.abs() > 1e-12 * scale * scale && det.is_finite()) {
            return None;
        }
        let levers = Matrix2::new(l1.y, -l0.y, -l1.x, l0.x) / det;
        let free = DspPredictor {
            state: self,
            reduced,
            mass,
            bias,
            bias_rows,
            rhs0: Vector5::zeros(),
            psi_dot_rate,
            rows0: Vector2::zeros(),
            levers,
            force0: Vector2::zeros(),
            heel: self.landmark(Landmark::SwingHeel, origin),
            origin,
        };
        Some(free.with_external(external))
    }

    /// Motor torques `u` with `ΨᵀS u = τ̂` (`reduced` at this state), split
    /// as `split` says; [`TorqueSplit::FrictionBalanced`] predicts the
    /// contact forces on this model at this state, every other split is
    /// [`DspModel::split_torque`]'s. `None` where that is, or where the
    /// minimum-norm system is singular.
    #[must_use]
    pub fn split_torque_at(
        &self,
        reduced: &Reduced,
        tau_hat: &Vector5,
        split: &TorqueSplit,
        origin: f64,
    ) -> Option<SVector<f64, 6>> {
        if *split != TorqueSplit::FrictionBalanced {
            return split_torque(&reduced.input, tau_hat, split);
        }
        friction_balanced(&reduced.input, tau_hat, || self.predictor(reduced, &[], origin))
    }

    /// Constrained dynamics at this state (see [`DspModel::constrained_dynamics`]).
    #[must_use]
    pub fn constrained_dynamics(
        &self,
        u: &SVector<f64, 6>,
        external: &[PointForce],
        stabilisation: Option<&Baumgarte>,
        origin: f64,
    ) -> DspAcceleration {
        let nan = DspAcceleration { qdd: Vector7::repeat(f64::NAN), heel_force: Vector2::repeat(f64::NAN) };
        let (c, kin) = (self.chain, &self.kin);
        let heel = c.coeffs(Landmark::SwingHeel);
        let d = c.tree.d_matrix(kin);
        let tau = motor_vector(u);
        let b = c.tree.segment_torques(&tau) + c.external_alpha(kin, external)
            - c.tree.coriolis_alpha(kin)
            - c.tree.gravity_alpha(kin);
        let a = c.tree.point_jacobian_alpha(kin, heel);
        let mut target = -c.tree.point_jdot_qdot(kin, heel);
        if let Some(s) = stabilisation {
            let p = c.tree.point(kin, heel) + Vector2::new(origin, 0.0);
            let v = a * kin.rate;
            target -= v * (2.0 * s.a) + (p - s.heel) * (s.b * s.b);
        }
        let Some(ch) = SmallCholesky::new(&d) else { return nan };
        let free = ch.solve(&b);
        let y = ch.solve_matrix(&a.transpose());
        let schur: Matrix2<f64> = a * y;
        let Some(inv) = schur.try_inverse() else { return nan };
        let lambda = inv * (target - a * free);
        let add = free + y * lambda;
        DspAcceleration { qdd: c.tree.relative(&add), heel_force: lambda }
    }

    /// Ground reactions at the two contacts (see [`DspModel::ground_reactions`]).
    #[must_use]
    pub fn ground_reactions(
        &self,
        acc: &DspAcceleration,
        external: &[PointForce],
        origin: f64,
    ) -> DspReaction {
        let total = self.total_ground_force(&acc.qdd, external);
        let toe = total - acc.heel_force;
        // The point on the ground (z = 0) about which the two contact forces
        // have no moment; the heel is on the ground in a consistent state,
        // its height is kept so that the identity with the ZMP holds anyway.
        let p = self.landmark(Landmark::SwingHeel, origin);
        let lam = acc.heel_force;
        let cop = (origin * toe.y + p.x * lam.y - p.y * lam.x) / total.y;
        DspReaction { toe, heel: acc.heel_force, cop }
    }

    /// The support region (see [`DspModel::support_polygon`]); only the
    /// positions of this state are used.
    #[must_use]
    pub fn support_polygon(&self, origin: f64, flat_tol: f64) -> SupportPolygon {
        let x = |lm| self.landmark(lm, origin).x;
        let (toe, heel) = (x(Landmark::StanceToe), x(Landmark::SwingHeel));
        let (mut lo, mut hi) = (toe.min(heel), toe.max(heel));
        // body angles in (−π, π] from the cached sines and cosines
        let angle = |b: crate::Body| {
            self.chain.tree.bodies[b.index()].segment.map_or(0.0, |k| self.kin.sin[k].atan2(self.kin.cos[k]))
        };
        if angle(crate::Body::StanceFoot).abs() <= flat_tol {
            let h = x(Landmark::StanceHeel);
            lo = lo.min(h);
            hi = hi.max(h);
        }
        if angle(crate::Body::SwingFoot).abs() <= flat_tol {
            let t = x(Landmark::SwingToe);
            lo = lo.min(t);
            hi = hi.max(t);
        }
        SupportPolygon { lo, hi }
    }
}

/// The double support's motion and contact forces predicted for many motor
/// torques at one state, from its reduced model ([`crate::ChainState::predictor`]):
/// what depends on the state alone (the Cholesky factor of `M̂`, the
/// right-hand side at `u = 0`, the velocity and gravity terms of the heel's
/// rows) is made once, so each torque costs the factor's two triangular
/// solves and a few sums.
///
/// - `β̈ = M̂⁻¹(ΨᵀS u − Ĉβ̇ − Ĝ + ΨᵀΣJᵀF)`, `q̈ = Ψβ̈ + Ψ̇β̇`;
/// - the total ground force from the momentum rate, `Σ m p̈ + m g e_z − ΣF`;
/// - the heel force `λ` from the equations of motion (in segment angles) of
///   the two dependent segments, the front shank and foot:
///   `(Dα̈ + C_α α̇ + G_α − P⁻ᵀS u − J_αᵀF)_k = r_k e⊥(α_k)·λ`, a 2×2 system
///   as regular as `A_d` (singular with the shank and foot aligned, where
///   the reduced model is undefined too); the toe takes the rest.
///
/// At a state whose rates meet the constraint (`A q̇ = 0`) it equals
/// [`crate::ChainState::constrained_dynamics`] (without Baumgarte terms) and
/// [`crate::ChainState::ground_reactions`] up to rounding (tested in
/// `tests/dsp.rs`); elsewhere it is the reduced model's motion, with the
/// dependent rates of the state as they are.
#[derive(Debug, Clone, Copy)]
pub struct DspPredictor<'s, 'c> {
    state: &'s crate::chain::ChainState<'c, 7>,
    reduced: &'s Reduced,
    mass: SmallCholesky<5>,
    /// `Ĉβ̇ + Ĝ`.
    bias: Vector5,
    /// `(C_α α̇ + G_α)_k` at the dependent segments.
    bias_rows: Vector2<f64>,
    /// `ΨᵀΣJᵀF − Ĉβ̇ − Ĝ` (`M̂ β̈` at `u = 0`).
    rhs0: Vector5,
    /// `Ψ̇β̇` (zero at the independent coordinates).
    psi_dot_rate: Vector7,
    /// `(C_α α̇ + G_α − J_αᵀF)_k` at the dependent segments.
    rows0: Vector2<f64>,
    /// The inverse of the rows `r_k e⊥(α_k)ᵀ` at the dependent segments.
    levers: Matrix2<f64>,
    /// `m g e_z − ΣF`.
    force0: Vector2<f64>,
    /// The front heel (world frame).
    heel: Vector2<f64>,
    /// The rear toe's `x`.
    origin: f64,
}

impl<'s, 'c> DspPredictor<'s, 'c> {
    /// This predictor with the external forces `external` instead of its
    /// own: the same as [`ChainState::predictor`] with them, bit for bit,
    /// without factoring `M̂` or forming the heel's rows again.
    ///
    /// [`ChainState::predictor`]: crate::chain::ChainState::predictor
    #[must_use]
    pub fn with_external(&self, external: &[PointForce]) -> DspPredictor<'s, 'c> {
        let (c, kin) = (self.state.chain, &self.state.kin);
        let ext_alpha = c.external_alpha(kin, external);
        let ext = psi_t_mul(&self.reduced.psi, &c.tree.subtree_sum(&ext_alpha));
        let mut force0 = Vector2::new(0.0, c.tree.total_mass * c.tree.gravity);
        for e in external {
            force0 -= e.force;
        }
        DspPredictor {
            rhs0: ext - self.bias,
            rows0: Vector2::from_fn(|r, _| self.bias_rows[r] - ext_alpha[DEPENDENT[r]]),
            force0,
            ..*self
        }
    }

    /// The state it predicts at.
    #[must_use]
    pub fn state(&self) -> &'s crate::chain::ChainState<'c, 7> {
        self.state
    }

    /// The reduced model it predicts with.
    #[must_use]
    pub fn reduced(&self) -> &'s Reduced {
        self.reduced
    }

    /// The rear toe's `x` (world frame).
    #[must_use]
    pub fn origin(&self) -> f64 {
        self.origin
    }

    /// The front heel's position (world frame).
    #[must_use]
    pub fn heel(&self) -> Vector2<f64> {
        self.heel
    }

    /// The friction-balanced split of `τ̂` ([`TorqueSplit::FrictionBalanced`])
    /// predicted with this predictor's external forces: from one without
    /// any, [`ChainState::split_torque_at`]'s, bit for bit.
    ///
    /// [`ChainState::split_torque_at`]: crate::chain::ChainState::split_torque_at
    #[must_use]
    pub fn balanced_split(&self, tau_hat: &Vector5) -> Option<SVector<f64, 6>> {
        friction_balanced(&self.reduced.input, tau_hat, || Some(*self))
    }

    /// `q̈` with the motor torques `u = [τ1..τ5, τ0]`.
    #[inline]
    #[must_use]
    pub fn accelerations(&self, u: &SVector<f64, 6>) -> Vector7 {
        let beta = self.mass.solve(&(self.reduced.input * u + self.rhs0));
        let psi = &self.reduced.psi;
        let mut qdd = self.psi_dot_rate;
        for (j, &i) in INDEPENDENT.iter().enumerate() {
            qdd[i] += beta[j];
        }
        for &d in &DEPENDENT {
            qdd[d] += (psi.row(d) * beta)[0];
        }
        qdd
    }

    /// The toe and heel forces and their centre of pressure with the motor
    /// torques `u`.
    #[must_use]
    pub fn reactions(&self, u: &SVector<f64, 6>) -> DspReaction {
        let (tree, kin) = (&self.state.chain.tree, &self.state.kin);
        let add = tree.absolute(&self.accelerations(u));
        let total = tree.momentum_rate(kin, &add) + self.force0;
        let tau = motor_vector(u);
        let res = Vector2::from_fn(|r, _| {
            let k = DEPENDENT[r];
            // row k of D α̈ less the net motor torque on segment k (`Tree::segment_torques`)
            let mut s = tree.c[(k, k)] * add[k] - tau[k];
            for l in (0..7).filter(|&l| l != k) {
                s += tree.d_entry(kin, k, l) * add[l];
                if tree.parent[l] == k {
                    s += tau[l];
                }
            }
            s + self.rows0[r]
        });
        let lam = self.levers * res;
        let toe = total - lam;
        let p = self.heel;
        let cop = (self.origin * toe.y + p.x * lam.y - p.y * lam.x) / total.y;
        DspReaction { toe, heel: lam, cop }
    }
}

/// The friction-balanced split of `τ̂` with the input map `b` (`ΨᵀS`):
/// the minimum-norm split moved along the split's free direction until the
/// predicted heel force carries its share of the pair's horizontal force
/// ([`TorqueSplit::FrictionBalanced`]); the predictor asked for only once
/// the direction is known (the minimum-norm split where there is none).
fn friction_balanced<'s, 'c: 's>(
    b: &SMatrix<f64, 5, 6>,
    tau_hat: &Vector5,
    predictor: impl FnOnce() -> Option<DspPredictor<'s, 'c>>,
) -> Option<SVector<f64, 6>> {
    let u0 = split_torque(b, tau_hat, &TorqueSplit::default())?;
    // the split's free direction: the null space of ΨᵀS, the column of
    // I − Bᵀ(BBᵀ)⁻¹B with the largest norm, normalised
    let ch = SmallCholesky::new(&(b * b.transpose()))?;
    let mut best = SVector::<f64, 6>::zeros();
    for k in 0..6 {
        let e = SVector::<f64, 6>::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
        let n = e - b.transpose() * ch.solve(&b.column(k).into_owned());
        if n.norm() > best.norm() {
            best = n;
        }
    }
    let norm = best.norm();
    if !(norm > 1e-9) {
        return Some(u0);
    }
    let n = best / norm;
    let Some(p) = predictor() else { return Some(u0) };
    let (r0, r1) = (p.reactions(&u0), p.reactions(&(u0 + n)));
    let (toe_z, heel_z) = (r0.toe.y, r0.heel.y);
    let slope = r1.heel.x - r0.heel.x;
    if !(toe_z > 0.0 && heel_z > 0.0 && slope.abs() > 1e-12 && slope.is_finite()) {
        return Some(u0);
    }
    // the pair's horizontal force is fixed; share it in proportion to the normal forces
    let total = r0.toe.x + r0.heel.x;
    let heel_x = total * heel_z / (toe_z + heel_z);
    Some(u0 + n * ((heel_x - r0.heel.x) / slope))
}

/// Ground reactions in the DSP.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DspReaction {
    /// Force of the ground on the rear toe \[N\].
    pub toe: Vector2<f64>,
    /// Force of the ground on the front heel \[N\].
    pub heel: Vector2<f64>,
    /// Centre of pressure of the two point contacts \[m\].
    pub cop: f64,
}

impl DspModel {
    /// Position of the front heel `P(q)` (the constrained point).
    #[must_use]
    pub fn heel(&self, q: &Vector7, origin: f64) -> Vector2<f64> {
        self.landmark(Landmark::SwingHeel, q, origin)
    }

    /// Constraint Jacobian `A = ∂P/∂q` (2×7).
    #[must_use]
    pub fn constraint_jacobian(&self, q: &Vector7) -> SMatrix<f64, 2, 7> {
        self.landmark_jacobian(Landmark::SwingHeel, q)
    }

    /// `Ȧ q̇` (2).
    #[must_use]
    pub fn constraint_jdot_qdot(&self, q: &Vector7, qd: &Vector7) -> Vector2<f64> {
        self.landmark_jdot_qdot(Landmark::SwingHeel, q, qd)
    }

    /// Constrained forward dynamics (KKT, solved in segment angles with the
    /// Schur complement): `M q̈ + C q̇ + G = S u + Aᵀλ + ΣJᵀF`,
    /// `A q̈ = −Ȧ q̇` (plus Baumgarte terms if given). `u` holds the six
    /// motor torques `[τ1..τ5, τ0]`; `φ1` is passive. NaN on a singular
    /// constraint (the front leg stretched so that the heel cannot move).
    #[must_use]
    pub fn constrained_dynamics(
        &self,
        q: &Vector7,
        qd: &Vector7,
        u: &SVector<f64, 6>,
        external: &[PointForce],
        stabilisation: Option<&Baumgarte>,
        origin: f64,
    ) -> DspAcceleration {
        self.at(q, qd).constrained_dynamics(u, external, stabilisation, origin)
    }

    /// `Ψ(q)` (7×5), or `None` where the front knee and ankle cannot absorb
    /// the heel constraint (`∂P/∂(θ4, θ5)` singular: shank and foot aligned).
    #[must_use]
    pub fn orthogonal_complement(&self, q: &Vector7) -> Option<SMatrix<f64, 7, 5>> {
        let a = self.constraint_jacobian(q);
        complement(&a).map(|(psi, _)| psi)
    }

    /// The reduced model at `(q, q̇)`; `q̇` should satisfy `A q̇ = 0` (only its
    /// independent part `β̇` enters `Ψ̇` consistently). `None` where
    /// [`Self::orthogonal_complement`] is.
    #[must_use]
    pub fn reduced(&self, q: &Vector7, qd: &Vector7) -> Option<Reduced> {
        self.at(q, qd).reduced()
    }

    /// Motor torques `u` with `ΨᵀS u = τ̂`, split as `split` says. `None`
    /// if the split's system is singular or its parameters invalid, or for
    /// [`TorqueSplit::FrictionBalanced`], which needs the state
    /// ([`crate::ChainState::split_torque_at`]).
    #[must_use]
    pub fn split_torque(
        &self,
        reduced: &Reduced,
        tau_hat: &Vector5,
        split: &TorqueSplit,
    ) -> Option<SVector<f64, 6>> {
        split_torque(&reduced.input, tau_hat, split)
    }

    /// Toe and heel reactions and the centre of pressure, given the heel
    /// force `λ` of [`Self::constrained_dynamics`]; the toe takes the rest of
    /// the total ground force.
    #[must_use]
    pub fn ground_reactions(
        &self,
        q: &Vector7,
        qd: &Vector7,
        acc: &DspAcceleration,
        external: &[PointForce],
        origin: f64,
    ) -> DspReaction {
        self.at(q, qd).ground_reactions(acc, external, origin)
    }

    /// The support region: the hull of the ground contacts, which are the
    /// rear toe and front heel, plus the rear heel if the rear foot is flat
    /// within `flat_tol` rad and the front toe if the front foot is (the feet
    /// may overlap along x).
    #[must_use]
    pub fn support_polygon(&self, q: &Vector7, origin: f64, flat_tol: f64) -> SupportPolygon {
        self.at(q, &Vector7::zeros()).support_polygon(origin, flat_tol)
    }
}

/// The rows where column `l` of `Ψ` may be nonzero, increasing: its
/// independent coordinate's (where it is 1) and the dependent ones.
#[inline]
fn psi_rows(l: usize) -> [usize; 3] {
    let i = INDEPENDENT[l];
    if i < DEPENDENT[0] { [i, DEPENDENT[0], DEPENDENT[1]] } else { [DEPENDENT[0], DEPENDENT[1], i] }
}

/// `Ψᵀ X` summed like the dense product (over the rows of `X` in order),
/// the zero terms of `Ψ` left out.
#[inline]
fn psi_t_mul<const C: usize>(psi: &SMatrix<f64, 7, 5>, x: &SMatrix<f64, 7, C>) -> SMatrix<f64, 5, C> {
    SMatrix::from_fn(|j, c| {
        let [a, b, d] = psi_rows(j);
        psi[(a, j)] * x[(a, c)] + psi[(b, j)] * x[(b, c)] + psi[(d, j)] * x[(d, c)]
    })
}

/// `X Ψ` summed like the dense product, the zero terms of `Ψ` left out.
#[inline]
fn mul_psi<const R: usize>(x: &SMatrix<f64, R, 7>, psi: &SMatrix<f64, 7, 5>) -> SMatrix<f64, R, 5> {
    SMatrix::from_fn(|r, l| {
        let [a, b, d] = psi_rows(l);
        x[(r, a)] * psi[(a, l)] + x[(r, b)] * psi[(b, l)] + x[(r, d)] * psi[(d, l)]
    })
}

/// `X Ψ̇` summed like the dense product: only the dependent rows of `Ψ̇`
/// are nonzero.
#[inline]
fn mul_psi_dot<const R: usize>(x: &SMatrix<f64, R, 7>, psi_dot: &SMatrix<f64, 7, 5>) -> SMatrix<f64, R, 5> {
    let [a, b] = DEPENDENT;
    SMatrix::from_fn(|r, l| x[(r, a)] * psi_dot[(a, l)] + x[(r, b)] * psi_dot[(b, l)])
}

/// `S u`: the six motors on the seven DSP coordinates (`φ1` passive).
pub(crate) fn motor_vector(u: &SVector<f64, 6>) -> Vector7 {
    Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { u[i - 1] })
}

/// `Ψ` and `A_d⁻¹` from the constraint Jacobian.
fn complement(a: &SMatrix<f64, 2, 7>) -> Option<(SMatrix<f64, 7, 5>, Matrix2<f64>)> {
    let ad = Matrix2::new(a[(0, 4)], a[(0, 5)], a[(1, 4)], a[(1, 5)]);
    let scale = a.abs().max().max(f64::MIN_POSITIVE);
    if ad.determinant().abs() < 1e-12 * scale * scale {
        return None;
    }
    let inv = ad.try_inverse()?;
    let mut ab = SMatrix::<f64, 2, 5>::zeros();
    for (j, &i) in INDEPENDENT.iter().enumerate() {
        ab.set_column(j, &a.column(i));
    }
    let dep = -inv * ab;
    let mut psi = SMatrix::<f64, 7, 5>::zeros();
    for (j, &i) in INDEPENDENT.iter().enumerate() {
        psi[(i, j)] = 1.0;
    }
    for (r, &i) in DEPENDENT.iter().enumerate() {
        psi.set_row(i, &dep.row(r));
    }
    Some((psi, inv))
}

pub(crate) fn split_torque(
    b: &SMatrix<f64, 5, 6>,
    tau_hat: &Vector5,
    split: &TorqueSplit,
) -> Option<SVector<f64, 6>> {
    match *split {
        TorqueSplit::MinimumNorm { weights } => {
            if weights.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
                return None;
            }
            let winv =
                SMatrix::<f64, 6, 6>::from_diagonal(&SVector::<f64, 6>::from_fn(|i, _| 1.0 / weights[i]));
            let bw = b * winv;
            let s = bw * b.transpose();
            let x = SmallCholesky::new(&s)?.solve(tau_hat);
            Some(bw.transpose() * x)
        }
        TorqueSplit::FrictionBalanced => None,
        TorqueSplit::Prescribed { motor, torque } => {
            if motor >= 6 || !torque.is_finite() {
                return None;
            }
            let mut sq = SMatrix::<f64, 5, 5>::zeros();
            let mut k = 0;
            for j in 0..6 {
                if j != motor {
                    sq.set_column(k, &b.column(j));
                    k += 1;
                }
            }
            let rhs = tau_hat - b.column(motor) * torque;
            let x = sq.lu().solve(&rhs)?;
            let mut u = SVector::<f64, 6>::zeros();
            let mut k = 0;
            for j in 0..6 {
                if j == motor {
                    u[j] = torque;
                } else {
                    u[j] = x[k];
                    k += 1;
                }
            }
            Some(u)
        }
    }
}

/// The DSP as a 5-DOF system in the independent coordinates
/// `β = [φ1, θ1, θ2, θ3, θ0]` alone: the front knee and ankle angles
/// `θ4, θ5` follow in closed form from the heel staying at `heel` (a
/// two-link solve from the front knee with the shank and the heel lever
/// `b1`), so `M̂(β)`, `Ĉ(β, β̇)`, `Ĝ(β)` need no other state. Implements
/// [`biped_core::Dynamics`] for controllers.
#[derive(Debug, Clone, Copy)]
pub struct ReducedDsp<'a> {
    chain: &'a DspModel,
    heel: Vector2<f64>,
    origin: f64,
    branch: f64,
}

impl<'a> ReducedDsp<'a> {
    /// The reduced model around the configuration `q` (on the constraint)
    /// with the rear toe at `origin`: the heel is fixed where `q` puts it and
    /// the knee branch is the one `q` is on. `None` if no branch reproduces `q`.
    #[must_use]
    pub fn new(chain: &'a DspModel, q: &Vector7, origin: f64) -> Option<Self> {
        let heel = chain.heel(q, origin);
        for branch in [1.0, -1.0] {
            let r = ReducedDsp { chain, heel, origin, branch };
            if let Some(full) = r.full_coordinates(&Vector5::from_fn(|i, _| q[INDEPENDENT[i]])) {
                let d = (full - q).map(|x| biped_core::wrap_near(x, 0.0)).abs().max();
                if d < 1e-9 {
                    return Some(r);
                }
            }
        }
        None
    }

    /// The fixed heel point.
    #[must_use]
    pub fn heel(&self) -> Vector2<f64> {
        self.heel
    }

    /// `q` from `β`: `θ4, θ5` solved so the heel stays put; `None` if the
    /// heel is out of the front shank's reach.
    #[must_use]
    pub fn full_coordinates(&self, beta: &Vector5) -> Option<Vector7> {
        let mut q = Vector7::zeros();
        for (j, &i) in INDEPENDENT.iter().enumerate() {
            q[i] = beta[j];
        }
        let knee = self.chain.landmark(Landmark::SwingKnee, &q, self.origin);
        let leg = self.chain.swing_leg();
        let (a4, a_heel) = crate::ik::two_link(
            knee,
            self.heel,
            leg.shank.length,
            leg.foot.heel,
            self.branch,
            crate::ik::IkTarget::SwingAnkle,
        )
        .ok()?;
        // ankle → heel points along α5 + π
        let a3 = q[0] + q[1] + q[2] + q[3];
        q[4] = biped_core::wrap_near(a4 - a3, 0.0);
        q[5] = biped_core::wrap_near(a_heel - std::f64::consts::PI - a4, std::f64::consts::FRAC_PI_2);
        Some(q)
    }
}

impl biped_core::Dynamics<5> for ReducedDsp<'_> {
    /// `M̂`, `Ĉ`, `Ĝ` at `(β, β̇)`; NaN where the heel is out of reach or
    /// `Ψ` does not exist (a controller then outputs NaN, which a simulator
    /// reports as divergence).
    fn terms(&self, beta: &Vector5, beta_dot: &Vector5) -> biped_core::DynamicsTerms<5> {
        let nan = biped_core::DynamicsTerms {
            mass: SMatrix::repeat(f64::NAN),
            coriolis: SMatrix::repeat(f64::NAN),
            gravity: Vector5::repeat(f64::NAN),
        };
        let Some(q) = self.full_coordinates(beta) else { return nan };
        let Some(psi) = self.chain.orthogonal_complement(&q) else { return nan };
        match self.chain.reduced(&q, &(psi * beta_dot)) {
            Some(r) => biped_core::DynamicsTerms { mass: r.mass, coriolis: r.coriolis, gravity: r.gravity },
            None => nan,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The structured products equal nalgebra's dense ones bit for bit on
    /// a `Ψ`-shaped matrix (unit rows at the independent coordinates).
    #[test]
    fn structured_products_equal_the_dense_ones_bit_for_bit() {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let bits = |m: &[f64]| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for _ in 0..100 {
            let mut psi = SMatrix::<f64, 7, 5>::zeros();
            let mut psi_dot = SMatrix::<f64, 7, 5>::zeros();
            for (j, &i) in INDEPENDENT.iter().enumerate() {
                psi[(i, j)] = 1.0;
            }
            for &i in &DEPENDENT {
                for j in 0..5 {
                    psi[(i, j)] = next();
                    psi_dot[(i, j)] = next();
                }
            }
            let m = SMatrix::<f64, 7, 7>::from_fn(|_, _| next());
            let g = SVector::<f64, 7>::from_fn(|_, _| next());
            let a = SMatrix::<f64, 2, 7>::from_fn(|_, _| next());
            let pt = psi.transpose();
            assert_eq!(bits(psi_t_mul(&psi, &m).as_slice()), bits((pt * m).as_slice()));
            assert_eq!(bits(psi_t_mul(&psi, &g).as_slice()), bits((pt * g).as_slice()));
            assert_eq!(bits(mul_psi(&(pt * m), &psi).as_slice()), bits((pt * m * psi).as_slice()));
            assert_eq!(bits(mul_psi(&a, &psi).as_slice()), bits((a * psi).as_slice()));
            assert_eq!(
                bits(mul_psi_dot(&(pt * m), &psi_dot).as_slice()),
                bits((pt * m * psi_dot).as_slice())
            );
        }
    }
}
