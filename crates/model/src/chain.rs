//! The robot seen from its support: one kinematic chain per phase and stance
//! side, with every quantity that does not depend on the phase.

use crate::params::{Leg, RobotParams};
use crate::tree::{BodySpec, Kin, PointCoeffs, ROOT, Tree};
pub use biped_core::DynamicsTerms;
use biped_core::{Dynamics, Side};
use nalgebra::{SMatrix, SVector, Vector2};

/// The seven rigid bodies, by role. In the DSP "stance" is the rear leg and
/// "swing" the front leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Body {
    /// Stance (rear) foot; fixed to the ground in the SSP.
    StanceFoot,
    /// Stance shank (paper's link 1).
    StanceShank,
    /// Stance thigh (paper's link 2).
    StanceThigh,
    /// Trunk (paper's link 0).
    Trunk,
    /// Swing thigh (paper's link 3).
    SwingThigh,
    /// Swing shank (paper's link 4).
    SwingShank,
    /// Swing (front) foot.
    SwingFoot,
}

impl Body {
    /// All bodies, in index order.
    pub const ALL: [Body; 7] = [
        Body::StanceFoot,
        Body::StanceShank,
        Body::StanceThigh,
        Body::Trunk,
        Body::SwingThigh,
        Body::SwingShank,
        Body::SwingFoot,
    ];

    /// Snake-case name, as used in JSON and CSV output.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Body::StanceFoot => "stance_foot",
            Body::StanceShank => "stance_shank",
            Body::StanceThigh => "stance_thigh",
            Body::Trunk => "trunk",
            Body::SwingThigh => "swing_thigh",
            Body::SwingShank => "swing_shank",
            Body::SwingFoot => "swing_foot",
        }
    }

    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

/// A named point of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Landmark {
    /// Toe of the stance (rear) foot; the DSP pivot.
    StanceToe,
    /// Heel of the stance (rear) foot.
    StanceHeel,
    /// Ankle of the stance (rear) leg.
    StanceAnkle,
    /// Knee of the stance (rear) leg.
    StanceKnee,
    /// Hip joint (both thighs and the trunk meet there).
    Hip,
    /// Knee of the swing (front) leg.
    SwingKnee,
    /// Ankle of the swing (front) leg.
    SwingAnkle,
    /// Heel of the swing (front) foot; the DSP pivot.
    SwingHeel,
    /// Toe of the swing (front) foot.
    SwingToe,
    /// Top end of the trunk.
    TrunkTop,
    /// Centre of mass of a body.
    Com(Body),
}

impl Landmark {
    /// The joint and contact points (not the centres of mass), in index order.
    pub const POINTS: [Landmark; 10] = [
        Landmark::StanceToe,
        Landmark::StanceHeel,
        Landmark::StanceAnkle,
        Landmark::StanceKnee,
        Landmark::Hip,
        Landmark::SwingKnee,
        Landmark::SwingAnkle,
        Landmark::SwingHeel,
        Landmark::SwingToe,
        Landmark::TrunkTop,
    ];

    /// Snake-case name, as used in JSON and CSV output.
    #[must_use]
    pub fn name(self) -> String {
        match self {
            Landmark::StanceToe => "stance_toe".into(),
            Landmark::StanceHeel => "stance_heel".into(),
            Landmark::StanceAnkle => "stance_ankle".into(),
            Landmark::StanceKnee => "stance_knee".into(),
            Landmark::Hip => "hip".into(),
            Landmark::SwingKnee => "swing_knee".into(),
            Landmark::SwingAnkle => "swing_ankle".into(),
            Landmark::SwingHeel => "swing_heel".into(),
            Landmark::SwingToe => "swing_toe".into(),
            Landmark::TrunkTop => "trunk_top".into(),
            Landmark::Com(b) => format!("com_{}", b.name()),
        }
    }
}

/// Mass properties of one body as the chain uses them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BodyInfo {
    /// Mass \[kg\].
    pub mass: f64,
    /// Inertia about the centre of mass [kg·m²].
    pub inertia: f64,
    /// Distance of the centre of mass from the body's proximal point *in
    /// this chain* along the body's direction \[m\] (for the stance shank the
    /// proximal point is the ankle, so this is `length − com`).
    pub com_offset: f64,
}

/// A force applied at a point of the robot (world frame, newtons).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// Where it acts.
    pub at: Landmark,
    /// The force `(F_x, F_z)` \[N\].
    pub force: Vector2<f64>,
}

/// The ground contact region along x (flat ground): `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SupportPolygon {
    /// Rear bound \[m\].
    pub lo: f64,
    /// Front bound \[m\].
    pub hi: f64,
}

impl SupportPolygon {
    /// Signed distance of `x` to the nearest bound: positive inside,
    /// negative outside.
    #[must_use]
    pub fn margin(&self, x: f64) -> f64 {
        (x - self.lo).min(self.hi - x)
    }
}

/// One kinematic chain of the robot: the SSP chain (`N = 6`,
/// `q = [θ1..θ5, θ0]`, rooted at the stance ankle) or the DSP chain
/// (`N = 7`, `q = [φ1, θ1..θ5, θ0]`, rooted at the rear toe).
///
/// Every position method takes the chain origin's x coordinate `origin` on
/// flat ground (z = 0): the stance ankle in the SSP, the rear toe in the DSP.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain<const N: usize> {
    pub(crate) tree: Tree<N>,
    pub(crate) landmarks: [PointCoeffs<N>; 10],
    pub(crate) stance: Side,
    pub(crate) stance_leg: Leg,
    pub(crate) swing_leg: Leg,
    pub(crate) trunk_length: f64,
    com_offsets: [f64; 7],
}

/// The SSP chain.
pub type SspModel = Chain<6>;
/// The DSP chain.
pub type DspModel = Chain<7>;

impl<const N: usize> Chain<N> {
    /// Builds the chain; `N` must be 6 (SSP) or 7 (DSP).
    pub(crate) fn build(params: &RobotParams, stance: Side) -> Self {
        assert!(N == 6 || N == 7, "a biped chain has 6 (SSP) or 7 (DSP) coordinates");
        let dsp = N == 7;
        let st = *params.leg(stance);
        let sw = *params.leg(stance.other());
        let tr = params.trunk;
        // Segment indices; the DSP prepends the rear foot.
        let o = usize::from(dsp);
        let (shank, thigh, swthigh, swshank, swfoot, trunk) = (o, o + 1, o + 2, o + 3, o + 4, o + 5);
        let mut parent = [ROOT; N];
        let mut joint = [0.0; N];
        if dsp {
            parent[shank] = 0;
            joint[shank] = -st.foot.toe;
        }
        parent[thigh] = shank;
        joint[thigh] = st.shank.length;
        parent[swthigh] = thigh;
        joint[swthigh] = st.thigh.length;
        parent[swshank] = swthigh;
        joint[swshank] = sw.thigh.length;
        parent[swfoot] = swshank;
        joint[swfoot] = sw.shank.length;
        parent[trunk] = thigh;
        joint[trunk] = st.thigh.length;

        let on = |mass: f64, inertia: f64, s: usize, d: f64| BodySpec {
            mass,
            inertia,
            on: Some((s, d)),
            fixed_com: Vector2::zeros(),
        };
        let stance_foot = if dsp {
            on(st.foot.mass, st.foot.inertia, 0, -st.foot.toe)
        } else {
            BodySpec { mass: st.foot.mass, inertia: st.foot.inertia, on: None, fixed_com: Vector2::zeros() }
        };
        let specs = [
            stance_foot,
            on(st.shank.mass, st.shank.inertia, shank, st.shank.length - st.shank.com),
            on(st.thigh.mass, st.thigh.inertia, thigh, st.thigh.length - st.thigh.com),
            on(tr.mass, tr.inertia, trunk, tr.com),
            on(sw.thigh.mass, sw.thigh.inertia, swthigh, sw.thigh.com),
            on(sw.shank.mass, sw.shank.inertia, swshank, sw.shank.com),
            on(sw.foot.mass, sw.foot.inertia, swfoot, 0.0),
        ];
        let com_offsets = specs.map(|s| s.on.map_or(0.0, |(_, d)| d));
        let tree = Tree::new(parent, joint, specs, params.gravity);
        let fixed = |x: f64| PointCoeffs::fixed(Vector2::new(x, 0.0));
        let (toe, heel, ankle) = if dsp {
            (
                tree.point_on(0, 0.0),
                tree.point_on(0, -st.foot.toe - st.foot.heel),
                tree.point_on(0, -st.foot.toe),
            )
        } else {
            (fixed(st.foot.toe), fixed(-st.foot.heel), fixed(0.0))
        };
        let landmarks = [
            toe,
            heel,
            ankle,
            tree.point_on(shank, st.shank.length),
            tree.point_on(thigh, st.thigh.length),
            tree.point_on(swthigh, sw.thigh.length),
            tree.point_on(swshank, sw.shank.length),
            tree.point_on(swfoot, -sw.foot.heel),
            tree.point_on(swfoot, sw.foot.toe),
            tree.point_on(trunk, tr.length),
        ];
        Chain { tree, landmarks, stance, stance_leg: st, swing_leg: sw, trunk_length: tr.length, com_offsets }
    }

    /// The physical leg in stance (rear leg in the DSP).
    #[must_use]
    pub fn stance(&self) -> Side {
        self.stance
    }

    /// Parameters of the stance (rear) leg.
    #[must_use]
    pub fn stance_leg(&self) -> &Leg {
        &self.stance_leg
    }

    /// Parameters of the swing (front) leg.
    #[must_use]
    pub fn swing_leg(&self) -> &Leg {
        &self.swing_leg
    }

    /// Trunk length (hip to top) \[m\].
    #[must_use]
    pub fn trunk_length(&self) -> f64 {
        self.trunk_length
    }

    /// Gravitational acceleration [m/s²].
    #[must_use]
    pub fn gravity_constant(&self) -> f64 {
        self.tree.gravity
    }

    /// Total mass \[kg\].
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        self.tree.total_mass
    }

    /// Mass, inertia and centre-of-mass offset of `body` as this chain uses them.
    #[must_use]
    pub fn body_info(&self, body: Body) -> BodyInfo {
        let b = &self.tree.bodies[body.index()];
        BodyInfo { mass: b.mass, inertia: b.inertia, com_offset: self.com_offsets[body.index()] }
    }

    pub(crate) fn coeffs(&self, lm: Landmark) -> &PointCoeffs<N> {
        match lm {
            Landmark::Com(b) => &self.tree.bodies[b.index()].com,
            Landmark::StanceToe => &self.landmarks[0],
            Landmark::StanceHeel => &self.landmarks[1],
            Landmark::StanceAnkle => &self.landmarks[2],
            Landmark::StanceKnee => &self.landmarks[3],
            Landmark::Hip => &self.landmarks[4],
            Landmark::SwingKnee => &self.landmarks[5],
            Landmark::SwingAnkle => &self.landmarks[6],
            Landmark::SwingHeel => &self.landmarks[7],
            Landmark::SwingToe => &self.landmarks[8],
            Landmark::TrunkTop => &self.landmarks[9],
        }
    }

    pub(crate) fn kin(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Kin<N> {
        self.tree.kin(q, qd)
    }

    pub(crate) fn kin_q(&self, q: &SVector<f64, N>) -> Kin<N> {
        self.tree.kin(q, &SVector::zeros())
    }

    /// Kinematics at `(q, q̇)` with the trigonometry evaluated once: use it
    /// when several points, Jacobians or `J̇q̇` are needed at the same state.
    #[must_use]
    pub fn at(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> ChainState<'_, N> {
        ChainState { chain: self, kin: self.kin(q, qd) }
    }

    /// Absolute angles of the segments `α = P q` (segment order = coordinate order).
    #[must_use]
    pub fn segment_angles(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.tree.absolute(q)
    }

    /// Joint coordinates from absolute segment angles, `q = P⁻¹ α`.
    #[must_use]
    pub fn joint_coordinates(&self, alpha: &SVector<f64, N>) -> SVector<f64, N> {
        self.tree.relative(alpha)
    }

    /// Absolute angle of `body` (0 for the stance foot in the SSP).
    #[must_use]
    pub fn body_angle(&self, body: Body, q: &SVector<f64, N>) -> f64 {
        self.tree.bodies[body.index()].segment.map_or(0.0, |s| self.tree.absolute(q)[s])
    }

    /// Mass matrix `M(q)`, symmetric positive definite.
    #[must_use]
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let kin = self.kin_q(q);
        self.tree.congruence(self.tree.d_matrix(&kin))
    }

    /// Christoffel matrix `C(q, q̇)`: `Ṁ − 2C` is skew-symmetric.
    #[must_use]
    pub fn coriolis_matrix(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let kin = self.kin(q, qd);
        self.tree.congruence(self.tree.coriolis_matrix_alpha(&kin))
    }

    /// Velocity-product vector `C(q, q̇) q̇`.
    #[must_use]
    pub fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let kin = self.kin(q, qd);
        self.tree.subtree_sum(&self.tree.coriolis_alpha(&kin))
    }

    /// Gravity vector `G(q)`.
    #[must_use]
    pub fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let kin = self.kin_q(q);
        self.tree.subtree_sum(&self.tree.gravity_alpha(&kin))
    }

    /// `C(q, q̇) q̇ + G(q)`.
    #[must_use]
    pub fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let kin = self.kin(q, qd);
        self.tree.subtree_sum(&(self.tree.coriolis_alpha(&kin) + self.tree.gravity_alpha(&kin)))
    }

    /// `M(q)`, `C(q, q̇)` and `G(q)` together, sharing one trigonometric
    /// evaluation (what a model-based controller needs each step).
    #[must_use]
    pub fn terms(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> DynamicsTerms<N> {
        self.at(q, qd).terms()
    }

    /// Inverse dynamics of the free tree (no contact forces): `M q̈ + C q̇ + G`.
    #[must_use]
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let kin = self.kin(q, qd);
        let add = self.tree.absolute(qdd);
        let d = self.tree.d_matrix(&kin);
        self.tree.subtree_sum(&(d * add + self.tree.coriolis_alpha(&kin) + self.tree.gravity_alpha(&kin)))
    }

    /// Kinetic energy `½ q̇ᵀ M q̇` \[J\].
    #[must_use]
    pub fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        self.tree.kinetic_energy(&self.kin(q, qd))
    }

    /// Potential energy, zero with every mass at ground height \[J\].
    #[must_use]
    pub fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        self.tree.potential_energy(&self.kin_q(q))
    }

    /// Position of a landmark (world frame).
    #[must_use]
    pub fn landmark(&self, lm: Landmark, q: &SVector<f64, N>, origin: f64) -> Vector2<f64> {
        self.at(q, &SVector::zeros()).landmark(lm, origin)
    }

    /// Velocity of a landmark.
    #[must_use]
    pub fn landmark_velocity(&self, lm: Landmark, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Vector2<f64> {
        self.at(q, qd).landmark_velocity(lm)
    }

    /// Jacobian `∂p/∂q` of a landmark (2×N).
    #[must_use]
    pub fn landmark_jacobian(&self, lm: Landmark, q: &SVector<f64, N>) -> SMatrix<f64, 2, N> {
        self.at(q, &SVector::zeros()).landmark_jacobian(lm)
    }

    /// `J̇(q, q̇) q̇` of a landmark: its acceleration at `q̈ = 0`.
    #[must_use]
    pub fn landmark_jdot_qdot(
        &self,
        lm: Landmark,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector2<f64> {
        self.at(q, qd).landmark_jdot_qdot(lm)
    }

    /// Generalized force `Jᵀ F` of a force applied at a landmark.
    #[must_use]
    pub fn generalized_force(&self, f: &PointForce, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.landmark_jacobian(f.at, q).transpose() * f.force
    }

    /// Whole-body centre of mass.
    #[must_use]
    pub fn com(&self, q: &SVector<f64, N>, origin: f64) -> Vector2<f64> {
        self.at(q, &SVector::zeros()).com(origin)
    }

    /// Jacobian of the whole-body centre of mass (2×N).
    #[must_use]
    pub fn com_jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 2, N> {
        self.at(q, &SVector::zeros()).com_jacobian()
    }

    /// The ZMP by MODEL.md's formula over every body:
    /// `[Σ m(z̈+g)x − Σ m ẍ z + Σ I α̈] / Σ m(z̈+g)`.
    #[must_use]
    pub fn zmp(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>, qdd: &SVector<f64, N>, origin: f64) -> f64 {
        self.at(q, qd).zmp(qdd, origin)
    }

    /// Total ground reaction force: `Σ m p̈ + m g e_z − Σ F_ext`.
    #[must_use]
    pub fn total_ground_force(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        external: &[PointForce],
    ) -> Vector2<f64> {
        self.at(q, qd).total_ground_force(qdd, external)
    }

    /// Moment about the point `o` of the ground reactions
    /// (counter-clockwise, from the whole-body angular momentum balance).
    pub(crate) fn ground_moment_about(
        &self,
        kin: &Kin<N>,
        add: &SVector<f64, N>,
        o: Vector2<f64>,
        external: &[PointForce],
    ) -> f64 {
        let g = self.tree.gravity;
        let mut m = 0.0;
        for b in &self.tree.bodies {
            let r = self.tree.point(kin, &b.com) - o;
            let a = self.tree.point_acceleration(kin, &b.com, add);
            // dH/dt − moment of gravity
            m += b.mass * biped_core::cross(&r, &a) + b.segment.map_or(0.0, |s| b.inertia * add[s]);
            m += b.mass * g * r.x;
        }
        for e in external {
            let r = self.tree.point(kin, self.coeffs(e.at)) - o;
            m -= biped_core::cross(&r, &e.force);
        }
        m
    }

    /// Segment-angle generalized forces of external point forces, `Σ J_αᵀ F`.
    pub(crate) fn external_alpha(&self, kin: &Kin<N>, external: &[PointForce]) -> SVector<f64, N> {
        let mut f = SVector::<f64, N>::zeros();
        for e in external {
            f += self.tree.point_jacobian_alpha(kin, self.coeffs(e.at)).transpose() * e.force;
        }
        f
    }
}

/// A chain evaluated at one state `(q, q̇)` (see [`Chain::at`]). Every
/// method equals the [`Chain`] method of the same name at that state.
#[derive(Debug, Clone, Copy)]
pub struct ChainState<'a, const N: usize> {
    pub(crate) chain: &'a Chain<N>,
    pub(crate) kin: Kin<N>,
}

impl<'a, const N: usize> ChainState<'a, N> {
    /// The chain this state is of.
    #[must_use]
    pub fn chain(&self) -> &'a Chain<N> {
        self.chain
    }
}

impl<const N: usize> ChainState<'_, N> {
    /// `M`, `C` and `G` at this state (see [`Chain::terms`]).
    #[must_use]
    pub fn terms(&self) -> DynamicsTerms<N> {
        let (tree, kin) = (&self.chain.tree, &self.kin);
        DynamicsTerms {
            mass: tree.congruence(tree.d_matrix(kin)),
            coriolis: tree.congruence(tree.coriolis_matrix_alpha(kin)),
            gravity: tree.subtree_sum(&tree.gravity_alpha(kin)),
        }
    }

    /// The same configuration with the rates `q̇`: equals
    /// `chain.at(q, q̇)` bit for bit, reusing this state's trigonometry.
    #[must_use]
    pub fn with_rates(&self, qd: &SVector<f64, N>) -> Self {
        let mut kin = self.kin;
        kin.rate = self.chain.tree.absolute(qd);
        ChainState { chain: self.chain, kin }
    }

    /// ZMP x of the motion with accelerations `q̈` (see [`Chain::zmp`]).
    #[must_use]
    pub fn zmp(&self, qdd: &SVector<f64, N>, origin: f64) -> f64 {
        self.zmp_and_normal(qdd, origin).0
    }

    /// [`Self::zmp`] and the vertical ground force that motion needs,
    /// `Σ m (p̈_z + g)` \[N\] (the ZMP's denominator; external forces
    /// aside). Where that force is not positive the ground would have to
    /// pull: the ZMP is a number, not a centre of pressure.
    #[must_use]
    pub fn zmp_and_normal(&self, qdd: &SVector<f64, N>, origin: f64) -> (f64, f64) {
        let tree = &self.chain.tree;
        let add = tree.absolute(qdd);
        let g = tree.gravity;
        let (mut num, mut den) = (0.0, 0.0);
        for b in &tree.bodies {
            let p = tree.point(&self.kin, &b.com) + Vector2::new(origin, 0.0);
            let a = tree.point_acceleration(&self.kin, &b.com, &add);
            let w = b.mass * (a.y + g);
            num += w * p.x - b.mass * a.x * p.y + b.segment.map_or(0.0, |s| b.inertia * add[s]);
            den += w;
        }
        (num / den, den)
    }

    /// Total ground reaction force (see [`Chain::total_ground_force`]).
    #[must_use]
    pub fn total_ground_force(&self, qdd: &SVector<f64, N>, external: &[PointForce]) -> Vector2<f64> {
        let tree = &self.chain.tree;
        let add = tree.absolute(qdd);
        let mut f = tree.momentum_rate(&self.kin, &add) + Vector2::new(0.0, tree.total_mass * tree.gravity);
        for e in external {
            f -= e.force;
        }
        f
    }

    /// Position of a landmark.
    #[must_use]
    pub fn landmark(&self, lm: Landmark, origin: f64) -> Vector2<f64> {
        self.chain.tree.point(&self.kin, self.chain.coeffs(lm)) + Vector2::new(origin, 0.0)
    }

    /// Velocity of a landmark.
    #[must_use]
    pub fn landmark_velocity(&self, lm: Landmark) -> Vector2<f64> {
        self.chain.tree.point_velocity(&self.kin, self.chain.coeffs(lm))
    }

    /// Jacobian of a landmark (2×N).
    #[must_use]
    pub fn landmark_jacobian(&self, lm: Landmark) -> SMatrix<f64, 2, N> {
        self.chain.tree.point_jacobian(&self.kin, self.chain.coeffs(lm))
    }

    /// `J̇ q̇` of a landmark.
    #[must_use]
    pub fn landmark_jdot_qdot(&self, lm: Landmark) -> Vector2<f64> {
        self.chain.tree.point_jdot_qdot(&self.kin, self.chain.coeffs(lm))
    }

    /// Whole-body centre of mass.
    #[must_use]
    pub fn com(&self, origin: f64) -> Vector2<f64> {
        let t = &self.chain.tree;
        let mut c = Vector2::zeros();
        for b in &t.bodies {
            c += t.point(&self.kin, &b.com) * b.mass;
        }
        c / t.total_mass + Vector2::new(origin, 0.0)
    }

    /// Jacobian of the whole-body centre of mass (2×N).
    #[must_use]
    pub fn com_jacobian(&self) -> SMatrix<f64, 2, N> {
        let t = &self.chain.tree;
        let mut j = SMatrix::<f64, 2, N>::zeros();
        for b in &t.bodies {
            j += t.point_jacobian_alpha(&self.kin, &b.com) * b.mass;
        }
        t.columns_to_joints(j) / t.total_mass
    }

    /// `J̇ q̇` of the whole-body centre of mass.
    #[must_use]
    pub fn com_jdot_qdot(&self) -> Vector2<f64> {
        let t = &self.chain.tree;
        let mut a = Vector2::zeros();
        for b in &t.bodies {
            a += t.point_jdot_qdot(&self.kin, &b.com) * b.mass;
        }
        a / t.total_mass
    }
}

impl<const N: usize> Dynamics<N> for Chain<N> {
    /// The free tree's terms ([`Chain::terms`]); for the DSP use the
    /// reduced model instead.
    fn terms(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> DynamicsTerms<N> {
        Chain::terms(self, q, qd)
    }
}
