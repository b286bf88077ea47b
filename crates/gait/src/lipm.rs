//! Linear inverted pendulum (LIPM) with a moving ZMP: the centre-of-mass trajectory of the
//! upper-body compensation (Takhmar et al. 2013, §2.3, Eq. 31).
//!
//! With a constant CoM height `z_c` the horizontal CoM position `x` obeys
//!
//! ```text
//! ẍ = ω² (x − p(t)),    ω = sqrt(g / z_c),
//! ```
//!
//! where `p(t)` is the desired ZMP, here a continuous piecewise-linear function of time given
//! by a [`ZmpProfile`]. The CoM is fixed by boundary conditions (BCs) `x(τ_j) = X_j` at knot
//! times `τ_j`; the first and the last knot must be among them. Between two consecutive BC
//! times the problem is a two-point boundary value problem; across a knot that carries no BC
//! the CoM is C² (x, ẋ and ẍ continuous). So
//!
//! * BCs at every cycle boundary reproduce the paper: each walking cycle is its own two-point
//!   BVP, `x` and `ẍ` are continuous at the cycle boundaries but `ẋ` in general jumps there;
//! * BCs only at the two ends of the horizon give a CoM that is C² across cycles.
//!
//! Three solvers are provided:
//!
//! * [`Lipm::solve_exact`]: the closed form on every linear piece of `p`, with the piece
//!   coefficients from one banded linear system; evaluate it with [`LipmSolution::eval`];
//! * [`Lipm::solve_shooting`]: the paper's linear shooting method with a fixed-step RK4 for one
//!   two-point BVP (one cycle);
//! * [`Lipm::solve_finite_difference`]: second-order central differences over the whole
//!   horizon, one sparse system.

use faer::Col;
use faer::prelude::Solve;
use faer::sparse::{SparseColMat, Triplet};

/// Errors of the LIPM module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LipmError {
    /// A physical or numerical parameter is not finite and positive.
    #[error("parameter `{name}` must be finite and positive, got {value}")]
    InvalidParameter {
        /// Name of the parameter (`gravity`, `com_height`, `omega`).
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// An input scalar is NaN or infinite.
    #[error("input `{name}` must be finite, got {value}")]
    NonFiniteInput {
        /// Name of the input (`t0`, `x0`, `t1`, `x1`).
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A ZMP profile needs at least two knots.
    #[error("a ZMP profile needs at least 2 knots, got {count}")]
    TooFewKnots {
        /// Number of knots given.
        count: usize,
    },
    /// A knot time or value is NaN or infinite.
    #[error("ZMP knot {index} is not finite: (t, p) = ({time}, {value})")]
    NonFiniteKnot {
        /// Index of the knot.
        index: usize,
        /// Its time.
        time: f64,
        /// Its ZMP value.
        value: f64,
    },
    /// Knot times are not strictly increasing.
    #[error(
        "ZMP knot times must be strictly increasing: knot {index} at t = {time} does not come after t = {previous}"
    )]
    KnotsNotIncreasing {
        /// Index of the first knot whose time is not greater than its predecessor's.
        index: usize,
        /// Time of knot `index - 1`.
        previous: f64,
        /// Time of knot `index`.
        time: f64,
    },
    /// A BC time or value is NaN or infinite.
    #[error("boundary condition {index} is not finite: x({time}) = {value}")]
    NonFiniteBc {
        /// Index of the BC in the slice given.
        index: usize,
        /// Its time.
        time: f64,
        /// Its value.
        value: f64,
    },
    /// A BC time lies outside the horizon of the ZMP profile.
    #[error("boundary condition {index} at t = {time} lies outside the horizon [{start}, {end}]")]
    BcOutsideHorizon {
        /// Index of the BC in the slice given.
        index: usize,
        /// Its time.
        time: f64,
        /// First knot time.
        start: f64,
        /// Last knot time.
        end: f64,
    },
    /// A BC time is not (within 1e-9 of the neighbouring knot spacing) a knot time.
    #[error(
        "boundary condition {index} at t = {time} is not a knot time of the ZMP profile (nearest knot: t = {nearest})"
    )]
    BcNotAKnot {
        /// Index of the BC in the slice given.
        index: usize,
        /// Its time.
        time: f64,
        /// Nearest knot time.
        nearest: f64,
    },
    /// Two BCs fall on the same knot.
    #[error("boundary conditions {first} and {second} are both at knot t = {time}")]
    DuplicateBc {
        /// Index of the earlier BC in the slice given.
        first: usize,
        /// Index of the later BC in the slice given.
        second: usize,
        /// The knot time.
        time: f64,
    },
    /// The first or the last knot has no BC.
    #[error("no boundary condition at t = {time}: the first and the last knot of the horizon both need one")]
    MissingEndBc {
        /// Time of the end of the horizon that lacks a BC.
        time: f64,
    },
    /// A BC time is not a point of the finite-difference grid.
    #[error(
        "boundary condition {index} at t = {time} is not on the finite-difference grid (h = {h}, nearest grid point t = {nearest})"
    )]
    BcOffGrid {
        /// Index of the BC in the slice given.
        index: usize,
        /// Its time.
        time: f64,
        /// Nearest grid time.
        nearest: f64,
        /// Grid spacing.
        h: f64,
    },
    /// Too few integration steps or grid intervals.
    #[error("too few steps: need at least {min}, got {got}")]
    TooFewSteps {
        /// Minimum accepted.
        min: usize,
        /// Number given.
        got: usize,
    },
    /// The BVP interval `[t0, t1]` is empty or reversed.
    #[error("the interval [t0, t1] = [{t0}, {t1}] is empty or reversed")]
    EmptyInterval {
        /// Start of the interval.
        t0: f64,
        /// End of the interval.
        t1: f64,
    },
    /// The linear system (or the shooting combination) is singular or gave a non-finite result.
    #[error("singular system in {method}: {detail}")]
    Singular {
        /// Which solver (`exact`, `shooting`, `finite difference`).
        method: &'static str,
        /// What went wrong.
        detail: String,
    },
    /// The sparse backend failed for a reason other than singularity (memory, index overflow).
    #[error("sparse solver failure in {method}: {detail}")]
    Sparse {
        /// Which solver.
        method: &'static str,
        /// The backend's error.
        detail: String,
    },
}

/// Desired ZMP: a continuous piecewise-linear function of time through knots `(t_i, p_i)` with
/// strictly increasing `t_i`; constant (clamped) outside `[t_0, t_n]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ZmpProfile {
    knots: Vec<(f64, f64)>,
}

impl ZmpProfile {
    /// Builds a profile from at least two finite knots `(t, p)` with strictly increasing `t`.
    pub fn new(knots: Vec<(f64, f64)>) -> Result<Self, LipmError> {
        if knots.len() < 2 {
            return Err(LipmError::TooFewKnots { count: knots.len() });
        }
        for (index, &(time, value)) in knots.iter().enumerate() {
            if !time.is_finite() || !value.is_finite() {
                return Err(LipmError::NonFiniteKnot { index, time, value });
            }
        }
        for index in 1..knots.len() {
            let (previous, time) = (knots[index - 1].0, knots[index].0);
            if time <= previous {
                return Err(LipmError::KnotsNotIncreasing { index, previous, time });
            }
        }
        Ok(Self { knots })
    }

    /// The knots `(t_i, p_i)`.
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }

    /// First and last knot time.
    pub fn horizon(&self) -> (f64, f64) {
        (self.knots[0].0, self.knots[self.knots.len() - 1].0)
    }

    /// Index of the linear piece `[t_i, t_{i+1}]` used at `t`: the one with `t_i <= t < t_{i+1}`,
    /// the first one before the horizon and the last one from its end on.
    fn piece(&self, t: f64) -> usize {
        let above = self.knots.partition_point(|k| k.0 <= t);
        above.saturating_sub(1).min(self.knots.len() - 2)
    }

    /// ZMP and its time derivative `(p, ṗ)` at `t`; allocation-free, O(log n).
    ///
    /// At a knot the slope of the piece that starts there is returned (the last piece's at the
    /// last knot). Outside the horizon `p` is held at the end value and `ṗ = 0`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let (start, end) = self.horizon();
        if t < start {
            return (self.knots[0].1, 0.0);
        }
        if t > end {
            return (self.knots[self.knots.len() - 1].1, 0.0);
        }
        let i = self.piece(t);
        let ((ta, pa), (tb, pb)) = (self.knots[i], self.knots[i + 1]);
        let slope = (pb - pa) / (tb - ta);
        (pa + slope * (t - ta), slope)
    }

    /// Slope of piece `i`.
    fn slope(&self, i: usize) -> f64 {
        let ((ta, pa), (tb, pb)) = (self.knots[i], self.knots[i + 1]);
        (pb - pa) / (tb - ta)
    }
}

/// Linear inverted pendulum with constant CoM height: `ẍ = ω² (x − p)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lipm {
    /// Natural frequency `ω = sqrt(g / z_c)` in 1/s; must be finite and positive when solving.
    pub omega: f64,
}

/// One linear piece of the closed-form solution on `[t0, t1]`:
/// `x = p0 + slope (t − t0) + a e^{−ω(t−t0)} + b e^{ω(t−t1)}`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    t0: f64,
    t1: f64,
    p0: f64,
    slope: f64,
    a: f64,
    b: f64,
}

/// Exact LIPM trajectory over the horizon of a [`ZmpProfile`], from [`Lipm::solve_exact`].
///
/// On each linear piece `[t_i, t_{i+1}]` of the ZMP,
/// `x(t) = p(t) + a_i e^{−ω(t−t_i)} + b_i e^{ω(t−t_{i+1})}`: both exponentials lie in
/// `[e^{−ω(t_{i+1}−t_i)}, 1]` on their piece, so nothing overflows however long the horizon.
#[derive(Debug, Clone, PartialEq)]
pub struct LipmSolution {
    omega: f64,
    pieces: Vec<Piece>,
}

impl LipmSolution {
    /// `[x, ẋ, ẍ]` at `t`; allocation-free, O(log n) in the number of pieces.
    ///
    /// `t` is clamped to the horizon (the values at the nearest end are returned). At a knot
    /// the piece starting there is used, so at an interior BC time, where `ẋ` may jump, the
    /// right-hand limit is returned (`x` and `ẍ` are continuous everywhere).
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let (start, end) = self.horizon();
        let t = t.clamp(start, end);
        let i = self.pieces.partition_point(|pc| pc.t1 <= t).min(self.pieces.len() - 1);
        let pc = &self.pieces[i];
        let w = self.omega;
        let ea = pc.a * (-w * (t - pc.t0)).exp();
        let eb = pc.b * (w * (t - pc.t1)).exp();
        let p = pc.p0 + pc.slope * (t - pc.t0);
        [p + ea + eb, pc.slope + w * (eb - ea), w * w * (ea + eb)]
    }

    /// First and last time of the horizon.
    pub fn horizon(&self) -> (f64, f64) {
        (self.pieces[0].t0, self.pieces[self.pieces.len() - 1].t1)
    }
}

/// Relative tolerance for matching a BC time to a knot or grid time.
const TIME_TOL: f64 = 1e-9;

/// Validated BCs: for every knot, the BC value there (if any) and the index of the BC in the
/// caller's slice.
fn knot_bcs(zmp: &ZmpProfile, bcs: &[(f64, f64)]) -> Result<Vec<Option<(f64, usize)>>, LipmError> {
    let knots = zmp.knots();
    let (start, end) = zmp.horizon();
    let n = knots.len();
    let mut at_knot: Vec<Option<(f64, usize)>> = vec![None; n];
    // Smaller spacing to the neighbouring knots of knot k.
    let spacing = |k: usize| {
        let left = if k > 0 { knots[k].0 - knots[k - 1].0 } else { f64::INFINITY };
        let right = if k + 1 < n { knots[k + 1].0 - knots[k].0 } else { f64::INFINITY };
        left.min(right)
    };
    for (index, &(time, value)) in bcs.iter().enumerate() {
        if !time.is_finite() || !value.is_finite() {
            return Err(LipmError::NonFiniteBc { index, time, value });
        }
        if time < start - TIME_TOL * spacing(0) || time > end + TIME_TOL * spacing(n - 1) {
            return Err(LipmError::BcOutsideHorizon { index, time, start, end });
        }
        let above = knots.partition_point(|k| k.0 <= time);
        let k = if above == 0 {
            0
        } else if above == n || time - knots[above - 1].0 <= knots[above].0 - time {
            above - 1
        } else {
            above
        };
        if (time - knots[k].0).abs() > TIME_TOL * spacing(k) {
            return Err(LipmError::BcNotAKnot { index, time, nearest: knots[k].0 });
        }
        if let Some((_, first)) = at_knot[k] {
            return Err(LipmError::DuplicateBc { first, second: index, time: knots[k].0 });
        }
        at_knot[k] = Some((value, index));
    }
    for k in [0, n - 1] {
        if at_knot[k].is_none() {
            return Err(LipmError::MissingEndBc { time: knots[k].0 });
        }
    }
    Ok(at_knot)
}

/// Solves the square sparse system given by `triplets` (row, col, value) and `rhs` with faer's
/// sparse LU, checking that the result is finite.
fn sparse_solve(
    method: &'static str,
    dim: usize,
    triplets: &[Triplet<usize, usize, f64>],
    rhs: &[f64],
) -> Result<Vec<f64>, LipmError> {
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(dim, dim, triplets)
        .map_err(|e| LipmError::Sparse { method, detail: format!("{e:?}") })?;
    let lu = matrix.sp_lu().map_err(|e| match e {
        faer::sparse::linalg::LuError::SymbolicSingular { index } => {
            LipmError::Singular { method, detail: format!("structurally singular at pivot {index}") }
        }
        other => LipmError::Sparse { method, detail: format!("{other:?}") },
    })?;
    let mut x = Col::<f64>::from_fn(dim, |i| rhs[i]);
    lu.solve_in_place(x.as_mut());
    let x: Vec<f64> = x.iter().copied().collect();
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(LipmError::Singular { method, detail: format!("non-finite solution component {i}") });
    }
    Ok(x)
}

impl Lipm {
    /// Pendulum of CoM height `com_height` under `gravity` (both finite and positive, SI units):
    /// `ω = sqrt(gravity / com_height)`.
    pub fn new(gravity: f64, com_height: f64) -> Result<Self, LipmError> {
        positive("gravity", gravity)?;
        positive("com_height", com_height)?;
        let omega = (gravity / com_height).sqrt();
        positive("omega", omega)?;
        Ok(Self { omega })
    }

    /// The pendulum's natural frequency `ω = sqrt(g / z_c)` [1/s] (the
    /// capture point is `x + ẋ/ω`).
    #[must_use]
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The validated `ω`.
    fn checked_omega(&self) -> Result<f64, LipmError> {
        positive("omega", self.omega)?;
        Ok(self.omega)
    }

    /// Exact solution over the horizon of `zmp` with BCs `bcs = [(τ_j, X_j)]` (any order).
    ///
    /// Every `τ_j` must be a knot time (within 1e-9 of the smaller neighbouring knot spacing),
    /// at most one BC per knot, and the first and last knot must have one. Between BC times
    /// the solution is a two-point BVP; at knots without a BC, `x` and `ẋ` are continuous.
    ///
    /// On each piece `x = p(t) + a_i e^{−ω(t−t_i)} + b_i e^{ω(t−t_{i+1})}` (see
    /// [`LipmSolution`]). The `2·pieces` coefficients solve one banded system: a BC row
    /// `x(τ) = X` per BC and side, and at a knot without BC the continuity of `x ± ẋ/ω`
    /// (equivalent to that of `x` and `ẋ`), which propagates the `a`s forward and the `b`s
    /// backward with factors `e^{−ω L_i} ≤ 1`, so the system stays well conditioned for any
    /// horizon length. It is solved with faer's sparse LU.
    pub fn solve_exact(&self, zmp: &ZmpProfile, bcs: &[(f64, f64)]) -> Result<LipmSolution, LipmError> {
        let w = self.checked_omega()?;
        let at_knot = knot_bcs(zmp, bcs)?;
        let knots = zmp.knots();
        let m = knots.len() - 1;
        let dim = 2 * m;
        let decay: Vec<f64> = (0..m).map(|i| (-w * (knots[i + 1].0 - knots[i].0)).exp()).collect();
        // Unknowns: a_i at 2i, b_i at 2i + 1. Every row has two entries.
        let mut triplets = Vec::with_capacity(2 * dim);
        let mut rhs = vec![0.0; dim];
        let mut row = |r: usize, (c1, v1): (usize, f64), (c2, v2): (usize, f64), value: f64| {
            triplets.push(Triplet::new(r, c1, v1));
            triplets.push(Triplet::new(r, c2, v2));
            rhs[r] = value;
        };
        // x(t_i⁺) = X on piece i: a_i + b_i E_i = X − p_i; x(t_{i+1}⁻) = X: a_i E_i + b_i = X − p_{i+1}.
        let start_of = |i: usize| ((2 * i, 1.0), (2 * i + 1, decay[i]));
        let end_of = |i: usize| ((2 * i, decay[i]), (2 * i + 1, 1.0));
        let value_at = |k: usize| at_knot[k].map(|(x, _)| x - knots[k].1);
        let (e1, e2) = start_of(0);
        row(0, e1, e2, value_at(0).unwrap_or_default());
        for k in 1..m {
            let (r1, r2) = (2 * k - 1, 2 * k);
            if let Some(value) = value_at(k) {
                let (e1, e2) = end_of(k - 1);
                row(r1, e1, e2, value);
                let (e1, e2) = start_of(k);
                row(r2, e1, e2, value);
            } else {
                let jump = (zmp.slope(k) - zmp.slope(k - 1)) / (2.0 * w);
                // (x + ẋ/ω) continuous: b_{k−1} − b_k E_k = Δṗ / 2ω.
                row(r1, (2 * k - 1, 1.0), (2 * k + 1, -decay[k]), jump);
                // (x − ẋ/ω) continuous: a_{k−1} E_{k−1} − a_k = −Δṗ / 2ω.
                row(r2, (2 * k - 2, decay[k - 1]), (2 * k, -1.0), -jump);
            }
        }
        let (e1, e2) = end_of(m - 1);
        row(dim - 1, e1, e2, value_at(m).unwrap_or_default());
        let coef = sparse_solve("exact", dim, &triplets, &rhs)?;
        let pieces = (0..m)
            .map(|i| Piece {
                t0: knots[i].0,
                t1: knots[i + 1].0,
                p0: knots[i].1,
                slope: zmp.slope(i),
                a: coef[2 * i],
                b: coef[2 * i + 1],
            })
            .collect();
        Ok(LipmSolution { omega: w, pieces })
    }

    /// The paper's linear shooting method for one two-point BVP on `[t0, t1]` with
    /// `x(t0) = x0`, `x(t1) = x1`.
    ///
    /// Integrates, with a fixed-step RK4 of `steps` steps (`h = (t1 − t0)/steps`),
    /// `u: ü = ω²(u − p)`, `u(t0) = x0`, `u̇(t0) = 0` and `v: v̈ = ω² v`, `v(t0) = 0`,
    /// `v̇(t0) = 1`, then returns `x = u + s v` with `s = (x1 − u(t1)) / v(t1)` as samples
    /// `[t, x, ẋ, ẍ]` at the `steps + 1` grid points (`ẍ = ω²(x − p)`).
    ///
    /// `p` is only C⁰ at its knots, so the 4th order holds when every knot inside `(t0, t1)` is
    /// a grid point; otherwise the error is O(h²). The combination cancels about
    /// `ω (t1 − t0) / ln 10` digits, so use it for single cycles, not long horizons.
    pub fn solve_shooting(
        &self,
        zmp: &ZmpProfile,
        t0: f64,
        x0: f64,
        t1: f64,
        x1: f64,
        steps: usize,
    ) -> Result<Vec<[f64; 4]>, LipmError> {
        let w = self.checked_omega()?;
        for (name, value) in [("t0", t0), ("x0", x0), ("t1", t1), ("x1", x1)] {
            if !value.is_finite() {
                return Err(LipmError::NonFiniteInput { name, value });
            }
        }
        if t1 <= t0 {
            return Err(LipmError::EmptyInterval { t0, t1 });
        }
        if steps < 1 {
            return Err(LipmError::TooFewSteps { min: 1, got: steps });
        }
        let w2 = w * w;
        let h = (t1 - t0) / steps as f64;
        let time = |i: usize| if i == steps { t1 } else { t0 + i as f64 * h };
        // State [u, u̇, v, v̇]; both problems share the grid.
        let deriv = |t: f64, s: [f64; 4]| [s[1], w2 * (s[0] - zmp.eval(t).0), s[3], w2 * s[2]];
        let axpy = |s: [f64; 4], k: [f64; 4], c: f64| std::array::from_fn(|j| s[j] + c * k[j]);
        let mut states = Vec::with_capacity(steps + 1);
        let mut s = [x0, 0.0, 0.0, 1.0];
        states.push(s);
        for i in 0..steps {
            let t = time(i);
            let k1 = deriv(t, s);
            let k2 = deriv(t + 0.5 * h, axpy(s, k1, 0.5 * h));
            let k3 = deriv(t + 0.5 * h, axpy(s, k2, 0.5 * h));
            let k4 = deriv(t + h, axpy(s, k3, h));
            s = std::array::from_fn(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]));
            states.push(s);
        }
        let v_end = s[2];
        let shoot = (x1 - s[0]) / v_end;
        if v_end.is_nan() || v_end <= 0.0 || !shoot.is_finite() {
            return Err(LipmError::Singular {
                method: "shooting",
                detail: format!("v(t1) = {v_end}, shooting factor {shoot}"),
            });
        }
        Ok(states
            .iter()
            .enumerate()
            .map(|(i, st)| {
                let t = time(i);
                let x = if i == steps { x1 } else { st[0] + shoot * st[2] };
                [t, x, st[1] + shoot * st[3], w2 * (x - zmp.eval(t).0)]
            })
            .collect())
    }

    /// Central finite differences over the whole horizon of `zmp` on a uniform grid of `n`
    /// intervals (`n ≥ 2`): `(x_{i−1} − 2x_i + x_{i+1})/h² = ω²(x_i − p(t_i))`, with the BCs
    /// as in [`Lipm::solve_exact`] replacing the equation at their grid point. Each BC time
    /// must be a grid point within `h·1e-9` ([`LipmError::BcOffGrid`] names the first that is
    /// not). One sparse tridiagonal system, solved with faer's sparse LU. Returns `(t_i, x_i)`
    /// for `i = 0..=n`; the error is O(h²).
    pub fn solve_finite_difference(
        &self,
        zmp: &ZmpProfile,
        bcs: &[(f64, f64)],
        n: usize,
    ) -> Result<Vec<(f64, f64)>, LipmError> {
        let w = self.checked_omega()?;
        if n < 2 {
            return Err(LipmError::TooFewSteps { min: 2, got: n });
        }
        let at_knot = knot_bcs(zmp, bcs)?;
        let (start, end) = zmp.horizon();
        let h = (end - start) / n as f64;
        let time = |i: usize| if i == n { end } else { start + i as f64 * h };
        let mut fixed: Vec<Option<f64>> = vec![None; n + 1];
        for &(value, index) in at_knot.iter().flatten() {
            let time_bc = bcs[index].0;
            let j = (((time_bc - start) / h).round().max(0.0) as usize).min(n);
            if (time(j) - time_bc).abs() > TIME_TOL * h {
                return Err(LipmError::BcOffGrid { index, time: time_bc, nearest: time(j), h });
            }
            fixed[j] = Some(value);
        }
        let diag = -(2.0 + w * w * h * h);
        let mut triplets = Vec::with_capacity(3 * (n + 1));
        let mut rhs = vec![0.0; n + 1];
        for i in 0..=n {
            match fixed[i] {
                Some(value) => {
                    triplets.push(Triplet::new(i, i, 1.0));
                    rhs[i] = value;
                }
                // i is interior: the ends always carry a BC.
                None => {
                    triplets.push(Triplet::new(i, i - 1, 1.0));
                    triplets.push(Triplet::new(i, i, diag));
                    triplets.push(Triplet::new(i, i + 1, 1.0));
                    rhs[i] = -w * w * h * h * zmp.eval(time(i)).0;
                }
            }
        }
        let x = sparse_solve("finite difference", n + 1, &triplets, &rhs)?;
        Ok(x.into_iter().enumerate().map(|(i, xi)| (time(i), xi)).collect())
    }
}

/// Checks that `value` is finite and positive.
fn positive(name: &'static str, value: f64) -> Result<(), LipmError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(LipmError::InvalidParameter { name, value }) }
}
