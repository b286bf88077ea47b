//! How a run ends.

use serde::Serialize;

/// Why a run ended early.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum FallReason {
    /// The state stopped being finite.
    Diverged,
    /// A contact's normal force went negative: the foot lifts off.
    LiftOff {
        /// Which contact: `"stance foot"`, `"rear toe"` or `"front heel"`.
        contact: &'static str,
        /// The normal force \[N\].
        normal_force: f64,
    },
    /// The centre of pressure left the support polygon: the foot tips.
    Tipping {
        /// Centre of pressure \[m\].
        cop: f64,
        /// Support polygon `[lo, hi]` \[m\].
        support: [f64; 2],
    },
    /// A contact needs more friction than the floor has: the foot slips.
    Slip {
        /// Which contact.
        contact: &'static str,
        /// The friction it needs, `|F_t| / F_n`.
        ratio: f64,
        /// The floor's coefficient `μ`.
        mu: f64,
    },
    /// A foot point that should stay clear touched the floor: the swing toe
    /// during the single support (the robot trips), or the rear heel during
    /// the double support (the model has no phase for either contact).
    Scuff {
        /// `"swing toe"` or `"rear heel"`.
        point: &'static str,
    },
    /// A foot point went below the floor beyond the tolerance without a
    /// guard firing, e.g. a rear toe that the robot keeps pressed on the
    /// floor after the front foot has landed, or a rear heel pressed down
    /// at the start of a double support (the model has no phase for either).
    Penetration {
        /// Which point: `"swing toe"`, `"swing heel"`, `"rear heel"`, `"front toe"`, ….
        point: &'static str,
        /// How deep \[m\].
        depth: f64,
    },
    /// The plan's phase ended and the expected contact did not come within
    /// the wait allowed (`events.max_wait`).
    MissedContact {
        /// What was expected: `"heel strike"` or `"toe touchdown"`.
        expected: &'static str,
        /// How long the reference waited \[s\].
        waited: f64,
    },
    /// A joint's tracking error exceeded the runaway limit.
    Runaway {
        /// Coordinate name (`theta1`, …, `phi1`).
        coordinate: &'static str,
        /// Its error \[rad\].
        error: f64,
    },
    /// A commanded torque beyond `max_torque`: a numerical blow-up.
    Torque {
        /// Motor name (`tau1`, …).
        motor: &'static str,
        /// The torque [N·m].
        torque: f64,
    },
    /// The reduced model or the torque split was singular.
    Singular,
    /// The adaptive integrator needed more steps than allowed in a period.
    StepFailure,
    /// The plan could not be evaluated or disagrees with the plant's phase.
    Plan,
    /// The robot's support is the plan's phase on the other leg: its
    /// contacts are a whole phase ahead of the plan's (or behind them), for
    /// instance a swing heel and then its toe landing within a few
    /// milliseconds while the plan's swing is still in the air. No reference
    /// maps onto the robot's support (docs/simulation.md, "Reference
    /// policy").
    PhaseGap {
        /// The robot's phase.
        robot: biped_core::Phase,
        /// The plan's phase at that instant, on the other leg.
        plan: biped_core::Phase,
    },
    /// At the walk's end the pendulum could not stop on the feet
    /// (`events.end_capture`): the measured capture point is outside the
    /// interval from which the centre of pressure, anywhere in the
    /// support, can hold it under the forces acting then.
    CannotStop {
        /// The measured capture point `x + ẋ/ω` \[m\].
        capture_point: f64,
        /// The viable interval `[L, U]` \[m\].
        viable: [f64; 2],
    },
}

impl FallReason {
    /// A few words for tables: `"rear toe lifts"`, `"tips"`, `"slips"`, ….
    #[must_use]
    pub fn short(&self) -> String {
        match self {
            FallReason::Diverged => "diverged".into(),
            FallReason::LiftOff { contact, .. } => format!("{contact} lifts"),
            FallReason::Tipping { .. } => "tips".into(),
            FallReason::Slip { contact, .. } => format!("{contact} slips"),
            FallReason::Scuff { point } => format!("{point} scuffs"),
            FallReason::Penetration { point, .. } => format!("{point} below floor"),
            FallReason::MissedContact { expected, .. } => format!("no {expected}"),
            FallReason::Runaway { .. } => "runaway".into(),
            FallReason::Torque { .. } => "torque blow-up".into(),
            FallReason::Singular => "singular".into(),
            FallReason::StepFailure => "step failure".into(),
            FallReason::Plan => "plan".into(),
            FallReason::PhaseGap { .. } => "a phase off the plan".into(),
            FallReason::CannotStop { .. } => "cannot stop".into(),
        }
    }
}

impl std::fmt::Display for FallReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallReason::Diverged => write!(f, "diverged (non-finite state)"),
            FallReason::LiftOff { contact, normal_force } => {
                write!(f, "lift-off of the {contact} (normal force {normal_force:.2} N)")
            }
            FallReason::Tipping { cop, support } => write!(
                f,
                "tipping (centre of pressure {cop:.4} m outside [{:.4}, {:.4}] m)",
                support[0], support[1]
            ),
            FallReason::Slip { contact, ratio, mu } => {
                write!(f, "slip of the {contact} (needs friction {ratio:.3}, the floor has {mu})")
            }
            FallReason::Scuff { point } => write!(f, "the {point} touched the floor (scuff)"),
            FallReason::Penetration { point, depth } => {
                write!(f, "the {point} is {depth:.3e} m below the floor (no contact phase models it)")
            }
            FallReason::MissedContact { expected, waited } => {
                write!(f, "missed contact: no {expected} {waited:.3} s after the plan's instant")
            }
            FallReason::Runaway { coordinate, error } => {
                write!(f, "runaway of {coordinate} (error {error:.3} rad)")
            }
            FallReason::Torque { motor, torque } => {
                write!(f, "torque blow-up: {motor} = {torque:.3e} N m commanded")
            }
            FallReason::Singular => write!(f, "singular reduced model or torque split"),
            FallReason::StepFailure => write!(f, "adaptive integrator exceeded its step budget"),
            FallReason::Plan => write!(f, "plan could not be evaluated"),
            FallReason::PhaseGap { robot, plan } => {
                let words = |p: &biped_core::Phase| match p {
                    biped_core::Phase::Ssp => "single support",
                    biped_core::Phase::Dsp => "double support",
                };
                write!(
                    f,
                    "a phase off the plan (the robot's {} on the other leg than the plan's {}: no reference maps \
                     onto its support)",
                    words(robot),
                    words(plan)
                )
            }
            FallReason::CannotStop { capture_point, viable } => write!(
                f,
                "cannot stop at the walk's end (capture point {capture_point:.4} m outside the viable \
                 [{:.4}, {:.4}] m)",
                viable[0], viable[1]
            ),
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// The whole plan was walked.
    Completed,
    /// It ended early at `t`.
    Fell {
        /// When \[s\].
        t: f64,
        /// Why.
        reason: FallReason,
    },
}

impl Outcome {
    /// Whether the whole plan was walked.
    #[must_use]
    pub fn walked(&self) -> bool {
        matches!(self, Outcome::Completed)
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::Completed => write!(f, "completed"),
            Outcome::Fell { t, reason } => write!(f, "fell at {t:.3} s: {reason}"),
        }
    }
}

/// A failure at `t` (internal: becomes [`Outcome::Fell`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fall {
    pub(crate) t: f64,
    pub(crate) reason: FallReason,
}

impl Fall {
    pub(crate) fn at(t: f64, reason: FallReason) -> Self {
        Fall { t, reason }
    }
}

impl From<Fall> for Outcome {
    fn from(f: Fall) -> Self {
        Outcome::Fell { t: f.t, reason: f.reason }
    }
}
