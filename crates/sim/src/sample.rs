//! What the loop reports: one [`Sample`] per control period, with signals
//! typed by phase so that every value keeps its meaning (coordinate and
//! motor names from [`biped_model::Coordinate`] and [`biped_model::Motor`]).

use biped_core::{Phase, Side};
use biped_model::{Coordinate, Motor, controlled, coordinates};
use serde::Serialize;

/// The real robot's coordinates and rates at a sample, by phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coordinates {
    /// SSP `[θ1..θ5, θ0]` \[rad\], [rad/s].
    Ssp {
        /// Positions.
        q: [f64; 6],
        /// Rates.
        qd: [f64; 6],
    },
    /// DSP `[φ1, θ1..θ5, θ0]` \[rad\], [rad/s].
    Dsp {
        /// Positions.
        q: [f64; 7],
        /// Rates.
        qd: [f64; 7],
    },
}

impl Coordinates {
    /// The phase.
    #[must_use]
    pub fn phase(&self) -> Phase {
        match self {
            Coordinates::Ssp { .. } => Phase::Ssp,
            Coordinates::Dsp { .. } => Phase::Dsp,
        }
    }

    /// Positions in vector order ([`biped_model::coordinates`] names them).
    #[must_use]
    pub fn q(&self) -> &[f64] {
        match self {
            Coordinates::Ssp { q, .. } => q,
            Coordinates::Dsp { q, .. } => q,
        }
    }

    /// Rates in vector order.
    #[must_use]
    pub fn qd(&self) -> &[f64] {
        match self {
            Coordinates::Ssp { qd, .. } => qd,
            Coordinates::Dsp { qd, .. } => qd,
        }
    }

    /// Position and rate of coordinate `c` (`None`: not a coordinate of
    /// this phase, i.e. `φ1` in the SSP).
    #[must_use]
    pub fn get(&self, c: Coordinate) -> Option<(f64, f64)> {
        let i = coordinates(self.phase()).iter().position(|x| *x == c)?;
        Some((self.q()[i], self.qd()[i]))
    }
}

/// What a controller of `N` coordinates saw and computed, each `[f64; N]`
/// in its vector order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signals<const N: usize> {
    /// Desired coordinates (the plan, or the re-timed plan) \[rad\].
    pub desired: [f64; N],
    /// Tracking error, true state minus desired \[rad\].
    pub error: [f64; N],
    /// Sliding variable (0 for computed torque) [rad/s].
    pub s: [f64; N],
    /// `η` the controller used (the fuzzy-regulated value for the fuzzy
    /// sliding mode) [N·m].
    pub eta: [f64; N],
    /// Switching gain `K` [N·m].
    pub gain: [f64; N],
}

/// The controller's signals by phase: SSP in `[θ1..θ5, θ0]`, DSP in the
/// independent coordinates `β = [φ1, θ1, θ2, θ3, θ0]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlSignals {
    /// Single support.
    Ssp(Signals<6>),
    /// Double support.
    Dsp(Signals<5>),
}

/// Which controller signal ([`ControlSignals::get`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// Desired coordinate.
    Desired,
    /// Tracking error.
    Error,
    /// Sliding variable.
    Sliding,
    /// `η`.
    Eta,
    /// Switching gain.
    Gain,
}

impl ControlSignals {
    /// The phase.
    #[must_use]
    pub fn phase(&self) -> Phase {
        match self {
            ControlSignals::Ssp(_) => Phase::Ssp,
            ControlSignals::Dsp(_) => Phase::Dsp,
        }
    }

    /// The controlled coordinates, in vector order.
    #[must_use]
    pub fn coordinates(&self) -> &'static [Coordinate] {
        controlled(self.phase())
    }

    /// One signal over the controlled coordinates.
    #[must_use]
    pub fn signal(&self, which: Signal) -> &[f64] {
        macro_rules! pick {
            ($s:expr) => {
                match which {
                    Signal::Desired => &$s.desired[..],
                    Signal::Error => &$s.error[..],
                    Signal::Sliding => &$s.s[..],
                    Signal::Eta => &$s.eta[..],
                    Signal::Gain => &$s.gain[..],
                }
            };
        }
        match self {
            ControlSignals::Ssp(s) => pick!(s),
            ControlSignals::Dsp(s) => pick!(s),
        }
    }

    /// Tracking errors over the controlled coordinates \[rad\].
    #[must_use]
    pub fn error(&self) -> &[f64] {
        self.signal(Signal::Error)
    }

    /// Sliding variables over the controlled coordinates [rad/s].
    #[must_use]
    pub fn sliding(&self) -> &[f64] {
        self.signal(Signal::Sliding)
    }

    /// `which` of coordinate `c` (`None`: `c` is not controlled in this
    /// phase: `φ1` in the SSP, `θ4` and `θ5` in the DSP).
    #[must_use]
    pub fn get(&self, which: Signal, c: Coordinate) -> Option<f64> {
        let i = self.coordinates().iter().position(|x| *x == c)?;
        Some(self.signal(which)[i])
    }
}

/// The real robot's ground contact at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// ZMP by the model formula from the simulated accelerations \[m\]
    /// (ignores external forces).
    pub zmp: f64,
    /// Centre of pressure of the ground reactions \[m\].
    pub cop: f64,
    /// Support polygon `[lo, hi]` \[m\].
    pub support: [f64; 2],
    /// Ground forces `[F_x, F_z]` on the stance foot (SSP) or the rear toe
    /// (DSP) \[N\].
    pub rear: [f64; 2],
    /// Ground force on the front heel (DSP; zero in SSP) \[N\].
    pub front: [f64; 2],
    /// Normal force on the rear heel while the rear foot is flat in the
    /// DSP (zero otherwise) \[N\]. The heel is held along the normal only:
    /// the rear foot's tangential force is all in `rear`, and the foot
    /// slips when it exceeds `μ` times the foot's normal force, toe and
    /// heel together (a rigid foot on two points sticks while any split of
    /// its tangential force fits both cones).
    pub rear_heel: f64,
    /// Smallest normal force over the contacts \[N\].
    pub normal_min: f64,
    /// Largest required friction coefficient `|F_t| / F_n` over the
    /// contacts (not counting a held swing toe).
    pub friction: f64,
    /// Signed distance of the stance foot's own centre of pressure to its
    /// sole (SSP; infinite in the DSP) \[m\]: negative, the foot tips.
    pub sole_margin: f64,
}

impl ContactState {
    /// Signed distance of the centre of pressure to the support polygon
    /// (positive inside) \[m\].
    #[must_use]
    pub fn margin(&self) -> f64 {
        biped_model::SupportPolygon { lo: self.support[0], hi: self.support[1] }.margin(self.cop)
    }
}

/// A contact event of the real robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The swing heel reached the floor moving down (SSP → DSP).
    HeelStrike,
    /// The front toe reached the floor: the front foot is flat (the end of
    /// the DSP).
    ToeTouchdown,
    /// A held contact left the floor when its normal force would pull: the
    /// rear toe after the front foot landed, or the rear heel of a rear
    /// foot that was still flat at the start of the DSP.
    ToeLiftOff,
    /// The swing toe touched the floor during the SSP.
    Scuff,
    /// The rear heel touched the floor during the DSP.
    RearHeelTouchdown,
    /// The rear heel of a rear foot still flat at the start of the DSP left
    /// the floor (the foot starts to rotate about its toe).
    RearHeelLiftOff,
}

impl EventKind {
    /// Snake-case name (JSON, traces).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            EventKind::HeelStrike => "heel_strike",
            EventKind::ToeTouchdown => "toe_touchdown",
            EventKind::ToeLiftOff => "toe_lift_off",
            EventKind::Scuff => "scuff",
            EventKind::RearHeelTouchdown => "rear_heel_touchdown",
            EventKind::RearHeelLiftOff => "rear_heel_lift_off",
        }
    }
}

/// A located event: when it happened and when the plan expected it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Event {
    /// What.
    pub kind: EventKind,
    /// When \[s\].
    pub t: f64,
    /// The plan's instant for it \[s\] (`None` where the plan has none, or in
    /// the scheduled mode where events are the plan's instants).
    pub planned_t: Option<f64>,
}

/// What the loop reports for one control period `[t, t + dt)` (a trace row).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time at the start of the period \[s\].
    pub t: f64,
    /// Phase.
    pub phase: Phase,
    /// Stance (rear) leg.
    pub stance: Side,
    /// World x of the chain's root: the stance ankle (SSP) or the rear toe
    /// (DSP), as the model's `origin` argument \[m\].
    pub origin: f64,
    /// Real robot's coordinates and rates.
    pub state: Coordinates,
    /// The controller's signals.
    pub control: ControlSignals,
    /// Motor torques the controller commanded, by [`Motor`] [N·m].
    pub command: [f64; 6],
    /// Motor torques applied over the period (after delay and limits) [N·m].
    pub torque: [f64; 6],
    /// The plan's ZMP \[m\].
    pub zmp_plan: f64,
    /// Ground contact of the real robot at `t`, under that torque.
    pub contact: ContactState,
    /// The first contact event of the period (as recorded in
    /// `metrics.contact.events`: located events, lift-offs of held
    /// contacts, scheduled switches), if any.
    pub event: Option<EventKind>,
    /// Deepest foot point below the floor at the end of the period (0 if
    /// none) \[m\].
    pub penetration: f64,
    /// The push-response layer at this sample (`settings.replan`), if on.
    pub layer: Option<LayerSignals>,
    /// How much the support guard changed the commanded motor torques,
    /// `|u − u_c|` [N·m] (`settings.guard`; 0: nothing violated), if on.
    pub guard: Option<f64>,
    /// The real robot's swing ankle `[x, z]` at `t` \[m\] (`None` in a double
    /// support).
    pub swing_ankle: Option<[f64; 2]>,
    /// The reference's swing ankle `[x, z]` at `t` \[m\] (`None` unless both
    /// the robot and the reference are in a single support).
    pub swing_ankle_plan: Option<[f64; 2]>,
}

/// What the push-response layer had at a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerSignals {
    /// The last trusted estimate of the hip force `[F_x, F_z]` \[N\].
    pub estimate: [f64; 2],
    /// The horizontal force the plan accounts for \[N\] (on the model's
    /// mass: with `identify: force_and_scale` the robot's is `scale` times
    /// it).
    pub planned: f64,
    /// The last trusted scale estimate `â` of the robot's masses against
    /// the model's (`identify: force_and_scale`; `None` with `identify:
    /// force`).
    pub scale: Option<f64>,
}

impl Sample {
    /// Applied torque of `motor` [N·m].
    #[must_use]
    pub fn torque_of(&self, motor: Motor) -> f64 {
        self.torque[motor.index()]
    }

    /// Tracking error of `c` if it is controlled in this phase \[rad\].
    #[must_use]
    pub fn error_of(&self, c: Coordinate) -> Option<f64> {
        self.control.get(Signal::Error, c)
    }
}
