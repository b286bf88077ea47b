//! The paper's claims judged on the comparison's runs: typed controller
//! kinds and conditions (read from the scenarios' contents, not from their
//! labels), typed verdicts, and evidence whose every number comes from the
//! runs, the fixtures or the named thresholds below.

use crate::reproduce::{Cell, outcome_text, sig};
use biped_control::{ControllerParams, EtaRule, ModelBound, Switching};
use biped_sim::Outcome;
use std::fmt::{self, Write};

/// A switching rate below this fraction of the control rate is no
/// chattering (at 1 kHz: 10 sign changes per second).
pub const CHATTER_FREE_SWITCH_FRACTION: f64 = 0.01;
/// "Chattering eliminated": the HF torque RMS at most this multiple of the
/// boundary-layer SMC's (a continuous law, the chattering-free reference).
pub const ELIMINATED_HF_RATIO: f64 = 2.0;
/// "Chattering": an HF torque RMS at least this multiple of the
/// boundary-layer SMC's (and "reduced" by at least this factor from sgn).
pub const CHATTER_HF_RATIO: f64 = 10.0;
/// "Tracking stays almost the same": the largest error below this \[mrad\].
pub const ALMOST_SAME_MRAD: f64 = 20.0;
/// "Ordinary friction": the largest required |F_t|/F_n below this.
pub const ORDINARY_FRICTION: f64 = 0.5;
/// The claim on the ordinary SMC.
pub const CLAIM_SGN: &str =
    "Ordinary SMC chatters, and the chattering can destabilise the biped (§1, §6, Fig. 11)";
/// The claim on model error.
pub const CLAIM_ROBUST: &str = "Tracking stays almost the same with parameters up to 100 % off (§6)";
/// The claim on the push.
pub const CLAIM_PUSH: &str = "A constant push at the hip is rejected with vanishing errors (§6, Fig. 13)";
/// The claim on chattering.
pub const CLAIM_CHATTER: &str =
    "The fuzzy-regulated switching gain eliminates chattering (title, §5, Fig. 12)";
/// The claim on friction under the push.
pub const CLAIM_FRICTION: &str =
    "Under the push the reaction forces avoid sliding on ordinary friction (§6, Fig. 13d)";
/// The claim on the ZMP.
pub const CLAIM_ZMP: &str =
    "The ZMP stays in the support polygon and its error vanishes in a short period (§6, Fig. 12)";

/// A fuzzy regulator with `η̂(0)` below this vanishes on the surface.
pub const VANISHING_ETA: f64 = 1e-9;

/// What a controller is, from its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ControllerKind {
    /// Computed torque.
    ComputedTorque,
    /// Sliding mode with `sgn(s)` and a constant bound `F`.
    Sign,
    /// Sliding mode with `sgn(s)` and a bound relative to the model terms.
    SignRelative,
    /// Sliding mode with a boundary layer `sat(s/φ)`.
    BoundaryLayer,
    /// The fuzzy-regulated sliding mode with `η̂(0) > 0` (the paper's sets).
    Fuzzy,
    /// The fuzzy-regulated sliding mode with `η̂(0) = 0`.
    FuzzyVanishing,
    /// Slotine and Li's adaptive sliding mode (beyond the paper).
    SlotineLi,
    /// Anything else.
    Other,
}

impl ControllerKind {
    /// The kind of `p`.
    #[must_use]
    pub fn of(p: &ControllerParams) -> Self {
        match p {
            ControllerParams::ComputedTorque(_) => ControllerKind::ComputedTorque,
            ControllerParams::SlidingMode(s) => match (&s.eta_rule, &s.switching, &s.bound) {
                (EtaRule::Fuzzy { .. }, _, _) => match eta_at_zero(p) {
                    Some(e) if e < VANISHING_ETA => ControllerKind::FuzzyVanishing,
                    _ => ControllerKind::Fuzzy,
                },
                (_, Switching::Saturation { .. }, _) => ControllerKind::BoundaryLayer,
                (_, Switching::Sign, ModelBound::Constant(_)) => ControllerKind::Sign,
                (_, Switching::Sign, ModelBound::Relative(_)) => ControllerKind::SignRelative,
                #[allow(unreachable_patterns)]
                _ => ControllerKind::Other,
            },
            ControllerParams::SlotineLi(_) => ControllerKind::SlotineLi,
            #[allow(unreachable_patterns)]
            _ => ControllerKind::Other,
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ControllerKind::ComputedTorque => "computed torque",
            ControllerKind::Sign => "sgn SMC with a constant bound",
            ControllerKind::SignRelative => "sgn SMC with a relative bound",
            ControllerKind::BoundaryLayer => "boundary-layer SMC",
            ControllerKind::Fuzzy => "fuzzy SMC with η̂(0) > 0 (the paper's sets)",
            ControllerKind::FuzzyVanishing => "fuzzy SMC with η̂(0) = 0",
            ControllerKind::SlotineLi => "Slotine–Li adaptive SMC",
            ControllerKind::Other => "other controller",
        })
    }
}

/// The fuzzy regulator's `η̂(0)` (normalised if the parameters say so).
#[must_use]
pub fn eta_at_zero(p: &ControllerParams) -> Option<f64> {
    let curve = crate::figures::eta_curve(p)?;
    curve.iter().min_by(|a, b| a.0.abs().total_cmp(&b.0.abs())).map(|&(_, e)| e)
}

/// The condition a run is in, from its scenario's contents.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub enum Condition {
    /// Exact model, no push.
    Nominal,
    /// The controller's model heavier than the robot by this fraction
    /// (uniform error `all < 0`: model = robot / (1 + all)).
    ModelHeavy(f64),
    /// The robot heavier than the model by this fraction (`all > 0`).
    RealHeavy(f64),
    /// A constant push of this horizontal force \[N\] from this time \[s\].
    Push {
        /// Force \[N\].
        force: f64,
        /// Onset \[s\].
        start: f64,
    },
    /// Anything else (non-uniform error, several pushes, both).
    Other,
}

impl Condition {
    /// The condition of `cell`'s scenario.
    #[must_use]
    pub fn of(cell: &Cell) -> Self {
        let s = &cell.scenario;
        let u = &s.uncertainty;
        let uniform = u.trunk == 0.0 && u.legs == 0.0 && u.thigh == 0.0 && u.shank == 0.0 && u.foot == 0.0;
        match (uniform, u.all, s.disturbances.as_slice()) {
            (true, 0.0, []) => Condition::Nominal,
            (true, 0.0, [d]) if d.end.is_none() && d.force[1] == 0.0 => {
                Condition::Push { force: d.force[0], start: d.start }
            }
            (true, a, []) if a < 0.0 => Condition::ModelHeavy(1.0 / (1.0 + a) - 1.0),
            (true, a, []) if a > 0.0 => Condition::RealHeavy(a),
            _ => Condition::Other,
        }
    }
}

/// Which gains a run used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum Gains {
    /// The shipped defaults (`fixtures/control/*.ron`).
    #[default]
    Default,
    /// Tuned by `cargo xtask tune` (`fixtures/control/tuned/*.ron`).
    Tuned,
}

impl fmt::Display for Gains {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Gains::Default => "default",
            Gains::Tuned => "tuned",
        })
    }
}

/// A verdict on a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The runs support the claim.
    Holds,
    /// Only with the feet glued (the CoP left the support).
    HoldsOnlyGlued,
    /// It holds until the robot fell.
    HoldsUntilFall,
    /// In part.
    Partly,
    /// The runs contradict it.
    DoesNotHold,
    /// No run the claim needs was in the study.
    NotJudged,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Verdict::Holds => "holds",
            Verdict::HoldsOnlyGlued => "holds only with glued feet",
            Verdict::HoldsUntilFall => "holds until the fall",
            Verdict::Partly => "partly",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NotJudged => "not judged",
        })
    }
}

/// One claim judged on one gain set.
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    /// The gains of the runs judged.
    pub gains: Gains,
    /// The map judged (its spec's name), if not the comparison's runs.
    pub map: Option<String>,
    /// The verdict.
    pub verdict: Verdict,
    /// The numbers behind it.
    pub evidence: String,
}

/// A claim of the paper and how the runs judge it.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The claim, with its place in the paper.
    pub claim: &'static str,
    /// One judgement per gain set that has the runs.
    pub judged: Vec<Judgement>,
}

fn walked(c: &Cell) -> bool {
    c.report.outcome == Outcome::Completed
}

/// Walked with the centre of pressure inside the support throughout (with
/// glued feet a run can "walk" with the CoP far outside).
fn physical(c: &Cell) -> bool {
    walked(c) && c.report.metrics.zmp.min_margin >= 0.0
}

fn verdict_of(c: &Cell, ok: bool) -> Verdict {
    if ok && physical(c) {
        Verdict::Holds
    } else if ok && walked(c) {
        Verdict::HoldsOnlyGlued
    } else {
        Verdict::DoesNotHold
    }
}

/// A test on a condition.
type ConditionTest = fn(Condition) -> bool;

/// The judgement of a claim none of whose runs is present.
fn not_judged(gains: Gains, kind: ControllerKind, condition: &str) -> Judgement {
    Judgement {
        gains,
        map: None,
        verdict: Verdict::NotJudged,
        evidence: format!("no run of the {kind} {condition} with the {gains} gains is in the study"),
    }
}

/// The first cell of `kind` in `cond` with `gains`.
fn find(cells: &[Cell], kind: ControllerKind, cond: ConditionTest, gains: Gains) -> Option<&Cell> {
    cells.iter().find(|c| {
        c.gains == gains && ControllerKind::of(&c.scenario.controller) == kind && cond(Condition::of(c))
    })
}

fn nominal(c: Condition) -> bool {
    c == Condition::Nominal
}

fn control_rate(c: &Cell) -> f64 {
    1.0 / c.scenario.settings.control_dt
}

/// The chattering of a fuzzy cell against the boundary-layer and sgn
/// references of the same gains.
fn chattering_verdict(f: &Cell, bl: Option<&Cell>, sgn: Option<&Cell>) -> Verdict {
    let fs = f.summary();
    let quiet_switching = fs.max_switch_rate_hz < CHATTER_FREE_SWITCH_FRACTION * control_rate(f);
    let near_bl =
        bl.is_some_and(|b| fs.hf_torque_rms_nm <= ELIMINATED_HF_RATIO * b.summary().hf_torque_rms_nm);
    let reduced = sgn.is_some_and(|s| fs.hf_torque_rms_nm * CHATTER_HF_RATIO <= s.summary().hf_torque_rms_nm);
    if !walked(f) {
        Verdict::DoesNotHold
    } else if quiet_switching && near_bl {
        Verdict::Holds
    } else if reduced || quiet_switching || near_bl {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    }
}

fn chattering_evidence(f: &Cell, bl: Option<&Cell>, sgn: Option<&Cell>) -> String {
    let fs = f.summary();
    let mut ev = format!(
        "{}: {}, HF torque RMS {} N m, max TV ratio {}, sign(s) switches up to {} /s (control rate {} /s; \
         chattering-free below {} /s)",
        f.controller,
        outcome_text(&f.report.outcome),
        sig(fs.hf_torque_rms_nm),
        sig(fs.max_tv_ratio),
        sig(fs.max_switch_rate_hz),
        sig(control_rate(f)),
        sig(CHATTER_FREE_SWITCH_FRACTION * control_rate(f)),
    );
    if let (Some(e0), ControllerParams::SlidingMode(p)) =
        (eta_at_zero(&f.scenario.controller), &f.scenario.controller)
    {
        let eta = p.eta.resolve::<6>("eta", biped_control::bounds::ETA).map(|v| v[0]).unwrap_or(f64::NAN);
        if e0 < VANISHING_ETA {
            let _ = write!(ev, "; η̂(0) = {}: no switching gain is left on the surface", sig(e0));
        } else {
            let _ = write!(
                ev,
                "; η̂(0) = {} > 0 leaves a switching gain of at least η_max η̂(0) = {} N m at s = 0",
                sig(e0),
                sig(eta * e0)
            );
        }
    }
    if let Some(b) = bl {
        let bs = b.summary();
        let _ = write!(
            ev,
            "; {} ({} gains): HF torque RMS {} N m (eliminated: at most {}× that), switches {} /s, RMS error {} mrad \
             against {} mrad",
            b.controller,
            b.gains,
            sig(bs.hf_torque_rms_nm),
            sig(ELIMINATED_HF_RATIO),
            sig(bs.max_switch_rate_hz),
            sig(bs.rms_error_mrad),
            sig(fs.rms_error_mrad)
        );
    }
    if let Some(s) = sgn {
        let _ = write!(
            ev,
            "; {}: HF torque RMS {} N m (reduced: at most 1/{} of that)",
            s.controller,
            sig(s.summary().hf_torque_rms_nm),
            sig(CHATTER_HF_RATIO)
        );
    }
    ev
}

/// The paper's claims judged on `cells`, once per gain set present
/// (thresholds: the constants of this module, stated in the evidence).
#[must_use]
pub fn claims(cells: &[Cell]) -> Vec<Claim> {
    let mut gain_sets: Vec<Gains> = cells.iter().map(|c| c.gains).collect();
    gain_sets.sort();
    gain_sets.dedup();
    let mut out: Vec<Claim> = Vec::new();
    let mut push = |claim: &'static str, j: Judgement| match out.iter_mut().find(|c| c.claim == claim) {
        Some(c) => c.judged.push(j),
        None => out.push(Claim { claim, judged: vec![j] }),
    };
    for g in gain_sets {
        let sgn = find(cells, ControllerKind::Sign, nominal, g);
        let bl = find(cells, ControllerKind::BoundaryLayer, nominal, g);
        let fuzzy = find(cells, ControllerKind::Fuzzy, nominal, g);
        // 1. ordinary SMC chatters and this endangers the biped (§1, Fig. 11)
        if let Some(s) = sgn {
            let ss = s.summary();
            let bl_hf = bl.map(|b| b.summary().hf_torque_rms_nm);
            let chatters = ss.max_switch_rate_hz >= CHATTER_FREE_SWITCH_FRACTION * control_rate(s)
                && bl_hf.is_none_or(|b| ss.hf_torque_rms_nm >= CHATTER_HF_RATIO * b);
            // the fall's cause is in the outcome: a fall is not credited to the chattering
            let verdict = if chatters { Verdict::Holds } else { Verdict::DoesNotHold };
            let mut ev = format!(
                "{}: {}, HF torque RMS {} N m, sign(s) switches up to {} /s, max error {} mrad, peak torque {} N m",
                s.controller,
                outcome_text(&s.report.outcome),
                sig(ss.hf_torque_rms_nm),
                sig(ss.max_switch_rate_hz),
                sig(ss.max_error_mrad),
                sig(ss.peak_torque_nm)
            );
            if let Some(b) = bl_hf {
                let _ = write!(
                    ev,
                    " ({}× the boundary layer's {} N m; chattering: at least {}×)",
                    sig(ss.hf_torque_rms_nm / b),
                    sig(b),
                    sig(CHATTER_HF_RATIO)
                );
            }
            if let Some(r) = find(cells, ControllerKind::SignRelative, nominal, g) {
                let _ = write!(
                    ev,
                    "; {} (the switching gain relative to the model terms, which hold the tracking error): {}",
                    r.controller,
                    outcome_text(&r.report.outcome)
                );
            }
            push(CLAIM_SGN, Judgement { gains: g, map: None, verdict, evidence: ev });
        } else {
            push(CLAIM_SGN, not_judged(g, ControllerKind::Sign, "on the nominal model"));
        }
        // 2. the fuzzy-regulated gain eliminates chattering (title, §5, Fig. 12): judged on every fuzzy
        // controller of the study (the paper's sets, η̂(0) > 0, and any with η̂(0) = 0)
        let mut fuzzies: Vec<&Cell> = cells
            .iter()
            .filter(|c| {
                c.gains == g
                    && matches!(
                        ControllerKind::of(&c.scenario.controller),
                        ControllerKind::Fuzzy | ControllerKind::FuzzyVanishing
                    )
                    && nominal(Condition::of(c))
            })
            .collect();
        // the paper's sets first
        fuzzies.sort_by_key(|c| ControllerKind::of(&c.scenario.controller));
        if fuzzies.is_empty() {
            push(CLAIM_CHATTER, not_judged(g, ControllerKind::Fuzzy, "on the nominal model"));
        }
        for f in fuzzies {
            push(
                CLAIM_CHATTER,
                Judgement {
                    gains: g,
                    map: None,
                    verdict: chattering_verdict(f, bl, sgn),
                    evidence: chattering_evidence(f, bl, sgn),
                },
            );
        }
        // 3. robust to 100 % parameter error (§6)
        let readings: [(ConditionTest, &str); 2] = [
            (
                |c| matches!(c, Condition::ModelHeavy(_)),
                "the paper's wording: the controller's model heavier",
            ),
            (|c| matches!(c, Condition::RealHeavy(_)), "the other reading: the robot heavier"),
        ];
        for (cond, reading) in readings {
            let Some(f) = find(cells, ControllerKind::Fuzzy, cond, g) else {
                push(CLAIM_ROBUST, not_judged(g, ControllerKind::Fuzzy, &format!("in {reading}")));
                continue;
            };
            {
                let s = f.summary();
                let by = match Condition::of(f) {
                    Condition::ModelHeavy(x) | Condition::RealHeavy(x) => x * 100.0,
                    _ => f64::NAN,
                };
                push(
                    CLAIM_ROBUST,
                    Judgement {
                        gains: g,
                        map: None,
                        verdict: verdict_of(f, s.max_error_mrad < ALMOST_SAME_MRAD),
                        evidence: format!(
                            "{} % ({reading}): {}, RMS error {} mrad, max {} mrad, ZMP margin {} mm (almost the \
                             same: walks with max < {} mrad; physical: margin ≥ 0)",
                            sig(by),
                            outcome_text(&f.report.outcome),
                            sig(s.rms_error_mrad),
                            sig(s.max_error_mrad),
                            sig(s.zmp_min_margin_mm),
                            sig(ALMOST_SAME_MRAD)
                        ),
                    },
                );
            }
        }
        // 4. the push (§6, Fig. 13)
        let is_push = |c: Condition| matches!(c, Condition::Push { .. });
        let pushed = find(cells, ControllerKind::Fuzzy, is_push, g);
        if pushed.is_none() {
            for claim in [CLAIM_PUSH, CLAIM_FRICTION] {
                push(claim, not_judged(g, ControllerKind::Fuzzy, "under a constant push"));
            }
        }
        if let Some(f) = pushed {
            let s = f.summary();
            let others: Vec<String> = cells
                .iter()
                .filter(|c| c.gains == g && is_push(Condition::of(c)) && !std::ptr::eq(*c, f))
                .map(|c| format!("{}: {}", c.controller, outcome_text(&c.report.outcome)))
                .collect();
            let (force, start) = match Condition::of(f) {
                Condition::Push { force, start } => (force, start),
                _ => (f64::NAN, f64::NAN),
            };
            let robot = &f.scenario.robot;
            let mass = f.scenario.uncertainty.apply(robot).total_mass();
            let h = f.scenario.gait.hip_height;
            let g0 = robot.gravity;
            let shift = force.abs() * h / (mass * g0);
            let margin = fuzzy.map(|n| n.summary().zmp_min_margin_mm);
            push(
                CLAIM_PUSH,
                Judgement {
                    gains: g,
                    map: None,
                    verdict: verdict_of(f, true),
                    evidence: format!(
                        "{} N from {} s: {}, max error {} mrad, ZMP margin {} mm; {}. Statics: tracking the \
                         unchanged plan, the ground must take the push, moving the CoP by F·h/(m g) = {}·{}/({}·{}) \
                         = {} m{}",
                        sig(force),
                        sig(start),
                        outcome_text(&f.report.outcome),
                        sig(s.max_error_mrad),
                        sig(s.zmp_min_margin_mm),
                        if others.is_empty() {
                            "no other controller ran it".into()
                        } else {
                            others.join(", ")
                        },
                        sig(force.abs()),
                        sig(h),
                        sig(mass),
                        sig(g0),
                        sig(shift),
                        margin.map_or(String::new(), |m| format!(
                            ", against a smallest margin of {} mm in the nominal walk",
                            sig(m)
                        ))
                    ),
                },
            );
            let mu = f.scenario.settings.friction;
            push(
                CLAIM_FRICTION,
                Judgement {
                    gains: g,
                    map: None,
                    verdict: if walked(f) && s.max_friction < ORDINARY_FRICTION {
                        verdict_of(f, true)
                    } else if s.max_friction < ORDINARY_FRICTION {
                        Verdict::HoldsUntilFall
                    } else {
                        Verdict::DoesNotHold
                    },
                    evidence: format!(
                        "largest required |F_t|/F_n {} over {} s (ordinary: below {}; the simulated floor has μ = {})",
                        sig(s.max_friction),
                        sig(s.t_end_s),
                        sig(ORDINARY_FRICTION),
                        sig(mu)
                    ),
                },
            );
        }
        // 5. ZMP error vanishes quickly (§6, Fig. 12)
        if fuzzy.is_none() {
            push(CLAIM_ZMP, not_judged(g, ControllerKind::Fuzzy, "on the nominal model"));
        }
        if let Some(f) = fuzzy {
            let s = f.summary();
            push(
                CLAIM_ZMP,
                Judgement {
                    gains: g,
                    map: None,
                    verdict: verdict_of(f, true),
                    evidence: format!(
                        "{} nominal: CoP deviation from the planned ZMP up to {} mm (RMS {} mm), smallest margin {} mm",
                        f.controller,
                        sig(s.zmp_max_dev_mm),
                        sig(f.report.metrics.zmp.rms_deviation * 1e3),
                        sig(s.zmp_min_margin_mm)
                    ),
                },
            );
        }
    }
    out
}

/// The claims as a Markdown list, one sub-item per gain set.
#[must_use]
pub fn claims_markdown(claims: &[Claim]) -> String {
    let mut o = String::new();
    for c in claims {
        let _ = writeln!(o, "- **{}**", c.claim);
        for j in &c.judged {
            match &j.map {
                Some(m) => {
                    let _ = writeln!(
                        o,
                        "  - over the map `{m}` ({} gains): *{}*. {}.",
                        j.gains, j.verdict, j.evidence
                    );
                }
                None => {
                    let _ = writeln!(o, "  - {} gains: *{}*. {}.", j.gains, j.verdict, j.evidence);
                }
            }
        }
    }
    o
}

/// A criterion on a results row.
type RowTest<'a> = Box<dyn Fn(&Vec<String>) -> bool + 'a>;

/// Adds to `claims` their judgement over the maps: the model-error claim
/// over every map of the paper's fuzzy SMC that varies the model
/// (`uncertainty`), the push claim over every one that varies the push
/// (`disturbances`), the sgn claim's "can destabilise" over every map of
/// the sgn SMC: holds if every case of the map meets the claim's criterion,
/// partly if some do, does not hold if none does; the evidence says where.
pub fn judge_maps(claims: &mut Vec<Claim>, maps: &[crate::maps::MapRun]) {
    // a layered map is not the paper's system: "Beyond the paper"
    for run in maps.iter().filter(|r| !r.layered()) {
        let kind = ControllerKind::of(&run.sweep.base.controller);
        let varies = |what: &str| run.sweep.spec.axes.iter().any(|a| a.path.starts_with(what));
        let t = &run.table;
        let col = |name: &str| t.column(name);
        let value = |r: &Vec<String>, c: Option<usize>| c.and_then(|c| r[c].parse::<f64>().ok());
        let completed = |r: &Vec<String>| col("status").is_some_and(|c| r[c] == biped_sweep::COMPLETED);
        let (claim, criterion, ok): (&'static str, String, RowTest<'_>) =
            match (kind, varies("uncertainty"), varies("disturbances")) {
                (ControllerKind::Fuzzy, true, _) => (
                    CLAIM_ROBUST,
                    format!("walks with max error < {} mrad", sig(ALMOST_SAME_MRAD)),
                    Box::new(move |r| {
                        completed(r) && value(r, col("max_error_mrad")).is_some_and(|e| e < ALMOST_SAME_MRAD)
                    }),
                ),
                (ControllerKind::Fuzzy, _, true) => (CLAIM_PUSH, "walks".into(), Box::new(completed)),
                (ControllerKind::Sign, false, false) => {
                    (CLAIM_SGN, "destabilised: does not walk".into(), Box::new(move |r| !completed(r)))
                }
                _ => continue,
            };
        let met = t.rows.iter().filter(|r| ok(r)).count();
        let verdict = match met {
            0 => Verdict::DoesNotHold,
            m if m == t.rows.len() => Verdict::Holds,
            _ => Verdict::Partly,
        };
        let stem = run.csv.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let evidence = format!(
            "{met} of {} cases meet the criterion ({criterion}); the map {}",
            t.rows.len(),
            crate::maps::map_text(run)
        );
        let j = Judgement { gains: run.gains, map: Some(stem), verdict, evidence };
        match claims.iter_mut().find(|c| c.claim == claim) {
            Some(c) => c.judged.push(j),
            None => claims.push(Claim { claim, judged: vec![j] }),
        }
    }
}
