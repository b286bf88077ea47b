//! The planar kinematic tree behind both phases.
//!
//! Every body of the robot rotates with one *segment angle* `α_k`, and every
//! segment hangs from a parent segment: `α_k = α_parent(k) + q_k` (the root's
//! parent angle is 0). Any point of the robot is then
//! `p = origin + offset + Σ_k r_k e(α_k)` with constant coefficients `r_k`.
//! With `D_kl = c_kl cos(α_k − α_l)`, `c_kl = Σ_b m_b r_bk r_bl + δ_kl I_k`,
//! the kinetic energy is `½ α̇ᵀ D α̇`, the Christoffel matrix in segment
//! angles is `C_kl = c_kl sin(α_k − α_l) α̇_l` and gravity is
//! `G_k = g γ_k cos α_k`, `γ_k = Σ_b m_b r_bk`. The joint coordinates follow
//! by the constant congruence `α = P q`: `M = PᵀDP`, `C = PᵀC_αP`,
//! `G = PᵀG_α`. `P` is never formed: `P x` is a cumulative sum from the root,
//! `Pᵀ x` a sum over each subtree (segment 0 is the single root and children
//! have larger indices than their parent).

use nalgebra::{SMatrix, SVector, Vector2};

/// Marks the root segment in [`Tree::parent`].
pub(crate) const ROOT: usize = usize::MAX;

/// A point of the robot as `offset + Σ_k r_k e(α_k)`, relative to the chain
/// origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointCoeffs<const N: usize> {
    pub(crate) offset: Vector2<f64>,
    pub(crate) r: SVector<f64, N>,
}

/// A rigid body of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TreeBody<const N: usize> {
    pub(crate) mass: f64,
    /// Inertia about the centre of mass.
    pub(crate) inertia: f64,
    /// The segment the body rotates with; `None` for a body fixed to the ground.
    pub(crate) segment: Option<usize>,
    pub(crate) com: PointCoeffs<N>,
}

/// Trigonometry and rates of one state, computed once and shared.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kin<const N: usize> {
    pub(crate) sin: SVector<f64, N>,
    pub(crate) cos: SVector<f64, N>,
    /// Segment angular rates `α̇ = P q̇`.
    pub(crate) rate: SVector<f64, N>,
}

impl<const N: usize> Kin<N> {
    #[inline]
    pub(crate) fn e(&self, k: usize) -> Vector2<f64> {
        Vector2::new(self.cos[k], self.sin[k])
    }
    #[inline]
    pub(crate) fn e_perp(&self, k: usize) -> Vector2<f64> {
        Vector2::new(-self.sin[k], self.cos[k])
    }
}

/// Structure and mass distribution of a planar tree with `N` segments.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tree<const N: usize> {
    pub(crate) parent: [usize; N],
    /// Distance along the parent segment from the parent's proximal point to
    /// this segment's joint (for the root: unused).
    pub(crate) joint_offset: [f64; N],
    pub(crate) c: SMatrix<f64, N, N>,
    pub(crate) gamma: SVector<f64, N>,
    pub(crate) gravity: f64,
    pub(crate) total_mass: f64,
    pub(crate) bodies: [TreeBody<N>; 7],
}

/// Body description used to build a [`Tree`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodySpec {
    pub(crate) mass: f64,
    pub(crate) inertia: f64,
    /// Segment and distance of the centre of mass along it; `None` for a
    /// body fixed at `fixed_com` (relative to the origin).
    pub(crate) on: Option<(usize, f64)>,
    pub(crate) fixed_com: Vector2<f64>,
}

impl<const N: usize> Tree<N> {
    pub(crate) fn new(
        parent: [usize; N],
        joint_offset: [f64; N],
        bodies: [BodySpec; 7],
        gravity: f64,
    ) -> Self {
        // One root, segment 0; every parent before its children. The
        // traversals below rely on this and skip segment 0.
        assert!(N > 0 && parent[0] == ROOT, "segment 0 is the root");
        for (k, &p) in parent.iter().enumerate().skip(1) {
            assert!(p < k, "segments must be ordered parent before child");
        }
        let mut tree = Tree {
            parent,
            joint_offset,
            c: SMatrix::zeros(),
            gamma: SVector::zeros(),
            gravity,
            total_mass: 0.0,
            bodies: [TreeBody {
                mass: 0.0,
                inertia: 0.0,
                segment: None,
                com: PointCoeffs::fixed(Vector2::zeros()),
            }; 7],
        };
        for (i, spec) in bodies.iter().enumerate() {
            let com = match spec.on {
                Some((s, d)) => tree.point_on(s, d),
                None => PointCoeffs::fixed(spec.fixed_com),
            };
            tree.bodies[i] =
                TreeBody { mass: spec.mass, inertia: spec.inertia, segment: spec.on.map(|(s, _)| s), com };
            tree.total_mass += spec.mass;
            tree.c += com.r * com.r.transpose() * spec.mass;
            tree.gamma += com.r * spec.mass;
            if let Some((s, _)) = spec.on {
                tree.c[(s, s)] += spec.inertia;
            }
        }
        tree
    }

    /// The point at distance `d` along segment `s` from its proximal point.
    pub(crate) fn point_on(&self, s: usize, d: f64) -> PointCoeffs<N> {
        let mut r = SVector::<f64, N>::zeros();
        r[s] = d;
        let mut k = s;
        while self.parent[k] != ROOT {
            let p = self.parent[k];
            r[p] += self.joint_offset[k];
            k = p;
        }
        PointCoeffs { offset: Vector2::zeros(), r }
    }

    /// `P x`: segment angles (or rates) from joint coordinates.
    #[inline]
    pub(crate) fn absolute(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        let mut a = *x;
        for k in 1..N {
            a[k] += a[self.parent[k]];
        }
        a
    }

    /// `P⁻¹ a`: joint coordinates from segment angles.
    #[inline]
    pub(crate) fn relative(&self, a: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = *a;
        for k in 1..N {
            x[k] -= a[self.parent[k]];
        }
        x
    }

    /// `Pᵀ v`: sums of `v` over each segment's subtree.
    #[inline]
    pub(crate) fn subtree_sum(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        let mut s = *v;
        for k in (1..N).rev() {
            s[self.parent[k]] += s[k];
        }
        s
    }

    /// `P⁻ᵀ τ`: the net torque on each segment from joint torques
    /// (own joint minus its children's joints).
    #[inline]
    pub(crate) fn segment_torques(&self, tau: &SVector<f64, N>) -> SVector<f64, N> {
        let mut t = *tau;
        for k in 1..N {
            t[self.parent[k]] -= tau[k];
        }
        t
    }

    /// `Pᵀ X P`.
    pub(crate) fn congruence(&self, mut x: SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        for k in (1..N).rev() {
            let p = self.parent[k];
            for j in 0..N {
                x[(p, j)] += x[(k, j)];
            }
        }
        for k in (1..N).rev() {
            let p = self.parent[k];
            for i in 0..N {
                x[(i, p)] += x[(i, k)];
            }
        }
        x
    }

    /// `X P` for a 2-row matrix (point Jacobians): column subtree sums.
    #[inline]
    pub(crate) fn columns_to_joints(&self, mut x: SMatrix<f64, 2, N>) -> SMatrix<f64, 2, N> {
        for k in (1..N).rev() {
            let p = self.parent[k];
            x[(0, p)] += x[(0, k)];
            x[(1, p)] += x[(1, k)];
        }
        x
    }

    pub(crate) fn kin(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Kin<N> {
        let alpha = self.absolute(q);
        let mut sin = SVector::zeros();
        let mut cos = SVector::zeros();
        for k in 0..N {
            let (s, c) = alpha[k].sin_cos();
            sin[k] = s;
            cos[k] = c;
        }
        Kin { sin, cos, rate: self.absolute(qd) }
    }

    /// `D_kl = c_kl cos(α_k − α_l)` for `k ≠ l` (`D_kk = c_kk`).
    #[inline]
    pub(crate) fn d_entry(&self, kin: &Kin<N>, k: usize, l: usize) -> f64 {
        self.c[(k, l)] * (kin.cos[k] * kin.cos[l] + kin.sin[k] * kin.sin[l])
    }

    /// `D(α)`, the mass matrix in segment angles.
    pub(crate) fn d_matrix(&self, kin: &Kin<N>) -> SMatrix<f64, N, N> {
        let mut d = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            d[(k, k)] = self.c[(k, k)];
            for l in 0..k {
                let v = self.d_entry(kin, k, l);
                d[(k, l)] = v;
                d[(l, k)] = v;
            }
        }
        d
    }

    /// `sin(α_k − α_l)`.
    #[inline]
    fn sin_diff(kin: &Kin<N>, k: usize, l: usize) -> f64 {
        kin.sin[k] * kin.cos[l] - kin.cos[k] * kin.sin[l]
    }

    /// Velocity-product terms in segment angles, `C_α(α, α̇) α̇`.
    pub(crate) fn coriolis_alpha(&self, kin: &Kin<N>) -> SVector<f64, N> {
        let mut h = SVector::<f64, N>::zeros();
        for k in 0..N {
            for l in 0..k {
                let s = Self::sin_diff(kin, k, l);
                let cs = self.c[(k, l)] * s;
                h[k] += cs * kin.rate[l] * kin.rate[l];
                h[l] -= cs * kin.rate[k] * kin.rate[k];
            }
        }
        h
    }

    /// Row `k` of [`Self::coriolis_alpha`] alone, `Σ_l c_kl sin(α_k − α_l) α̇_l²`
    /// (summed over `l` in order, so not bit for bit that entry).
    pub(crate) fn coriolis_alpha_row(&self, kin: &Kin<N>, k: usize) -> f64 {
        let mut h = 0.0;
        for l in (0..N).filter(|&l| l != k) {
            h += self.c[(k, l)] * Self::sin_diff(kin, k, l) * kin.rate[l] * kin.rate[l];
        }
        h
    }

    /// The Christoffel matrix in segment angles, `C_kl = c_kl sin(α_k − α_l) α̇_l`.
    pub(crate) fn coriolis_matrix_alpha(&self, kin: &Kin<N>) -> SMatrix<f64, N, N> {
        let mut cm = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            for l in 0..k {
                let s = Self::sin_diff(kin, k, l);
                let cs = self.c[(k, l)] * s;
                cm[(k, l)] = cs * kin.rate[l];
                cm[(l, k)] = -cs * kin.rate[k];
            }
        }
        cm
    }

    /// Gravity in segment angles.
    #[inline]
    pub(crate) fn gravity_alpha(&self, kin: &Kin<N>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|k, _| self.gravity_alpha_row(kin, k))
    }

    /// Entry `k` of [`Self::gravity_alpha`].
    #[inline]
    pub(crate) fn gravity_alpha_row(&self, kin: &Kin<N>, k: usize) -> f64 {
        self.gravity * self.gamma[k] * kin.cos[k]
    }

    #[inline]
    pub(crate) fn point(&self, kin: &Kin<N>, p: &PointCoeffs<N>) -> Vector2<f64> {
        let mut x = p.offset;
        for k in 0..N {
            if p.r[k] != 0.0 {
                x += kin.e(k) * p.r[k];
            }
        }
        x
    }

    /// Point Jacobian with respect to the segment angles.
    #[inline]
    pub(crate) fn point_jacobian_alpha(&self, kin: &Kin<N>, p: &PointCoeffs<N>) -> SMatrix<f64, 2, N> {
        let mut j = SMatrix::<f64, 2, N>::zeros();
        for k in 0..N {
            let v = kin.e_perp(k) * p.r[k];
            j[(0, k)] = v.x;
            j[(1, k)] = v.y;
        }
        j
    }

    /// Point Jacobian with respect to the joint coordinates.
    #[inline]
    pub(crate) fn point_jacobian(&self, kin: &Kin<N>, p: &PointCoeffs<N>) -> SMatrix<f64, 2, N> {
        self.columns_to_joints(self.point_jacobian_alpha(kin, p))
    }

    /// Time derivative of the segment-angle Jacobian (columns `−r_k e(α_k) α̇_k`).
    #[inline]
    pub(crate) fn point_jacobian_alpha_dot(&self, kin: &Kin<N>, p: &PointCoeffs<N>) -> SMatrix<f64, 2, N> {
        let mut j = SMatrix::<f64, 2, N>::zeros();
        for k in 0..N {
            let v = kin.e(k) * (-p.r[k] * kin.rate[k]);
            j[(0, k)] = v.x;
            j[(1, k)] = v.y;
        }
        j
    }

    /// `J̇ q̇ = −Σ r_k e(α_k) α̇_k²`.
    #[inline]
    pub(crate) fn point_jdot_qdot(&self, kin: &Kin<N>, p: &PointCoeffs<N>) -> Vector2<f64> {
        let mut a = Vector2::zeros();
        for k in 0..N {
            a -= kin.e(k) * (p.r[k] * kin.rate[k] * kin.rate[k]);
        }
        a
    }

    /// Point velocity.
    #[inline]
    pub(crate) fn point_velocity(&self, kin: &Kin<N>, p: &PointCoeffs<N>) -> Vector2<f64> {
        let mut v = Vector2::zeros();
        for k in 0..N {
            v += kin.e_perp(k) * (p.r[k] * kin.rate[k]);
        }
        v
    }

    /// Point acceleration given segment angular accelerations.
    #[inline]
    pub(crate) fn point_acceleration(
        &self,
        kin: &Kin<N>,
        p: &PointCoeffs<N>,
        alpha_dd: &SVector<f64, N>,
    ) -> Vector2<f64> {
        let mut a = Vector2::zeros();
        for k in 0..N {
            a += (kin.e_perp(k) * alpha_dd[k] - kin.e(k) * (kin.rate[k] * kin.rate[k])) * p.r[k];
        }
        a
    }

    pub(crate) fn kinetic_energy(&self, kin: &Kin<N>) -> f64 {
        let d = self.d_matrix(kin);
        0.5 * (kin.rate.transpose() * d * kin.rate)[0]
    }

    /// Potential energy relative to all masses at ground height.
    pub(crate) fn potential_energy(&self, kin: &Kin<N>) -> f64 {
        self.bodies.iter().map(|b| b.mass * self.gravity * self.point(kin, &b.com).y).sum()
    }

    /// Sum over bodies of `m_b p̈_b` (the rate of total linear momentum).
    pub(crate) fn momentum_rate(&self, kin: &Kin<N>, alpha_dd: &SVector<f64, N>) -> Vector2<f64> {
        let mut f = Vector2::zeros();
        for k in 0..N {
            f += (kin.e_perp(k) * alpha_dd[k] - kin.e(k) * (kin.rate[k] * kin.rate[k])) * self.gamma[k];
        }
        f
    }
}

impl<const N: usize> PointCoeffs<N> {
    pub(crate) fn fixed(offset: Vector2<f64>) -> Self {
        Self { offset, r: SVector::zeros() }
    }
}
