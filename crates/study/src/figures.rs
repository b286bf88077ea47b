//! Figures of the reproduction, as deterministic SVG (`biped-plot`).
//!
//! | function | paper | what |
//! |---|---|---|
//! | [`swing_foot_figure`] | Fig. 9 | planned swing ankle x, z, foot angle, vertical speed |
//! | [`stick_figures`] | Fig. 10 | overlay of stick figures of a run |
//! | [`walking_animation`] | Fig. 10 | SMIL animation of a run |
//! | [`tracking_figure`] | Fig. 11, 12 | tracking errors per coordinate and phase, ZMP |
//! | [`torque_figure`] | — | commanded motor torques side by side (chattering) |
//! | [`push_figure`] | Fig. 13 | push, errors, ZMP, ground reactions, friction |
//! | [`eta_surface`] | Fig. 6–8 | the fuzzy regulator `η̂(s/φ)` |
//!
//! Every function takes what a run recorded ([`RunTrace`]: the samples of
//! `biped_sim::Simulation::run` and the pushes) and never fails: runs that
//! ended early and empty runs give (partly empty) figures. Series are
//! reduced to about [`MAX_POINTS`] points by [`decimate`] (a min/max
//! envelope, so chattering stays visible), which keeps an SVG well under
//! 2 MB. Errors are drawn in mrad, torques as sample-and-hold steps, and the
//! double-support intervals are shaded.
//!
//! ```no_run
//! use biped_study::figures::{RunTrace, tracking_figure};
//! # let samples = Vec::new();
//! let run = RunTrace::new("fuzzy SMC", samples);
//! let svg = tracking_figure("Fuzzy SMC (Fig. 12)", &[&run]).to_svg();
//! # let _ = svg;
//! ```

use crate::claims::{Condition, ControllerKind};
use biped_control::{ControllerParams, EtaRule, SlidingMode};
use biped_core::{Phase, Side};
use biped_gait::{FootState, GaitPlan};
use biped_model::{Chain, Landmark, Robot, Vector7};
use biped_plot::{
    Axes, Figure, Frame, LegendKey, LegendPlace, MAX_ANIMATION_FRAMES, Marker, MarkerShape, PALETTE, Rgb,
    Scene, Series, Stroke, Style,
};
use biped_sim::{Coordinates, Disturbance, Sample};
use nalgebra::{SVector, Vector6};

mod chattering;
pub use chattering::{
    PORTRAIT_QUANTILE, PORTRAIT_SSP_WINDOW, gain_figure, phase_portrait_figure, torque_spectra_figure,
};

/// About the most points a plotted series keeps (see [`decimate`]).
pub const MAX_POINTS: usize = 1500;

/// Length of the zoomed torque window of [`torque_figure`] \[s\].
pub const ZOOM_WINDOW: f64 = 0.05;

/// Most frames of a [`stick_figures`] overlay (a smaller `every` is widened).
const MAX_OVERLAY_FRAMES: usize = 120;

/// Label of the shaded double-support spans.
const DSP_LABEL: &str = "DSP";

/// SSP coordinates `[θ1..θ5, θ0]`, with the joint each one is.
const SSP_COORDS: [(&str, &str); 6] = [
    ("θ1", "stance ankle"),
    ("θ2", "stance knee"),
    ("θ3", "hip"),
    ("θ4", "swing knee"),
    ("θ5", "swing ankle"),
    ("θ0", "trunk"),
];

/// DSP controlled coordinates `[φ1, θ1, θ2, θ3, θ0]`.
const DSP_COORDS: [(&str, &str); 5] =
    [("φ1", "rear foot"), ("θ1", "rear ankle"), ("θ2", "rear knee"), ("θ3", "hip"), ("θ0", "trunk")];

/// Motors `[τ1..τ5, τ0]`.
const MOTORS: [(&str, &str); 6] = [
    ("τ1", "stance ankle"),
    ("τ2", "stance knee"),
    ("τ3", "hip"),
    ("τ4", "swing knee"),
    ("τ5", "swing ankle"),
    ("τ0", "trunk"),
];

const TIME: &str = "time [s]";

/// The fixed colour of a kind of controller (`None` for
/// [`ControllerKind::Other`]): the one place a controller gets its colour,
/// so that it has the same one in every figure.
#[must_use]
pub fn controller_color(kind: ControllerKind) -> Option<Rgb> {
    match kind {
        ControllerKind::ComputedTorque => Some(PALETTE[3]),
        ControllerKind::Sign => Some(PALETTE[4]),
        ControllerKind::SignRelative => Some(PALETTE[7]),
        ControllerKind::BoundaryLayer => Some(PALETTE[2]),
        ControllerKind::Fuzzy => Some(PALETTE[0]),
        ControllerKind::FuzzyVanishing => Some(PALETTE[5]),
        ControllerKind::SlotineLi => Some(PALETTE[1]),
        ControllerKind::Other => None,
    }
}

/// Colours of the conditions, for figures of one controller under several
/// conditions (`None` for the nominal one, which keeps the controller's
/// colour, and for [`Condition::Other`]).
#[must_use]
pub fn condition_color(condition: Condition) -> Option<Rgb> {
    match condition {
        Condition::ModelHeavy(_) => Some(PALETTE[1]),
        Condition::RealHeavy(_) => Some(PALETTE[6]),
        Condition::Push { .. } => Some(PALETTE[4]),
        Condition::Nominal | Condition::Other => None,
    }
}
const GREY: Rgb = Rgb(0x77, 0x77, 0x77);
const BLACK: Rgb = PALETTE[6];

/// A labelled simulated run: its samples and the pushes it had.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunTrace {
    /// Legend text (e.g. the controller).
    pub label: String,
    /// One sample per control period, in time order.
    pub samples: Vec<Sample>,
    /// The external forces applied during the run.
    pub disturbances: Vec<Disturbance>,
    /// The run's colour in every figure (see [`controller_color`]); `None`:
    /// the palette colour of its position.
    pub color: Option<Rgb>,
    /// When and why the run fell, if it did: its lines end with a marker
    /// and its legend entry says so.
    pub fell: Option<(f64, String)>,
}

impl RunTrace {
    /// A run without pushes.
    pub fn new(label: impl Into<String>, samples: Vec<Sample>) -> Self {
        RunTrace { label: label.into(), samples, disturbances: Vec::new(), color: None, fell: None }
    }

    /// Sets the colour of the run's lines.
    #[must_use]
    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }

    /// Marks the run as fallen at `t` \[s\] for `reason`.
    #[must_use]
    pub fn with_fall(mut self, t: f64, reason: impl Into<String>) -> Self {
        self.fell = Some((t, reason.into()));
        self
    }

    /// The legend text: the label, and when the run fell.
    #[must_use]
    pub fn legend(&self) -> String {
        match &self.fell {
            Some((t, _)) => format!("{} (fell {t:.3} s)", self.label),
            None => self.label.clone(),
        }
    }

    /// The series of `points` of this run, the `index`-th of its panel, in
    /// the run's colour; if the run fell and `points` reach its last sample,
    /// also a marker series at the last point.
    fn series(&self, index: usize, label: String, points: Vec<(f64, f64)>, style: Style) -> Vec<Series> {
        let color = self.color.unwrap_or(PALETTE[index % PALETTE.len()]);
        let end = self.samples.last().map(|s| s.t);
        let last = points.iter().rev().find(|p| p.0.is_finite() && p.1.is_finite()).copied();
        let mut out = vec![Series::new(label, points).style(style).color(color)];
        if self.fell.is_some()
            && let (Some(p), Some(end)) = (last, end)
            && p.0 >= end
        {
            out.push(Series::new("", vec![p]).style(Style::Markers).color(color));
        }
        out
    }

    /// Sets the pushes.
    #[must_use]
    pub fn with_disturbances(mut self, disturbances: Vec<Disturbance>) -> Self {
        self.disturbances = disturbances;
        self
    }

    /// The double-support intervals `[start, end)` \[s\] of the samples: each
    /// from its first DSP sample to the next SSP sample (the last one to one
    /// sample period after its last sample).
    #[must_use]
    pub fn dsp_intervals(&self) -> Vec<(f64, f64)> {
        let s = &self.samples[..];
        let dt = match s {
            [a, b, ..] if (b.t - a.t).is_finite() && b.t > a.t => b.t - a.t,
            _ => 0.0,
        };
        let mut out = Vec::new();
        let mut start = None;
        for x in s {
            match (x.phase, start) {
                (Phase::Dsp, None) => start = Some(x.t),
                (Phase::Ssp, Some(t0)) => {
                    out.push((t0, x.t));
                    start = None;
                }
                _ => {}
            }
        }
        if let (Some(t0), Some(last)) = (start, s.last()) {
            out.push((t0, last.t + dt));
        }
        out
    }
}

/// The drawn points of the robot at one sample, world frame (x forward,
/// z up) \[m\]. "Stance" is the rear leg in the double support.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Skeleton {
    /// The stance (rear) leg's physical side.
    pub stance: Side,
    /// Stance (rear) toe.
    pub stance_toe: (f64, f64),
    /// Stance (rear) heel.
    pub stance_heel: (f64, f64),
    /// Stance (rear) ankle.
    pub stance_ankle: (f64, f64),
    /// Stance (rear) knee.
    pub stance_knee: (f64, f64),
    /// Hip.
    pub hip: (f64, f64),
    /// Swing (front) knee.
    pub swing_knee: (f64, f64),
    /// Swing (front) ankle.
    pub swing_ankle: (f64, f64),
    /// Swing (front) heel.
    pub swing_heel: (f64, f64),
    /// Swing (front) toe.
    pub swing_toe: (f64, f64),
    /// Top of the trunk.
    pub trunk_top: (f64, f64),
    /// Whole-body centre of mass.
    pub com: (f64, f64),
}

impl Skeleton {
    /// The links as polylines, in this order: stance foot (heel, toe),
    /// stance leg (ankle, knee, hip), swing leg (hip, knee, ankle), swing
    /// foot (heel, toe), trunk (hip, top).
    #[must_use]
    pub fn links(&self) -> [Vec<(f64, f64)>; 5] {
        [
            vec![self.stance_heel, self.stance_toe],
            vec![self.stance_ankle, self.stance_knee, self.hip],
            vec![self.hip, self.swing_knee, self.swing_ankle],
            vec![self.swing_heel, self.swing_toe],
            vec![self.hip, self.trunk_top],
        ]
    }
}

/// The robot's points at `sample` by the forward kinematics of its phase's
/// chain (SSP `q[..6]` from the stance ankle, DSP `q` from the rear toe, at
/// `sample.origin`). Non-finite coordinates give non-finite points.
#[must_use]
pub fn skeleton(robot: &Robot, sample: &Sample) -> Skeleton {
    match sample.state {
        Coordinates::Ssp { q, .. } => {
            chain_skeleton(robot.ssp(sample.stance), &Vector6::from(q), sample.origin)
        }
        Coordinates::Dsp { q, .. } => {
            chain_skeleton(robot.dsp(sample.stance), &Vector7::from(q), sample.origin)
        }
    }
}

fn chain_skeleton<const N: usize>(chain: &Chain<N>, q: &SVector<f64, N>, origin: f64) -> Skeleton {
    let at = chain.at(q, &SVector::zeros());
    let p = |lm| {
        let v = at.landmark(lm, origin);
        (v.x, v.y)
    };
    let com = at.com(origin);
    Skeleton {
        stance: chain.stance(),
        stance_toe: p(Landmark::StanceToe),
        stance_heel: p(Landmark::StanceHeel),
        stance_ankle: p(Landmark::StanceAnkle),
        stance_knee: p(Landmark::StanceKnee),
        hip: p(Landmark::Hip),
        swing_knee: p(Landmark::SwingKnee),
        swing_ankle: p(Landmark::SwingAnkle),
        swing_heel: p(Landmark::SwingHeel),
        swing_toe: p(Landmark::SwingToe),
        trunk_top: p(Landmark::TrunkTop),
        com: (com.x, com.y),
    }
}

/// Reduces `points` to about `max` (at least 2) for plotting: each finite
/// stretch (non-finite points break a line) is cut into equal buckets of
/// consecutive points, and each bucket keeps its lowest and highest point
/// in their original order, so the envelope of a chattering signal and
/// every extreme survive. Stretches are separated by one `NaN` point. At
/// most `max` points plus three per stretch; unchanged (but for merged
/// breaks) if there are no more than `max` finite points. Deterministic.
#[must_use]
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let max = max.max(2);
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let stretches: Vec<&[(f64, f64)]> = points.split(|p| !finite(p)).filter(|s| !s.is_empty()).collect();
    let total: usize = stretches.iter().map(|s| s.len()).sum();
    let mut out = Vec::with_capacity(total.min(max) + 3 * stretches.len());
    for (k, seg) in stretches.iter().enumerate() {
        if k > 0 {
            out.push((f64::NAN, f64::NAN));
        }
        if total <= max {
            out.extend_from_slice(seg);
            continue;
        }
        let n = seg.len();
        let buckets = (max / 2 * n / total).max(1);
        for b in 0..buckets {
            let chunk = &seg[b * n / buckets..(b + 1) * n / buckets];
            if chunk.is_empty() {
                continue;
            }
            let (mut lo, mut hi) = (0, 0);
            for (i, p) in chunk.iter().enumerate() {
                if p.1 < chunk[lo].1 {
                    lo = i;
                }
                if p.1 > chunk[hi].1 {
                    hi = i;
                }
            }
            out.push(chunk[lo.min(hi)]);
            if lo != hi {
                out.push(chunk[lo.max(hi)]);
            }
        }
    }
    out
}

/// `(t, f(sample))` of the samples in `phase` (all with `None`), broken by
/// `NaN` where samples of another phase were left out, decimated.
fn trace(samples: &[Sample], phase: Option<Phase>, f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(samples.len());
    let mut gap = false;
    for s in samples {
        if phase.is_none_or(|p| s.phase == p) {
            if gap && !out.is_empty() {
                out.push((f64::NAN, f64::NAN));
            }
            gap = false;
            out.push((s.t, f(s)));
        } else {
            gap = true;
        }
    }
    decimate(&out, MAX_POINTS)
}

/// Like [`trace`] for the samples of `phase`, with the time counted from
/// the start of each stretch of that phase (phase-local time): the double
/// supports of a walk then lie on top of each other instead of leaving most
/// of the axis empty.
fn trace_local(samples: &[Sample], phase: Phase, f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(samples.len());
    let mut start = None;
    for s in samples {
        if s.phase == phase {
            let t0 = *start.get_or_insert_with(|| {
                if !out.is_empty() {
                    out.push((f64::NAN, f64::NAN));
                }
                s.t
            });
            out.push((s.t - t0, f(s)));
        } else {
            start = None;
        }
    }
    decimate(&out, MAX_POINTS)
}

/// Time axis of the phase-local double-support panels.
const DSP_TIME: &str = "time in the double support [s]";

/// Shades the double-support intervals of `run`.
fn shade(mut axes: Axes, run: Option<&RunTrace>) -> Axes {
    for (a, b) in run.map(RunTrace::dsp_intervals).unwrap_or_default() {
        axes = axes.span(a, b, DSP_LABEL);
    }
    axes
}

/// The run with the most samples, the first of equals (for the shading
/// and the ZMP margin).
fn reference_run<'a>(runs: &[&'a RunTrace]) -> Option<&'a RunTrace> {
    // the longest run (the first of equals): its phases cover the others'
    runs.iter().copied().fold(None, |best: Option<&RunTrace>, r| match best {
        Some(b) if b.samples.len() >= r.samples.len() => Some(b),
        _ => Some(r),
    })
}

/// Paper Fig. 9: the planned motion of the ankle of the leg that swings in
/// cycle 0 (`first_swing`), over `[0, Tc + Td]` (toe pivot, swing, heel
/// pivot; clipped to the plan): (a) x, (b) z, (c) foot angle with the
/// toe-off and heel-strike angles, (d) vertical speed. Double support shaded.
#[must_use]
pub fn swing_foot_figure(plan: &GaitPlan) -> Figure {
    let p = plan.params();
    let side = p.first_swing;
    let end = (p.cycle + p.double_support).min(plan.duration());
    let n = 700;
    let states: Vec<(f64, FootState)> = (0..=n)
        .map(|i| {
            let t = end * f64::from(i) / f64::from(n);
            (t, plan.foot(side, t))
        })
        .collect();
    let series = |label: &str, f: &dyn Fn(&FootState) -> f64| {
        Series::new(label, states.iter().map(|(t, s)| (*t, f(s))).collect())
    };
    let mut spans = Vec::new();
    let mut k = 0.0;
    while k * p.cycle < end && p.cycle > 0.0 {
        let a = k * p.cycle;
        spans.push((a, (a + p.double_support).min(end)));
        k += 1.0;
    }
    let panel = |axes: Axes| spans.iter().fold(axes.legend(false), |a, &(x0, x1)| a.span(x0, x1, DSP_LABEL));
    Figure::new(format!("Planned {side} ankle over one cycle (Fig. 9)"))
        .columns(2)
        .panel(panel(Axes::new("(a) ankle x", TIME, "x [m]").series(series("x", &|s| s.ankle[0].x))))
        .panel(panel(Axes::new("(b) ankle z", TIME, "z [m]").series(series("z", &|s| s.ankle[0].y))))
        .panel(panel(
            Axes::new("(c) foot angle (0 flat, + toe up)", TIME, "angle [rad]")
                .series(series("angle", &|s| s.angle[0]))
                .hline(p.lift_angle, "toe-off q_b")
                .hline(p.strike_angle, "heel strike q_e"),
        ))
        .panel(panel(
            Axes::new("(d) ankle vertical speed", TIME, "ż [m/s]").series(series("ż", &|s| s.ankle[1].y)),
        ))
}

/// The colour of a physical leg.
fn leg_color(side: Side) -> Rgb {
    match side {
        Side::Left => PALETTE[0],
        Side::Right => PALETTE[1],
    }
}

/// The links of a physical leg.
fn leg_stroke(side: Side) -> Stroke {
    Stroke::new(leg_color(side), 2.5)
}

/// The trunk link.
const TRUNK_STROKE: Stroke = Stroke { color: BLACK, width: 3.5 };
/// The centre of mass.
const COM_MARKER: Marker = Marker { shape: MarkerShape::Circle, color: PALETTE[3], size: 3.5 };
/// The centre of pressure on the ground.
const COP_MARKER: Marker = Marker { shape: MarkerShape::Cross, color: PALETTE[2], size: 5.0 };
/// The support polygon, a thick ground interval.
const SUPPORT_STROKE: Stroke = Stroke { color: PALETTE[2], width: 6.0 };
/// An active push, a line ending where it acts.
const PUSH_STROKE: Stroke = Stroke { color: PALETTE[4], width: 2.0 };

/// The legend of the stick figures [`robot_frame`] draws: the legs by
/// physical side, the trunk, the centre of mass and of pressure, with
/// `support` the support polygon, with `pushes` the push lines, and with
/// `overlay` a note that older frames are lighter.
fn stick_legend(support: bool, pushes: bool, overlay: bool) -> Vec<(String, LegendKey)> {
    let mut v = vec![
        ("left leg", LegendKey::Line(leg_stroke(Side::Left))),
        ("right leg", LegendKey::Line(leg_stroke(Side::Right))),
        ("trunk", LegendKey::Line(TRUNK_STROKE)),
        ("centre of mass", LegendKey::Marker(COM_MARKER)),
        ("centre of pressure", LegendKey::Marker(COP_MARKER)),
    ];
    if support {
        v.push(("support polygon", LegendKey::Interval(SUPPORT_STROKE)));
    }
    if pushes {
        v.push(("push (1 cm per N)", LegendKey::Line(PUSH_STROKE)));
    }
    if overlay {
        v.push(("older frames lighter", LegendKey::Note));
    }
    v.into_iter().map(|(l, k)| (l.to_owned(), k)).collect()
}

/// One stick figure: links (legs in their side's colour, trunk black), the
/// centre of mass, the centre of pressure on the ground, active pushes as
/// lines ending at their point (0.01 m/N), and with `support` the support
/// polygon as a thick ground interval.
fn robot_frame(robot: &Robot, s: &Sample, pushes: &[Disturbance], support: bool) -> Frame {
    let k = skeleton(robot, s);
    let [stance_foot, stance_leg, swing_leg, swing_foot, trunk] = k.links();
    let (st, sw) = (leg_stroke(k.stance), leg_stroke(k.stance.other()));
    let mut f = Frame::new(s.t);
    if support {
        f = f.interval((s.contact.support[0], s.contact.support[1]), 0.0, SUPPORT_STROKE);
    }
    f = f
        .polyline(stance_foot, st)
        .polyline(stance_leg, st)
        .polyline(swing_leg, sw)
        .polyline(swing_foot, sw)
        .polyline(trunk, TRUNK_STROKE)
        .marker(k.com, COM_MARKER)
        .marker((s.contact.cop, 0.0), COP_MARKER);
    for d in pushes.iter().filter(|d| d.active(s.t)) {
        let at = match s.state {
            Coordinates::Ssp { q, .. } => robot.ssp(s.stance).landmark(d.at, &Vector6::from(q), s.origin),
            Coordinates::Dsp { q, .. } => robot.dsp(s.stance).landmark(d.at, &Vector7::from(q), s.origin),
        };
        let tail = (at.x - 0.01 * d.force[0], at.y - 0.01 * d.force[1]);
        f = f.polyline(vec![tail, (at.x, at.y)], PUSH_STROKE);
    }
    f
}

/// Indices of the samples on the grid `t0 + k·step` (the first sample at
/// or after each grid time), the grid widened to at most `max` frames; a
/// non-positive or non-finite `step` gives ten frames. Also the step used
/// (0 for fewer than two distinct times).
fn pick(samples: &[Sample], step: f64, max: usize) -> (Vec<usize>, f64) {
    let finite: Vec<usize> = (0..samples.len()).filter(|&i| samples[i].t.is_finite()).collect();
    let (Some(&first), Some(&last)) = (finite.first(), finite.last()) else {
        return (Vec::new(), 0.0);
    };
    let span = (samples[last].t - samples[first].t).max(0.0);
    let step = if step.is_finite() && step > 0.0 { step } else { span / 10.0 };
    let step = step.max(span / max.max(1) as f64);
    if !(step > 0.0 && span > 0.0) {
        return (vec![first], 0.0);
    }
    let t0 = samples[first].t;
    let mut out = Vec::new();
    let mut next = t0;
    for i in finite {
        if samples[i].t >= next - 1e-9 * step {
            out.push(i);
            next = t0 + out.len() as f64 * step;
        }
    }
    (out, step)
}

/// A 420 px high scene of `frames`, as wide as their extent needs at one
/// scale (480 to 1600 px) plus the room of its `legend`, drawn right of the data.
fn scene(title: String, frames: Vec<Frame>, legend: Vec<(String, LegendKey)>) -> Scene {
    let points = frames.iter().flat_map(|f| {
        let lines = f.polylines.iter().flat_map(|(p, _)| p.iter().copied());
        let marks = f.markers.iter().map(|(p, _)| *p);
        let ground = f.intervals.iter().flat_map(|&((a, b), y, _)| [(a, y), (b, y)]);
        lines.chain(marks).chain(ground)
    });
    let (mut x, mut z) = ((f64::INFINITY, f64::NEG_INFINITY), (0.0_f64, 0.0_f64));
    for (px, pz) in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        x = (x.0.min(px), x.1.max(px));
        z = (z.0.min(pz), z.1.max(pz));
    }
    let (height, plot_height, margins) = (420.0, 345.0, 86.0);
    let width = if x.1 > x.0 && z.1 > z.0 {
        (margins + plot_height * (x.1 - x.0) / (z.1 - z.0)).clamp(480.0, 1600.0)
    } else {
        720.0
    };
    let mut scene = Scene::new(title, "x [m]", "z [m]");
    scene.legend = legend;
    // The plot area is narrowed by the legend's width and a 10 px gap:
    // widen the document by as much so the data keep their scale.
    let room = scene.legend_size().map_or(0.0, |(w, _)| w + 10.0);
    frames.into_iter().fold(scene.size(width + room, height), Scene::frame)
}

/// Paper Fig. 10: the stick figures of `run` every `every` seconds (at most
/// 120, the step widened if needed; a non-positive `every` gives ten) overlaid, older ones lighter, on
/// the ground, with each frame's centre of pressure (cross) and centre of
/// mass (disc). Legs are coloured by physical side (left blue, right
/// vermillion), the trunk black; a legend right of the data says so (and
/// names the push lines if the run has pushes).
#[must_use]
pub fn stick_figures(robot: &Robot, run: &RunTrace, every: f64) -> String {
    let (frames, step) = pick(&run.samples, every, MAX_OVERLAY_FRAMES);
    let title = if step > 0.0 {
        format!("{}: stick figures every {step:.2} s (Fig. 10)", run.label)
    } else {
        format!("{}: stick figures (Fig. 10)", run.label)
    };
    let frames = frames.into_iter().map(|i| robot_frame(robot, &run.samples[i], &run.disturbances, false));
    let legend = stick_legend(false, !run.disturbances.is_empty(), true);
    scene(title, frames.collect(), legend).overlay_svg()
}

/// An animated SVG of `run` in real time, `fps` frames per second (a
/// non-positive `fps` gives 25; long runs get fewer, at most
/// `MAX_ANIMATION_FRAMES`), each with the centre of pressure, the centre
/// of mass, the support polygon as a thick green ground interval and any
/// active push.
#[must_use]
pub fn walking_animation(robot: &Robot, run: &RunTrace, fps: f64) -> String {
    let fps = if fps.is_finite() && fps > 0.0 { fps } else { 25.0 };
    let title = format!("{}: walking (CoP ×, support polygon green)", run.label);
    let (frames, _) = pick(&run.samples, 1.0 / fps, MAX_ANIMATION_FRAMES);
    let frames = frames.into_iter().map(|i| robot_frame(robot, &run.samples[i], &run.disturbances, true));
    let legend = stick_legend(true, !run.disturbances.is_empty(), false);
    scene(title, frames.collect(), legend).animated_svg(1.0)
}

/// The ZMP panel, as deviations from the plan \[mm\]: every run's centre
/// of pressure minus the planned ZMP, and the support polygon's ends minus
/// the planned ZMP of the first run (the margin the centre of pressure
/// has). The y range is the margin's, padded by a fifth each side, so a
/// run whose centre of pressure leaves the support (e.g. with glued feet)
/// is cut at the frame instead of squashing the others.
fn zmp_panel(title: &str, runs: &[&RunTrace]) -> Axes {
    let first = reference_run(runs);
    let mut axes = Axes::new(title, TIME, "CoP − plan ZMP [mm]").legend_place(LegendPlace::Right);
    let margin = |s: &Sample, k: usize| 1e3 * (s.contact.support[k] - s.zmp_plan);
    let (lo, hi) = first
        .iter()
        .flat_map(|r| r.samples.iter().flat_map(|s| [margin(s, 0), margin(s, 1)]))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if hi > lo {
        let pad = 0.2 * (hi - lo);
        axes = axes.y_range(lo - pad, hi + pad);
    }
    for (i, r) in runs.iter().enumerate() {
        let pts = trace(&r.samples, None, |s| 1e3 * (s.contact.cop - s.zmp_plan));
        for series in r.series(i, r.legend(), pts, Style::Line) {
            axes = axes.series(series);
        }
    }
    if let Some(r) = first {
        let (s, name) = (&r.samples, if runs.len() > 1 { format!(" ({})", r.label) } else { String::new() });
        axes = axes
            .series(Series::new("plan ZMP", trace(s, None, |_| 0.0)).style(Style::Dashed).color(BLACK))
            .series(
                Series::new(format!("support{name}"), trace(s, None, |s| margin(s, 0)))
                    .style(Style::Step)
                    .color(GREY),
            )
            .series(Series::new("", trace(s, None, |s| margin(s, 1))).style(Style::Step).color(GREY));
    }
    shade(axes, first)
}

/// Per-coordinate error panels of `phase`: one series per run, in mrad.
fn error_panels(runs: &[&RunTrace], phase: Phase) -> Vec<Axes> {
    let (tag, coords): (&str, &[(&str, &str)]) = match phase {
        Phase::Ssp => ("SSP", &SSP_COORDS),
        Phase::Dsp => ("DSP", &DSP_COORDS),
    };
    coords
        .iter()
        .enumerate()
        .map(|(j, (name, joint))| {
            let time = if phase == Phase::Dsp { DSP_TIME } else { TIME };
            let axes = runs.iter().enumerate().fold(
                Axes::new(format!("{tag} {name} ({joint})"), time, format!("{name} error [mrad]")),
                |a, (i, r)| {
                    let error = |s: &Sample| 1e3 * s.control.error()[j];
                    let pts = match phase {
                        Phase::Dsp => trace_local(&r.samples, phase, error),
                        Phase::Ssp => trace(&r.samples, Some(phase), error),
                    };
                    r.series(i, r.legend(), pts, Style::Line).into_iter().fold(a, Axes::series)
                },
            );
            let axes = axes.legend(false).legend_place(LegendPlace::Right);
            match phase {
                Phase::Dsp => axes,
                Phase::Ssp => shade(axes, reference_run(runs)),
            }
        })
        .collect()
}

/// Paper Fig. 11/12: the tracking error \[mrad\] of every coordinate, one
/// series per run: six SSP panels (`θ1..θ5, θ0`, SSP samples only) and
/// five DSP panels (`φ1, θ1, θ2, θ3, θ0`, DSP samples only; different
/// coordinates, hence separate panels), each on its own phase's time
/// range with the double support shaded, and a ZMP panel: the runs'
/// centres of pressure against the planned ZMP and the support bounds \[m\].
#[must_use]
pub fn tracking_figure(title: &str, runs: &[&RunTrace]) -> Figure {
    let mut panels = error_panels(runs, Phase::Ssp);
    panels.extend(error_panels(runs, Phase::Dsp));
    if let Some(first) = panels.first_mut() {
        first.legend = true;
    }
    panels.push(zmp_panel("ZMP: centre of pressure vs plan", runs));
    panels.into_iter().fold(Figure::new(title).columns(3), Figure::panel)
}

/// The middle of the longest SSP stretch of `run` (else of the run).
fn zoom_centre(run: &RunTrace) -> Option<f64> {
    let s = &run.samples;
    let (first, last) = (s.first()?.t, s.last()?.t);
    let mut best: Option<(f64, f64)> = None;
    let mut start = None;
    for (i, x) in s.iter().enumerate() {
        let end_here = x.phase != Phase::Ssp || i + 1 == s.len();
        if x.phase == Phase::Ssp && start.is_none() {
            start = Some(x.t);
        }
        if end_here && let Some(a) = start {
            let b = x.t;
            if best.is_none_or(|(p, q)| b - a > q - p) {
                best = Some((a, b));
            }
            start = None;
        }
    }
    let (a, b) = best.unwrap_or((first, last));
    Some(0.5 * (a + b))
}

/// Total variation of motor `j`'s command.
fn total_variation(run: &RunTrace, j: usize) -> f64 {
    run.samples.windows(2).map(|w| (w[1].command[j] - w[0].command[j]).abs()).filter(|v| v.is_finite()).sum()
}

/// The commanded motor torques `τ1..τ5, τ0` [N m], sample-and-hold, one
/// panel per motor and one series per run, so chattering shows side by
/// side; a seventh panel zooms on [`ZOOM_WINDOW`] around the middle of the first
/// run's longest single support, for the motor whose command varies most
/// in that run.
#[must_use]
pub fn torque_figure(title: &str, runs: &[&RunTrace]) -> Figure {
    let first = reference_run(runs);
    let motor = |j: usize, window: Option<(f64, f64)>| {
        let (name, joint) = MOTORS[j];
        let title = match window {
            None => format!("{name} ({joint})"),
            Some((a, b)) => format!("{name} ({joint}) zoom {a:.3}–{b:.3} s"),
        };
        let axes =
            runs.iter().enumerate().fold(Axes::new(title, TIME, format!("{name} [N m]")), |a, (i, r)| {
                let s = match window {
                    None => &r.samples[..],
                    Some((lo, hi)) => {
                        let from = r.samples.partition_point(|x| x.t < lo);
                        let to = r.samples.partition_point(|x| x.t <= hi);
                        &r.samples[from..to.max(from)]
                    }
                };
                let pts = trace(s, None, |x| x.command[j]);
                r.series(i, r.legend(), pts, Style::Step).into_iter().fold(a, Axes::series)
            });
        shade(axes.legend(j == 0 || window.is_some()).legend_place(LegendPlace::Right), first)
    };
    let mut fig = (0..6).fold(Figure::new(title).columns(2), |f, j| f.panel(motor(j, None)));
    if let Some(r) = first
        && let Some(c) = zoom_centre(r)
    {
        let tv: Vec<f64> = (0..6).map(|j| total_variation(r, j)).collect();
        let j = (0..6).fold(0, |b, j| if tv[j] > tv[b] { j } else { b });
        fig = fig.panel(motor(j, Some((c - 0.5 * ZOOM_WINDOW, c + 0.5 * ZOOM_WINDOW))));
    }
    fig
}

/// Paper Fig. 13: (a) the total push `F_x, F_z` \[N\], (b) the SSP tracking
/// errors \[mrad\], (c) the centre of pressure against the plan and the
/// support bounds \[m\], (d) the ground reactions `F_x, F_z` on the stance
/// (rear) foot and the front heel \[N\], and beyond the paper (e) the
/// required friction coefficient `|F_t|/F_n` and (f) the DSP tracking
/// errors \[mrad\]. Double support shaded.
#[must_use]
pub fn push_figure(run: &RunTrace) -> Figure {
    push_figure_titled(run, &run.label)
}

/// [`push_figure`] with its own title (`<title>: disturbance rejection
/// (Fig. 13)`), the legends keeping the run's label.
#[must_use]
pub fn push_figure_titled(run: &RunTrace, title: &str) -> Figure {
    let s = &run.samples;
    let push = |k: usize| {
        move |x: &Sample| run.disturbances.iter().filter(|d| d.active(x.t)).map(|d| d.force[k]).sum::<f64>()
    };
    let step = |label: &str, pts| Series::new(label, pts).style(Style::Step);
    let errors = |title: &str, phase: Phase, coords: &[(&str, &str)]| {
        let time = if phase == Phase::Dsp { DSP_TIME } else { TIME };
        let axes = coords.iter().enumerate().fold(Axes::new(title, time, "error [mrad]"), |a, (j, c)| {
            let error = |x: &Sample| 1e3 * x.control.error()[j];
            let pts = match phase {
                Phase::Dsp => trace_local(s, phase, error),
                Phase::Ssp => trace(s, Some(phase), error),
            };
            a.series(Series::new(c.0, pts))
        });
        let axes = axes.legend_place(LegendPlace::Right);
        match phase {
            Phase::Dsp => axes,
            Phase::Ssp => shade(axes, Some(run)),
        }
    };
    let reactions = Axes::new("(d) ground reaction forces", TIME, "force [N]")
        .legend_place(LegendPlace::Right)
        .series(step("rear/stance F_x", trace(s, None, |x| x.contact.rear[0])))
        .series(step("rear/stance F_z", trace(s, None, |x| x.contact.rear[1])))
        .series(step("front heel F_x", trace(s, None, |x| x.contact.front[0])))
        .series(step("front heel F_z", trace(s, None, |x| x.contact.front[1])));
    let friction = Axes::new("(e) required friction coefficient", TIME, "|F_t|/F_n [-]")
        .series(step("|F_t|/F_n", trace(s, None, |x| x.contact.friction)))
        .legend(false);
    Figure::new(format!("{title}: disturbance rejection (Fig. 13)"))
        .columns(2)
        .panel(shade(
            force_axes(run, step("F_x", trace(s, None, push(0))), step("F_z", trace(s, None, push(1)))),
            Some(run),
        ))
        .panel(errors("(b) tracking errors in the SSP", Phase::Ssp, &SSP_COORDS))
        .panel(zmp_panel("(c) ZMP: centre of pressure vs plan", &[run]))
        .panel(shade(reactions, Some(run)))
        .panel(shade(friction, Some(run)))
        .panel(errors("(f) tracking errors in the DSP", Phase::Dsp, &DSP_COORDS))
}

/// The disturbance panel: the applied force and, for a run with the
/// push-response layer, its estimate and the force the plan accounts for.
fn force_axes(run: &RunTrace, fx: Series, fz: Series) -> Axes {
    let s = &run.samples;
    let axes = Axes::new("(a) disturbance force", TIME, "force [N]").series(fx).series(fz);
    if !s.iter().any(|x| x.layer.is_some()) {
        return axes;
    }
    let layer =
        |f: fn(&biped_sim::LayerSignals) -> f64| move |x: &Sample| x.layer.as_ref().map_or(f64::NAN, f);
    // with a scale estimate the plan's force is on the model's mass: the
    // robot's is â times it
    let scaled = s.iter().any(|x| x.layer.is_some_and(|l| l.scale.is_some()));
    let axes = axes
        .legend_place(LegendPlace::Right)
        .series(Series::new("estimated F_x", trace(s, None, layer(|l| l.estimate[0]))).style(Style::Step));
    if scaled {
        axes.series(
            Series::new(
                "planned F_x × â",
                trace(s, None, layer(|l| l.planned * l.scale.unwrap_or(f64::NAN))),
            )
            .style(Style::Step),
        )
        .series(
            Series::new("planned F_x (model's mass)", trace(s, None, layer(|l| l.planned)))
                .style(Style::Step),
        )
    } else {
        axes.series(Series::new("planned F_x", trace(s, None, layer(|l| l.planned))).style(Style::Step))
    }
}

fn curve_with<const N: usize>(p: &biped_control::SlidingModeParams) -> Option<Vec<(f64, f64)>> {
    let c = SlidingMode::<N>::new(p).ok()?;
    let n = 600;
    (0..=n)
        .map(|i| {
            let x = -1.5 + 3.0 * f64::from(i) / f64::from(n);
            Some((x, c.fuzzy_eta(x)?))
        })
        .collect()
}

/// The fuzzy regulator's output `(s/φ, η̂)` on 601 points of
/// `[-1.5, 1.5]` (normalised if the parameters say so); `None` unless
/// `params` is a valid sliding mode with the fuzzy η rule.
#[must_use]
pub fn eta_curve(params: &ControllerParams) -> Option<Vec<(f64, f64)>> {
    let ControllerParams::SlidingMode(p) = params else {
        return None;
    };
    if !matches!(p.eta_rule, EtaRule::Fuzzy { .. }) {
        return None;
    }
    // The curve does not depend on the number of joints, but per-joint
    // gains must have the phase's length.
    curve_with::<1>(p).or_else(|| curve_with::<6>(p)).or_else(|| curve_with::<5>(p))
}

/// The fuzzy regulator's control surface `η̂(s/φ)` on `[-1.5, 1.5]`, the
/// boundary layer `|s| < φ` shaded; `None` unless `params` is a valid
/// fuzzy sliding mode (see [`eta_curve`]).
#[must_use]
pub fn eta_surface(params: &ControllerParams) -> Option<Figure> {
    let points = eta_curve(params)?;
    let normalize = matches!(params, ControllerParams::SlidingMode(p)
        if matches!(p.eta_rule, EtaRule::Fuzzy { normalize: true, .. }));
    // From 0, so that η̂(0) ≠ 0 shows; up to above η_max = 1 (normalised).
    let top = points.iter().map(|p| p.1).fold(if normalize { 1.0 } else { 0.0 }, f64::max);
    let top = if top > 0.0 { 1.15 * top } else { 1.0 };
    let mut axes = Axes::new("η̂(s/φ)", "s/φ [-]", "η̂ [-]")
        .y_range(0.0, top)
        .series(Series::new("η̂", points))
        .span(-1.0, 1.0, "|s| < φ")
        .legend(false);
    if normalize {
        axes = axes.hline(1.0, "η_max");
    }
    let title =
        format!("Fuzzy regulator output ({}normalised; η = η_max · η̂)", if normalize { "" } else { "not " });
    Some(Figure::new(title).panel_size(640.0, 400.0).panel(axes))
}
