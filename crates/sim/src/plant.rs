//! The real robot: its state in either phase, its dynamics over one
//! integration step, the heights of its foot points (the guards of the
//! hybrid automaton) and its ground reactions.

use crate::integrate::{Dopri, step};
use crate::outcome::FallReason;
use crate::sample::{ContactState, Coordinates};
use biped_core::{Phase, Side};
use biped_gait::capture::{SupportSpan, viable_dcm};
use biped_model::{Baumgarte, ChainState, Landmark, PointForce, Robot, Vector7};
use nalgebra::{Vector2, Vector6};

/// The real robot's state.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Plant {
    /// Single support on `stance`, its ankle at `origin`; `toe`: the swing
    /// toe held on the floor at this point (after the front foot landed
    /// while the rear toe still pushed, or after a scuff), until its normal
    /// force would pull.
    Ssp { stance: Side, origin: f64, q: Vector6<f64>, qd: Vector6<f64>, toe: Option<Hold> },
    /// Double support, rear toe at `origin`, front heel held at `heel`;
    /// `rear_flat`: the rear heel is on the floor too (the rear foot has not
    /// started to rotate), until its normal force would pull.
    Dsp { rear: Side, origin: f64, heel: Vector2<f64>, q: Vector7, qd: Vector7, rear_flat: bool },
}

/// A swing toe held on the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hold {
    /// Where \[m\].
    pub(crate) at: Vector2<f64>,
    /// Held by its normal force only (sliding, frictionless, an
    /// approximation): when the sticking contact would pull, or needs more
    /// friction than `μ`, but the normal force alone still pushes.
    pub(crate) slide: bool,
}

/// Most external forces acting at once (pushes plus a held contact).
pub(crate) const MAX_FORCES: usize = 17;

/// External point forces, on the stack.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Forces {
    buf: [PointForce; MAX_FORCES],
    n: usize,
}

impl Default for Forces {
    fn default() -> Self {
        Forces { buf: [PointForce { at: Landmark::Hip, force: Vector2::zeros() }; MAX_FORCES], n: 0 }
    }
}

impl Forces {
    pub(crate) fn clear(&mut self) {
        self.n = 0;
    }

    pub(crate) fn push(&mut self, f: PointForce) {
        self.buf[self.n] = f;
        self.n += 1;
    }

    pub(crate) fn as_slice(&self) -> &[PointForce] {
        &self.buf[..self.n]
    }

    /// These forces and one more.
    fn with(&self, f: PointForce) -> Forces {
        let mut out = *self;
        out.push(f);
        out
    }
}

/// Accelerations with the held contacts, and the held contact's force.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Held {
    qdd: Vector7,
    /// Force of the held contact (SSP: the swing toe; DSP: `(0, F_z)` at
    /// the rear heel) \[N\]; `None` without a held contact.
    force: Option<Vector2<f64>>,
}

/// A foot point whose contact with the floor is a guard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Guard {
    /// SSP: the swing heel (heel strike).
    SwingHeel,
    /// SSP: the swing toe (scuff).
    SwingToe,
    /// DSP: the front toe (touchdown: the front foot is flat).
    FrontToe,
    /// DSP: the rear heel (touchdown of a rear foot that should be lifting).
    RearHeel,
    /// The held contact's normal force (its release when it would pull).
    Release,
}

impl Guard {
    fn landmark(self) -> Landmark {
        match self {
            Guard::SwingHeel => Landmark::SwingHeel,
            Guard::SwingToe | Guard::FrontToe | Guard::Release => Landmark::SwingToe,
            Guard::RearHeel => Landmark::StanceHeel,
        }
    }
}

/// A plant state's kinematics (its trigonometry evaluated once).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Kinematics<'a> {
    Ssp(ChainState<'a, 6>),
    Dsp(ChainState<'a, 7>),
}

/// Heights of a state's foot points ([`Plant::heights`]), with the
/// kinematics they came from (shared with whatever else needs that state).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Heights<'a> {
    phase: Phase,
    z: [f64; 4],
    pub(crate) kin: Kinematics<'a>,
}

impl Heights<'_> {
    fn points(&self) -> &'static [(Landmark, &'static str)] {
        match self.phase {
            Phase::Ssp => &SSP_POINTS,
            Phase::Dsp => &DSP_POINTS,
        }
    }

    /// Height of a guard's point (`None` for `Release`, or a guard of the
    /// other phase) \[m\].
    pub(crate) fn of(&self, g: Guard) -> Option<f64> {
        let lm = match g {
            Guard::Release => return None,
            g => g.landmark(),
        };
        self.points().iter().position(|(l, _)| *l == lm).map(|i| self.z[i])
    }

    /// The deepest point below the floor: depth (0 if none) \[m\] and name.
    pub(crate) fn penetration(&self) -> (f64, &'static str) {
        self.points().iter().zip(&self.z).fold(
            (0.0, ""),
            |(d, name), ((_, n), z)| {
                if -z > d { (-z, n) } else { (d, name) }
            },
        )
    }
}

/// Every foot point of a phase with its name (for the penetration check).
const SSP_POINTS: [(Landmark, &str); 2] =
    [(Landmark::SwingHeel, "swing heel"), (Landmark::SwingToe, "swing toe")];
const DSP_POINTS: [(Landmark, &str); 4] = [
    (Landmark::StanceToe, "rear toe"),
    (Landmark::StanceHeel, "rear heel"),
    (Landmark::SwingHeel, "front heel"),
    (Landmark::SwingToe, "front toe"),
];

impl Plant {
    pub(crate) fn phase(&self) -> Phase {
        match self {
            Plant::Ssp { .. } => Phase::Ssp,
            Plant::Dsp { .. } => Phase::Dsp,
        }
    }

    /// The stance (SSP) or rear (DSP) leg.
    pub(crate) fn stance(&self) -> Side {
        match self {
            Plant::Ssp { stance, .. } => *stance,
            Plant::Dsp { rear, .. } => *rear,
        }
    }

    pub(crate) fn origin(&self) -> f64 {
        match self {
            Plant::Ssp { origin, .. } | Plant::Dsp { origin, .. } => *origin,
        }
    }

    pub(crate) fn finite(&self) -> bool {
        match self {
            Plant::Ssp { q, qd, .. } => q.iter().chain(qd.iter()).all(|x| x.is_finite()),
            Plant::Dsp { q, qd, .. } => q.iter().chain(qd.iter()).all(|x| x.is_finite()),
        }
    }

    pub(crate) fn coordinates(&self) -> Coordinates {
        match self {
            Plant::Ssp { q, qd, .. } => Coordinates::Ssp { q: (*q).into(), qd: (*qd).into() },
            Plant::Dsp { q, qd, .. } => Coordinates::Dsp { q: (*q).into(), qd: (*qd).into() },
        }
    }

    /// The six motor rates `[θ̇1..θ̇5, θ̇0]`.
    pub(crate) fn motor_rates(&self) -> [f64; 6] {
        match self {
            Plant::Ssp { qd, .. } => (*qd).into(),
            Plant::Dsp { qd, .. } => std::array::from_fn(|i| qd[i + 1]),
        }
    }

    /// Total mechanical energy of the real robot \[J\].
    #[cfg(test)]
    pub(crate) fn energy(&self, robot: &Robot) -> f64 {
        match self {
            Plant::Ssp { stance, q, qd, .. } => {
                let m = robot.ssp(*stance);
                m.kinetic_energy(q, qd) + m.potential_energy(q)
            }
            Plant::Dsp { rear, q, qd, .. } => {
                let m = robot.dsp(*rear);
                m.kinetic_energy(q, qd) + m.potential_energy(q)
            }
        }
    }

    /// The guards of this state.
    pub(crate) fn guards(&self) -> &'static [Guard] {
        match self {
            Plant::Ssp { toe: None, .. } => &[Guard::SwingHeel, Guard::SwingToe],
            Plant::Ssp { toe: Some(_), .. } => &[Guard::SwingHeel, Guard::Release],
            Plant::Dsp { rear_flat: false, .. } => &[Guard::FrontToe, Guard::RearHeel],
            Plant::Dsp { rear_flat: true, .. } => &[Guard::FrontToe, Guard::Release],
        }
    }

    /// Whether a contact is held besides the phase's own.
    pub(crate) fn holds(&self) -> bool {
        matches!(self, Plant::Ssp { toe: Some(_), .. } | Plant::Dsp { rear_flat: true, .. })
    }

    /// Lets the held contact go; a sticking toe whose normal force alone
    /// would still push (it would pull, or left its friction cone) slides
    /// instead (`true`).
    pub(crate) fn release(&mut self, robot: &Robot, u: &Vector6<f64>, ext: &Forces, baumgarte: f64) -> bool {
        match self {
            Plant::Ssp { toe: Some(h), .. } if !h.slide => {
                h.slide = true;
                if self.held(robot, u, ext, baumgarte).force.is_some_and(|f| f.y > 0.0) {
                    return true;
                }
                if let Plant::Ssp { toe, .. } = self {
                    *toe = None;
                }
                false
            }
            Plant::Ssp { toe, .. } => {
                *toe = None;
                false
            }
            Plant::Dsp { rear_flat, .. } => {
                *rear_flat = false;
                false
            }
        }
    }

    /// Height of a landmark above the floor \[m\].
    fn height(&self, robot: &Robot, lm: Landmark) -> f64 {
        match self {
            Plant::Ssp { stance, origin, q, .. } => robot.ssp(*stance).landmark(lm, q, *origin).y,
            Plant::Dsp { rear, origin, q, .. } => robot.dsp(*rear).landmark(lm, q, *origin).y,
        }
    }

    /// The kinematics of this state.
    pub(crate) fn kinematics<'a>(&self, robot: &'a Robot) -> Kinematics<'a> {
        match self {
            Plant::Ssp { stance, q, qd, .. } => Kinematics::Ssp(robot.ssp(*stance).at(q, qd)),
            Plant::Dsp { rear, q, qd, .. } => Kinematics::Dsp(robot.dsp(*rear).at(q, qd)),
        }
    }

    /// The real robot's pendulum at this state, for its stop at the walk's
    /// end (`events.end_capture`, docs/simulation.md): the capture point
    /// `x + ẋ/ω` of its CoM, and the interval from which a centre of
    /// pressure anywhere in the support holds it under the external forces
    /// `ext` held for ever. The support: the double support's pivots (the
    /// rear toe and the front heel; in a single support the flat stance
    /// foot) for `settle` seconds, then both feet flat (in a single
    /// support the stance foot), as `biped_gait::GaitPlan::support_spans`
    /// ends a plan.
    pub(crate) fn end_capture(&self, robot: &Robot, ext: &Forces, settle: f64) -> crate::EndCapture {
        const STANCE: [Landmark; 2] = [Landmark::StanceHeel, Landmark::StanceToe];
        const PIVOTS: [Landmark; 2] = [Landmark::StanceToe, Landmark::SwingHeel];
        const FEET: [Landmark; 4] =
            [Landmark::StanceHeel, Landmark::StanceToe, Landmark::SwingHeel, Landmark::SwingToe];
        let pendulum = Pendulum { origin: self.origin(), ext, robot, settle };
        match self {
            Plant::Ssp { stance, q, qd, .. } => {
                pendulum.capture(&robot.ssp(*stance).at(q, qd), qd, &STANCE, &STANCE)
            }
            Plant::Dsp { rear, q, qd, .. } => {
                pendulum.capture(&robot.dsp(*rear).at(q, qd), qd, &PIVOTS, &FEET)
            }
        }
    }

    /// Heights of the phase's foot points (SSP: swing heel, swing toe; DSP:
    /// rear toe, rear heel, front heel, front toe) from one kinematics.
    pub(crate) fn heights<'a>(&self, robot: &'a Robot) -> Heights<'a> {
        self.heights_at(self.kinematics(robot))
    }

    /// [`Plant::heights`] from this state's kinematics `kin`.
    pub(crate) fn heights_at<'a>(&self, kin: Kinematics<'a>) -> Heights<'a> {
        let mut h = [f64::INFINITY; 4];
        let origin = self.origin();
        match &kin {
            Kinematics::Ssp(st) => {
                for (i, (lm, _)) in SSP_POINTS.iter().enumerate() {
                    h[i] = st.landmark(*lm, origin).y;
                }
            }
            Kinematics::Dsp(st) => {
                for (i, (lm, _)) in DSP_POINTS.iter().enumerate() {
                    h[i] = st.landmark(*lm, origin).y;
                }
            }
        }
        Heights { phase: self.phase(), z: h, kin }
    }

    /// The guard function: the point's height \[m\], or for `Release` the
    /// held contact's margin under `u` \[N\]: its normal force, and for a
    /// sticking toe also `μ F_n − |F_t|` (the friction cone), whichever is
    /// smaller.
    pub(crate) fn guard(
        &self,
        robot: &Robot,
        g: Guard,
        u: &Vector6<f64>,
        ext: &Forces,
        baumgarte: f64,
        mu: f64,
    ) -> f64 {
        match g {
            Guard::Release => self.release_margin(&self.held(robot, u, ext, baumgarte), mu),
            _ => self.height(robot, g.landmark()),
        }
    }

    /// The `Release` guard from the held contact's accelerations and force
    /// `held` at this state ([`Plant::held_at`]).
    pub(crate) fn release_margin(&self, held: &Held, mu: f64) -> f64 {
        let sticks = matches!(self, Plant::Ssp { toe: Some(Hold { slide: false, .. }), .. });
        match held.force {
            Some(f) if sticks => f.y.min(mu * f.y - f.x.abs()),
            Some(f) => f.y,
            None => f64::INFINITY,
        }
    }

    /// Accelerations with the held contact: the dynamics are affine in an
    /// external force at a fixed state, so the force that keeps the held
    /// point on the floor (Baumgarte-stabilised like the DSP heel) comes
    /// from the responses to unit forces there.
    fn held(&self, robot: &Robot, u: &Vector6<f64>, ext: &Forces, baumgarte: f64) -> Held {
        self.held_at(&self.kinematics(robot), u, ext, baumgarte)
    }

    /// [`Plant::held`] from this state's kinematics `kin`.
    pub(crate) fn held_at(
        &self,
        kin: &Kinematics<'_>,
        u: &Vector6<f64>,
        ext: &Forces,
        baumgarte: f64,
    ) -> Held {
        let (a, b) = (baumgarte, baumgarte);
        match (self, kin) {
            (Plant::Ssp { origin, qd, toe, .. }, Kinematics::Ssp(st)) => {
                let a0 = st.forward_dynamics(u, ext.as_slice());
                let pad = |v: Vector6<f64>| Vector7::from_fn(|i, _| if i < 6 { v[i] } else { 0.0 });
                let Some(hold) = toe else { return Held { qdd: pad(a0), force: None } };
                let j = st.landmark_jacobian(Landmark::SwingToe);
                // M⁻¹Jᵀ column by column: the response to a generalized force Jᵀe
                let dz = st.forward_dynamics(&(u + j.row(1).transpose()), ext.as_slice()) - a0;
                let p = st.landmark(Landmark::SwingToe, *origin);
                let target =
                    -st.landmark_jdot_qdot(Landmark::SwingToe) - j * qd * (2.0 * a) - (p - hold.at) * (b * b);
                if hold.slide {
                    // the normal row only: the toe slides freely along the floor
                    let f = (target.y - (j * a0).y) / (j * dz).y;
                    return Held { qdd: pad(a0 + dz * f), force: Some(Vector2::new(0.0, f)) };
                }
                let dx = st.forward_dynamics(&(u + j.row(0).transpose()), ext.as_slice()) - a0;
                let s = nalgebra::Matrix2::from_columns(&[j * dx, j * dz]);
                let Some(inv) = s.try_inverse() else {
                    return Held { qdd: Vector7::repeat(f64::NAN), force: Some(Vector2::repeat(f64::NAN)) };
                };
                let f = inv * (target - j * a0);
                Held { qdd: pad(a0 + dx * f.x + dz * f.y), force: Some(f) }
            }
            (Plant::Dsp { origin, heel, qd, rear_flat, .. }, Kinematics::Dsp(st)) => {
                let stab = Baumgarte { heel: *heel, a, b };
                let a0 = st.constrained_dynamics(u, ext.as_slice(), Some(&stab), *origin).qdd;
                if !rear_flat {
                    return Held { qdd: a0, force: None };
                }
                let unit = PointForce { at: Landmark::StanceHeel, force: Vector2::new(0.0, 1.0) };
                let d = st.constrained_dynamics(u, ext.with(unit).as_slice(), Some(&stab), *origin).qdd - a0;
                let j = st.landmark_jacobian(Landmark::StanceHeel).row(1).into_owned();
                let z = st.landmark(Landmark::StanceHeel, *origin).y;
                let target =
                    -st.landmark_jdot_qdot(Landmark::StanceHeel).y - (j * qd)[0] * (2.0 * a) - z * (b * b);
                let f = (target - (j * a0)[0]) / (j * d)[0];
                Held { qdd: a0 + d * f, force: Some(Vector2::new(0.0, f)) }
            }
            _ => unreachable!("kinematics of the other phase"),
        }
    }

    /// The plastic impact of a foot point reaching the floor (`guard` is
    /// `SwingToe` in the SSP or `RearHeel` in the DSP): the point's
    /// velocity (the DSP's front heel with it) goes to zero and it is held.
    /// Returns the energy lost, `None` if singular.
    pub(crate) fn touch_down(&mut self, robot: &Robot) -> Option<f64> {
        match self {
            Plant::Ssp { stance, origin, q, qd, toe } => {
                let m = robot.ssp(*stance);
                let j = m.landmark_jacobian(Landmark::SwingToe, q);
                let jd = nalgebra::DMatrix::from_fn(2, 6, |r, c| j[(r, c)]);
                let (plus, _) = biped_model::plastic_impact(&m.mass_matrix(q), &jd, qd)?;
                let lost = m.kinetic_energy(q, qd) - m.kinetic_energy(q, &plus);
                *toe = Some(Hold { at: m.landmark(Landmark::SwingToe, q, *origin), slide: false });
                *qd = plus;
                Some(lost.max(0.0))
            }
            Plant::Dsp { rear, q, qd, rear_flat, .. } => {
                let m = robot.dsp(*rear);
                let a = m.constraint_jacobian(q);
                let jh = m.landmark_jacobian(Landmark::StanceHeel, q);
                let jd = nalgebra::DMatrix::from_fn(3, 7, |r, c| if r < 2 { a[(r, c)] } else { jh[(1, c)] });
                let (plus, _) = biped_model::plastic_impact(&m.mass_matrix(q), &jd, qd)?;
                let lost = m.kinetic_energy(q, qd) - m.kinetic_energy(q, &plus);
                *qd = plus;
                *rear_flat = true;
                Some(lost.max(0.0))
            }
        }
    }

    /// The deepest foot point below the floor: depth (0 if none) \[m\] and name.
    pub(crate) fn penetration(&self, robot: &Robot) -> (f64, &'static str) {
        self.heights(robot).penetration()
    }

    /// How far a sliding held toe is from where it was held \[m\] (`None`
    /// unless a toe slides).
    pub(crate) fn toe_slide(&self, robot: &Robot) -> Option<f64> {
        match self {
            Plant::Ssp { stance, origin, q, toe: Some(Hold { at, slide: true }), .. } => {
                Some((robot.ssp(*stance).landmark(Landmark::SwingToe, q, *origin) - at).norm())
            }
            _ => None,
        }
    }

    /// Distance of the DSP front heel from where it struck \[m\] (0 in the SSP).
    #[cfg(test)]
    pub(crate) fn heel_drift(&self, robot: &Robot) -> f64 {
        self.heel_drift_at(&self.kinematics(robot))
    }

    /// [`Plant::heel_drift`] from this state's kinematics `kin`.
    pub(crate) fn heel_drift_at(&self, kin: &Kinematics<'_>) -> f64 {
        match (self, kin) {
            (Plant::Dsp { origin, heel, .. }, Kinematics::Dsp(st)) => {
                (st.landmark(Landmark::SwingHeel, *origin) - heel).norm()
            }
            _ => 0.0,
        }
    }

    /// Integrates over `h` with the motor torques `u` held and the external
    /// forces `ext`; `first` is the acceleration at the start if known.
    /// `false` if the adaptive integrator failed.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn propagate(
        &mut self,
        robot: &Robot,
        u: &Vector6<f64>,
        ext: &Forces,
        baumgarte: f64,
        h: f64,
        first: Option<Vector7>,
        dopri: Option<&mut Dopri>,
    ) -> bool {
        let this = *self;
        match self {
            Plant::Ssp { stance, q, qd, toe: None, .. } => {
                let m = robot.ssp(*stance);
                let first = first.map(|a| a.fixed_rows::<6>(0).into_owned());
                let f = |q: &Vector6<f64>, v: &Vector6<f64>| m.forward_dynamics(q, v, u, ext.as_slice());
                step(dopri, q, qd, h, first, f)
            }
            Plant::Ssp { q, qd, .. } => {
                let first = first.map(|a| a.fixed_rows::<6>(0).into_owned());
                let f = |q: &Vector6<f64>, v: &Vector6<f64>| {
                    let mut x = this;
                    if let Plant::Ssp { q: xq, qd: xv, .. } = &mut x {
                        (*xq, *xv) = (*q, *v);
                    }
                    x.held(robot, u, ext, baumgarte).qdd.fixed_rows::<6>(0).into_owned()
                };
                step(dopri, q, qd, h, first, f)
            }
            Plant::Dsp { rear, origin, heel, q, qd, rear_flat: false } => {
                let m = robot.dsp(*rear);
                let b = Baumgarte { heel: *heel, a: baumgarte, b: baumgarte };
                let o = *origin;
                let f = |q: &Vector7, v: &Vector7| {
                    m.constrained_dynamics(q, v, u, ext.as_slice(), Some(&b), o).qdd
                };
                step(dopri, q, qd, h, first, f)
            }
            Plant::Dsp { q, qd, .. } => {
                let f = |q: &Vector7, v: &Vector7| {
                    let mut x = this;
                    if let Plant::Dsp { q: xq, qd: xv, .. } = &mut x {
                        (*xq, *xv) = (*q, *v);
                    }
                    x.held(robot, u, ext, baumgarte).qdd
                };
                step(dopri, q, qd, h, first, f)
            }
        }
    }

    /// The ground reactions under the torque `u` at this state, and the
    /// acceleration (SSP padded to 7 entries; the first integration stage).
    #[cfg(test)]
    pub(crate) fn contact(
        &self,
        robot: &Robot,
        u: &Vector6<f64>,
        ext: &Forces,
        baumgarte: f64,
    ) -> Result<(ContactState, Vector7), FallReason> {
        self.contact_at(&self.kinematics(robot), u, ext, baumgarte, None)
    }

    /// [`Plant::contact`] from this state's kinematics `kin`; `held`: the
    /// held contact's accelerations and force if already computed
    /// ([`Plant::held_at`] with the same torque and forces).
    pub(crate) fn contact_at(
        &self,
        kin: &Kinematics<'_>,
        u: &Vector6<f64>,
        ext: &Forces,
        baumgarte: f64,
        held: Option<Held>,
    ) -> Result<(ContactState, Vector7), FallReason> {
        let ratio = |f: Vector2<f64>| (f.x / f.y).abs();
        match (self, kin) {
            (Plant::Ssp { origin, toe, .. }, Kinematics::Ssp(st)) => {
                let m = st.chain();
                let (qdd, held) = match toe {
                    None => (st.forward_dynamics(u, ext.as_slice()), None),
                    Some(_) => {
                        let h = held.unwrap_or_else(|| self.held_at(kin, u, ext, baumgarte));
                        (h.qdd.fixed_rows::<6>(0).into_owned(), h.force)
                    }
                };
                let sp = m.support_polygon(*origin);
                let ((r, zmp), toe_x) = match (held, toe) {
                    (Some(f), Some(h)) => {
                        let with = ext.with(PointForce { at: Landmark::SwingToe, force: f });
                        (st.ground_reaction_and_zmp(&qdd, with.as_slice(), *origin), Some((h.at.x, f)))
                    }
                    _ => (st.ground_reaction_and_zmp(&qdd, ext.as_slice(), *origin), None),
                };
                if !(r.force.y.is_finite() && r.cop.is_finite()) {
                    return Err(FallReason::Diverged);
                }
                let sole_margin = sp.margin(r.cop);
                let mut state = ContactState {
                    zmp,
                    cop: r.cop,
                    support: [sp.lo, sp.hi],
                    rear: r.force.into(),
                    front: [0.0; 2],
                    rear_heel: 0.0,
                    normal_min: r.force.y,
                    friction: ratio(r.force),
                    sole_margin,
                };
                if let Some((x, f)) = toe_x {
                    // the held swing toe: a second contact (its friction is not checked)
                    let n = r.force.y + f.y;
                    state.cop = (r.cop * r.force.y + x * f.y) / n;
                    state.support = [sp.lo.min(x), sp.hi.max(x)];
                    state.front = f.into();
                    state.normal_min = r.force.y.min(f.y);
                }
                Ok((state, Vector7::from_fn(|i, _| if i < 6 { qdd[i] } else { 0.0 })))
            }
            (Plant::Dsp { origin, heel, rear_flat, .. }, Kinematics::Dsp(st)) => {
                let b = Baumgarte { heel: *heel, a: baumgarte, b: baumgarte };
                let (r, qdd, rear_heel) = if *rear_flat {
                    let h = held.unwrap_or_else(|| self.held_at(kin, u, ext, baumgarte));
                    let f = h.force.unwrap_or_default();
                    let with = ext.with(PointForce { at: Landmark::StanceHeel, force: f });
                    let acc = st.constrained_dynamics(u, with.as_slice(), Some(&b), *origin);
                    (st.ground_reactions(&acc, with.as_slice(), *origin), acc.qdd, Some(f.y))
                } else {
                    let acc = st.constrained_dynamics(u, ext.as_slice(), Some(&b), *origin);
                    (st.ground_reactions(&acc, ext.as_slice(), *origin), acc.qdd, None)
                };
                let sp = st.support_polygon(*origin, 1e-6);
                if !(r.toe.y.is_finite() && r.heel.y.is_finite()) {
                    return Err(FallReason::Diverged);
                }
                let mut state = ContactState {
                    zmp: st.zmp(&qdd, *origin),
                    cop: r.cop,
                    support: [sp.lo, sp.hi],
                    rear: r.toe.into(),
                    front: r.heel.into(),
                    rear_heel: 0.0,
                    normal_min: r.toe.y.min(r.heel.y),
                    friction: ratio(r.toe).max(ratio(r.heel)),
                    sole_margin: f64::INFINITY,
                };
                if let Some(fz) = rear_heel {
                    // the rear heel on the floor too: a third contact, held
                    // along the normal; the flat rear foot's friction is the
                    // whole foot's (its tangential force over toe and heel)
                    let x = st.landmark(Landmark::StanceHeel, *origin).x;
                    let n = r.toe.y + r.heel.y;
                    state.cop = (r.cop * n + x * fz) / (n + fz);
                    state.normal_min = state.normal_min.min(fz);
                    state.rear_heel = fz;
                    state.friction = (r.toe.x / (r.toe.y + fz)).abs().max(ratio(r.heel));
                }
                Ok((state, qdd))
            }
            _ => unreachable!("kinematics of the other phase"),
        }
    }
}

/// Contacts are checked, not assumed: a negative normal force is a
/// lift-off, a single-support centre of pressure outside the sole a tip,
/// a tangential force beyond `μ` times the normal force a slip.
pub(crate) fn check_contact(phase: Phase, c: &ContactState, mu: f64) -> Result<(), FallReason> {
    let contacts: &[(&'static str, [f64; 2])] = match phase {
        Phase::Ssp => &[("stance foot", c.rear)],
        Phase::Dsp => &[("rear toe", c.rear), ("front heel", c.front)],
    };
    for (name, f) in contacts {
        if !(f[1] > 0.0) {
            return Err(FallReason::LiftOff { contact: name, normal_force: f[1] });
        }
    }
    if phase == Phase::Ssp && !(c.sole_margin >= 0.0) {
        return Err(FallReason::Tipping { cop: c.cop, support: c.support });
    }
    for (i, (name, f)) in contacts.iter().enumerate() {
        // (a flat rear foot in the DSP: its normal force is toe and heel's)
        let normal = if i == 0 && phase == Phase::Dsp { f[1] + c.rear_heel } else { f[1] };
        let ratio = (f[0] / normal).abs();
        if !(ratio <= mu) {
            return Err(FallReason::Slip { contact: name, ratio, mu });
        }
    }
    Ok(())
}

/// The real robot's pendulum at the walk's end ([`Plant::end_capture`]).
struct Pendulum<'a> {
    origin: f64,
    ext: &'a Forces,
    robot: &'a Robot,
    settle: f64,
}

impl Pendulum<'_> {
    /// The capture point of the chain state `st` (rates `qd`) and its
    /// viable interval: the points `now` on the floor for `settle`, then
    /// the points `flat` held for ever.
    fn capture<const N: usize>(
        &self,
        st: &ChainState<'_, N>,
        qd: &nalgebra::SVector<f64, N>,
        now: &[Landmark],
        flat: &[Landmark],
    ) -> crate::EndCapture {
        let (g, m) = (self.robot.params().gravity, self.robot.params().total_mass());
        let com = st.com(self.origin);
        let vel = st.com_jacobian() * qd;
        let omega = (g / com.y).sqrt();
        let at = |lm: Landmark| st.landmark(lm, self.origin);
        let shift = self.ext.as_slice().iter().map(|f| f.force.x * at(f.at).y).sum::<f64>() / (m * g);
        let hull = |points: &[Landmark]| {
            points.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &lm| {
                let x = at(lm).x;
                [lo.min(x), hi.max(x)]
            })
        };
        let (now, flat) = (hull(now), hull(flat));
        let spans = [
            SupportSpan { start: 0.0, end: self.settle, lo: now[0], hi: now[1] },
            SupportSpan { start: self.settle, end: self.settle, lo: flat[0], hi: flat[1] },
        ];
        let viable = viable_dcm(&spans, omega, shift, 0.0);
        crate::EndCapture { capture_point: com.x + vel.x / omega, viable, shift, omega }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> Robot {
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap()
    }

    /// A flat rear foot in the double support slips when its tangential
    /// force exceeds μ times the whole foot's normal force (toe and heel),
    /// not the toe's alone; its toe still lifts off on its own.
    #[test]
    fn a_flat_rear_foot_slips_as_one_foot() {
        let state = |rear: [f64; 2], rear_heel: f64| ContactState {
            zmp: 0.0,
            cop: 0.0,
            support: [-0.1, 0.1],
            rear,
            front: [0.0, 50.0],
            rear_heel,
            normal_min: rear[1].min(rear_heel),
            friction: 0.0,
            sole_margin: f64::INFINITY,
        };
        // 20 N along the floor on 10 N at the toe and 40 N at the heel: 0.4 ≤ 0.6
        assert_eq!(check_contact(Phase::Dsp, &state([20.0, 10.0], 40.0), 0.6), Ok(()));
        // the same on the toe alone slips, and so does more than the foot holds
        for (rear, heel) in [([20.0, 10.0], 0.0), ([31.0, 10.0], 40.0)] {
            let e = check_contact(Phase::Dsp, &state(rear, heel), 0.6).unwrap_err();
            assert!(matches!(e, FallReason::Slip { contact: "rear toe", .. }), "{e:?}");
        }
        // a pulling toe is a lift-off whatever the heel carries
        let e = check_contact(Phase::Dsp, &state([0.0, -1.0], 60.0), 0.6).unwrap_err();
        assert!(matches!(e, FallReason::LiftOff { contact: "rear toe", .. }), "{e:?}");
    }

    /// A plastic touchdown stops the point (both components in the SSP, the
    /// whole rear foot in the DSP), never adds kinetic energy, and the held
    /// contact keeps the point on the floor under the dynamics.
    #[test]
    fn touchdowns_stop_the_point_and_lose_energy() {
        let robot = robot();
        let m = robot.ssp(Side::Left);
        // a pose with the swing toe at the floor (found by the stance angle)
        let mut q = Vector6::new(1.75, -0.2, 3.3, -0.3, 1.9, 0.1);
        for _ in 0..60 {
            let z = m.landmark(Landmark::SwingToe, &q, 0.0).y;
            let dz = m.landmark_jacobian(Landmark::SwingToe, &q)[(1, 0)];
            q[0] -= z / dz;
        }
        assert!(m.landmark(Landmark::SwingToe, &q, 0.0).y.abs() < 1e-12);
        let qd = Vector6::new(0.4, -0.3, 0.8, -1.2, 0.5, 0.2);
        let mut p = Plant::Ssp { stance: Side::Left, origin: 0.0, q, qd, toe: None };
        let e0 = m.kinetic_energy(&q, &qd);
        let lost = p.touch_down(&robot).unwrap();
        let Plant::Ssp { qd: plus, toe: Some(hold), .. } = p else { panic!("not held") };
        let v = m.landmark_jacobian(Landmark::SwingToe, &q) * plus;
        assert!(v.norm() < 1e-12, "toe velocity after the impact {v}");
        assert!(lost >= 0.0 && (e0 - m.kinetic_energy(&q, &plus) - lost).abs() < 1e-12);
        assert!(hold.at.y.abs() < 1e-12);
        // held, the toe stays put while the robot moves (1 ms of RK4 steps)
        let u = Vector6::zeros();
        for _ in 0..100 {
            assert!(p.propagate(&robot, &u, &Forces::default(), 20.0, 1e-5, None, None));
        }
        let Plant::Ssp { q: q1, .. } = p else { unreachable!() };
        let drift = (m.landmark(Landmark::SwingToe, &q1, 0.0) - hold.at).norm();
        assert!(drift < 1e-9, "held toe drifted {drift:e} m");
    }
}
