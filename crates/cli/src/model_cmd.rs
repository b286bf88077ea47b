//! `biped model report` and `biped model eval`.

use crate::finite::{self, num};
use crate::io::{self, Input};
use anyhow::{Context, Result, bail};
use biped_core::{Phase, Side, format_value};
use biped_model::{
    Body, Chain, DspTarget, ImpactModel, KneeBend, Landmark, Robot, RobotParams, SspModel, TorqueSplit,
    Vector5, Vector7,
};
use nalgebra::{SMatrix, SVector, Vector2, Vector6};
use serde::Deserialize;
use serde_json::{Map, Value, json};
use std::f64::consts::{FRAC_PI_2, PI};
use std::io::Write;
use std::path::Path;

/// How far a double-support state's front heel may be off the floor \[m\]
/// (`biped model eval`; docs/cli.md).
pub(crate) const DSP_CONSTRAINT_TOLERANCE: f64 = 1e-6;

/// Bounds of the state inputs of `biped model eval` (docs/cli.md): beyond
/// them `M`, `C q̇` or the energies overflow.
const MAX_ANGLE: f64 = 100.0;
const MAX_RATE: f64 = 1e3;
const MAX_ACCELERATION: f64 = 1e6;
const MAX_TORQUE: f64 = 1e5;
const MAX_ORIGIN: f64 = 1e6;

pub(crate) fn load_robot(input: &Input<'_>) -> Result<Robot> {
    let params: RobotParams = input.load()?;
    Robot::new(params).with_context(|| format!("{}: robot parameters rejected", input.label()))
}

fn mat<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Value {
    Value::Array((0..R).map(|i| Value::Array((0..C).map(|j| num(m[(i, j)])).collect())).collect())
}

fn vector<const R: usize>(v: &SVector<f64, R>) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

fn point(p: &Vector2<f64>) -> Value {
    json!([num(p.x), num(p.y)])
}

/// One input state of `biped model eval`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateIn {
    phase: Phase,
    stance: Side,
    q: Vec<f64>,
    qd: Vec<f64>,
    #[serde(default)]
    qdd: Option<Vec<f64>>,
    #[serde(default)]
    u: Option<Vec<f64>>,
    #[serde(default)]
    origin: f64,
}

fn fixed<const N: usize>(
    v: &[f64],
    field: &str,
    index: usize,
    phase: Phase,
    max: f64,
) -> Result<SVector<f64, N>> {
    if v.len() != N {
        bail!("state {index}: field `{field}` has {} entries, expected {N} for phase {phase}", v.len());
    }
    if let Some(bad) = v.iter().position(|x| !x.is_finite()) {
        bail!("state {index}: field `{field}[{bad}]` = {} is not a finite number", format_value(v[bad]));
    }
    if let Some(bad) = v.iter().position(|x| x.abs() > max) {
        bail!(
            "state {index}: field `{field}[{bad}]` = {} is not allowed: must be in [-{max}, {max}]",
            format_value(v[bad])
        );
    }
    Ok(SVector::from_column_slice(v))
}

fn common<const N: usize>(
    chain: &Chain<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    origin: f64,
    out: &mut Map<String, Value>,
) {
    let mut bodies = Map::new();
    for b in Body::ALL {
        let info = chain.body_info(b);
        bodies.insert(
            b.name().into(),
            json!({"mass": num(info.mass), "inertia": num(info.inertia), "com_offset": num(info.com_offset),
                   "angle": num(chain.body_angle(b, q))}),
        );
    }
    out.insert("bodies".into(), Value::Object(bodies));
    let mut points = Map::new();
    for lm in Landmark::POINTS.into_iter().chain(Body::ALL.map(Landmark::Com)) {
        points.insert(lm.name(), point(&chain.landmark(lm, q, origin)));
    }
    out.insert("points".into(), Value::Object(points));
    out.insert("com".into(), point(&chain.com(q, origin)));
    out.insert("M".into(), mat(&chain.mass_matrix(q)));
    out.insert("Cqd".into(), vector(&chain.coriolis(q, qd)));
    out.insert("G".into(), vector(&chain.gravity(q)));
    out.insert("kinetic_energy".into(), num(chain.kinetic_energy(q, qd)));
    out.insert("potential_energy".into(), num(chain.potential_energy(q)));
}

fn eval_state(robot: &Robot, s: &StateIn, index: usize) -> Result<Value> {
    let mut out = Map::new();
    out.insert("phase".into(), json!(s.phase));
    out.insert("stance".into(), json!(s.stance));
    out.insert("origin".into(), num(s.origin));
    if !(s.origin.is_finite() && s.origin.abs() <= MAX_ORIGIN) {
        bail!(
            "state {index}: field `origin` = {} is not allowed: must be a finite number in [-{MAX_ORIGIN}, {MAX_ORIGIN}]",
            format_value(s.origin)
        );
    }
    let u = s.u.as_deref().map(|u| fixed::<6>(u, "u", index, s.phase, MAX_TORQUE)).transpose()?;
    match s.phase {
        Phase::Ssp => {
            let chain = robot.ssp(s.stance);
            let q = fixed::<6>(&s.q, "q", index, s.phase, MAX_ANGLE)?;
            let qd = fixed::<6>(&s.qd, "qd", index, s.phase, MAX_RATE)?;
            common(chain, &q, &qd, s.origin, &mut out);
            if let Some(u) = u {
                let qdd = chain.forward_dynamics(&q, &qd, &u, &[]);
                out.insert("u".into(), vector(&u));
                out.insert("qdd_forward".into(), vector(&qdd));
                out.insert("zmp_forward".into(), num(chain.zmp(&q, &qd, &qdd, s.origin)));
            }
            if let Some(qdd) = &s.qdd {
                let qdd = fixed::<6>(qdd, "qdd", index, s.phase, MAX_ACCELERATION)?;
                let r = chain.ground_reaction(&q, &qd, &qdd, &[], s.origin);
                out.insert("zmp".into(), num(chain.zmp(&q, &qd, &qdd, s.origin)));
                out.insert("tau_inverse".into(), vector(&chain.inverse_dynamics(&q, &qd, &qdd)));
                out.insert(
                    "ground_reaction".into(),
                    json!({"force": point(&r.force), "ankle_moment": num(r.ankle_moment), "cop": num(r.cop)}),
                );
            }
        }
        Phase::Dsp => {
            let chain = robot.dsp(s.stance);
            let q = fixed::<7>(&s.q, "q", index, s.phase, MAX_ANGLE)?;
            let qd = fixed::<7>(&s.qd, "qd", index, s.phase, MAX_RATE)?;
            // the rear toe is the chain's root, on the floor at `origin`; the
            // front heel must be on the floor too
            let residual = chain.heel(&q, s.origin).y;
            if !(residual.abs() <= DSP_CONSTRAINT_TOLERANCE) {
                bail!(
                    "state {index}: the front heel is {residual:e} m off the floor (double-support constraint \
                     residual; tolerance {DSP_CONSTRAINT_TOLERANCE:e} m): a `dsp` state needs both feet on the \
                     ground, or use phase `ssp`"
                );
            }
            out.insert("constraint_residual".into(), num(residual));
            common(chain, &q, &qd, s.origin, &mut out);
            out.insert("A".into(), mat(&chain.constraint_jacobian(&q)));
            out.insert("Adot_qd".into(), point(&chain.constraint_jdot_qdot(&q, &qd)));
            out.insert("constraint_velocity".into(), point(&(chain.constraint_jacobian(&q) * qd)));
            let u_used = u.unwrap_or_else(SVector::zeros);
            let acc = chain.constrained_dynamics(&q, &qd, &u_used, &[], None, s.origin);
            out.insert("u".into(), vector(&u_used));
            out.insert("qdd_constrained".into(), vector(&acc.qdd));
            out.insert("lambda".into(), point(&acc.heel_force));
            match chain.reduced(&q, &qd) {
                Some(red) => {
                    let beta_dot = Vector5::from_fn(|i, _| qd[biped_model::INDEPENDENT[i]]);
                    out.insert("Psi".into(), mat(&red.psi));
                    out.insert("M_hat".into(), mat(&red.mass));
                    out.insert("C_hat_beta_dot_plus_G_hat".into(), vector(&red.bias(&beta_dot)));
                    out.insert("PsiT_S".into(), mat(&red.input));
                }
                None => {
                    out.insert("Psi".into(), Value::Null);
                }
            }
            if let Some(qdd) = &s.qdd {
                let qdd = fixed::<7>(qdd, "qdd", index, s.phase, MAX_ACCELERATION)?;
                out.insert("zmp".into(), num(chain.zmp(&q, &qd, &qdd, s.origin)));
            }
            let r = chain.ground_reactions(&q, &qd, &acc, &[], s.origin);
            out.insert(
                "ground_reactions".into(),
                json!({"toe": point(&r.toe), "heel": point(&r.heel), "cop": num(r.cop)}),
            );
        }
    }
    Ok(Value::Object(out))
}

/// `biped model eval`.
pub(crate) fn eval(robot_path: Option<&Path>, states_path: &Path, stdout: &mut dyn Write) -> Result<()> {
    let robot = load_robot(&Input::new(robot_path, &io::ROBOT))?;
    let text = biped_config::read_text(states_path)?;
    let states: Vec<StateIn> = serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}:{}:{}: {e}", states_path.display(), e.line(), e.column()))?;
    let mut out = Vec::with_capacity(states.len());
    for (i, s) in states.iter().enumerate() {
        out.push(eval_state(&robot, s, i).with_context(|| format!("{}", states_path.display()))?);
    }
    let v = json!({"robot": {"total_mass": num(robot.params().total_mass()), "gravity": num(robot.params().gravity)},
                   "states": out});
    finite::check("output", &v)?;
    writeln!(stdout, "{}", serde_json::to_string_pretty(&v)?)?;
    Ok(())
}

/// The reference pose of the report: a mid-stride SSP configuration.
const STRIDE: [f64; 6] = [1.45, 0.25, 2.95, -0.35, 1.75, 0.05];

fn upright() -> Vector6<f64> {
    Vector6::new(FRAC_PI_2, 0.0, PI, 0.0, FRAC_PI_2, 0.0)
}

struct SspFacts {
    hip: Vector2<f64>,
    com: Vector2<f64>,
    gravity: Vector6<f64>,
    minv_diag: Vector6<f64>,
    eig: (f64, f64),
    margin: f64,
}

fn ssp_facts(ssp: &SspModel, q: &Vector6<f64>) -> SspFacts {
    let m = ssp.mass_matrix(q);
    let minv = m.try_inverse().unwrap_or_else(nalgebra::Matrix6::zeros);
    let eig = m.symmetric_eigenvalues();
    let com = ssp.com(q, 0.0);
    SspFacts {
        hip: ssp.landmark(Landmark::Hip, q, 0.0),
        com,
        gravity: ssp.gravity(q),
        minv_diag: minv.diagonal(),
        eig: (eig.min(), eig.max()),
        margin: ssp.support_polygon(0.0).margin(com.x),
    }
}

/// `biped model report`.
pub(crate) fn report(robot_path: Option<&Path>, as_json: bool, stdout: &mut dyn Write) -> Result<()> {
    let input = Input::new(robot_path, &io::ROBOT);
    let robot = load_robot(&input)?;
    let label = input.label();
    let p = robot.params();
    let ssp = robot.ssp(Side::Left);
    let dsp = robot.dsp(Side::Left);
    let up = ssp_facts(ssp, &upright());
    let q_stride = Vector6::from(STRIDE);
    let stride = ssp_facts(ssp, &q_stride);

    // Double support: rear foot heel-up on its toe, hip between the feet,
    // front foot on its heel, held statically by minimum-norm torques.
    let toe = 0.0;
    let b1 = dsp.swing_leg().foot.heel;
    let target = DspTarget {
        rear_foot_angle: -0.262,
        hip: Vector2::new(0.2, 0.85),
        front_ankle: Vector2::new(0.4, 0.0) + biped_core::e(0.262) * b1,
        front_foot_angle: 0.262,
        trunk_angle: FRAC_PI_2,
    };
    let q7 = dsp.inverse_kinematics(&target, toe, KneeBend::Forward)?;
    let zero7 = Vector7::zeros();
    let red = dsp.reduced(&q7, &zero7).context("double-support pose is singular")?;
    let hold = dsp
        .split_torque(&red, &red.gravity, &TorqueSplit::default())
        .context("cannot split the holding torques")?;
    let acc = dsp.constrained_dynamics(&q7, &zero7, &hold, &[], None, toe);
    let reactions = dsp.ground_reactions(&q7, &zero7, &acc, &[], toe);
    let dsp_support = dsp.support_polygon(&q7, toe, 1e-9);

    // Heel strike at 0.2 m/s downward heel speed from the stride pose.
    let j = ssp.landmark_jacobian(Landmark::SwingHeel, &q_stride);
    let pinv = j.transpose() * (j * j.transpose()).try_inverse().unwrap_or_default();
    let qd_strike = pinv * Vector2::new(0.0, -0.2);
    let strike = ssp.heel_strike(dsp, &q_stride, &qd_strike, 0.0, ImpactModel::Unilateral);

    let facts = |f: &SspFacts| {
        json!({"hip": point(&f.hip), "com": point(&f.com), "G": vector(&f.gravity),
               "Minv_diagonal": vector(&f.minv_diag), "M_eigen_min": num(f.eig.0), "M_eigen_max": num(f.eig.1),
               "M_condition": num(f.eig.1 / f.eig.0), "static_zmp_margin": num(f.margin)})
    };
    let v = json!({
        "robot": label,
        "total_mass": num(p.total_mass()),
        "motors": p.motors.map(|m| json!({"ankle": num(m.ankle), "knee": num(m.knee), "hip": num(m.hip)})),
        "upright": facts(&up),
        "stride": {"q": STRIDE, "facts": facts(&stride)},
        "double_support": {"q": vector(&q7), "holding_torques": vector(&hold),
            "toe_force": point(&reactions.toe), "heel_force": point(&reactions.heel), "cop": num(reactions.cop),
            "support": [num(dsp_support.lo), num(dsp_support.hi)]},
        "heel_strike": strike.map(|s| json!({"impulse": point(&s.impact.impulse),
            "energy_lost": num(s.impact.energy_lost), "rear_foot_held": s.impact.rear_foot_held})),
    });
    // the text below prints the same numbers: checked once, here
    finite::check("report", &v)?;
    if as_json {
        writeln!(stdout, "{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(());
    }
    let o = stdout;
    writeln!(o, "# Model report: {label}")?;
    writeln!(o)?;
    writeln!(
        o,
        "Bodies in the SSP chain standing on the left leg (com_offset from the body's proximal point):"
    )?;
    writeln!(o, "| body | mass [kg] | inertia [kg m^2] | com offset [m] |")?;
    writeln!(o, "|---|---:|---:|---:|")?;
    for b in Body::ALL {
        let i = ssp.body_info(b);
        writeln!(o, "| {} | {:.3} | {:.4} | {:.3} |", b.name(), i.mass, i.inertia, i.com_offset)?;
    }
    writeln!(o)?;
    writeln!(o, "Total mass {:.3} kg, gravity {:.3} m/s^2.", p.total_mass(), p.gravity)?;
    match &p.motors {
        Some(m) => writeln!(
            o,
            "Motors: each ankle {:.1} N m, knee {:.1} N m, hip {:.1} N m at most (the simulator clips to them).",
            m.ankle, m.knee, m.hip
        )?,
        None => writeln!(o, "Motors: unlimited (no `motors` in the robot file).")?,
    }
    let show = |o: &mut dyn Write, name: &str, f: &SspFacts| -> std::io::Result<()> {
        writeln!(o)?;
        writeln!(o, "## {name}")?;
        writeln!(
            o,
            "- hip at ({:.4}, {:.4}) m, CoM at ({:.4}, {:.4}) m",
            f.hip.x, f.hip.y, f.com.x, f.com.y
        )?;
        writeln!(o, "- static ZMP margin to the stance sole: {:+.4} m", f.margin)?;
        writeln!(o, "- gravity torques G [N m]: {}", fmt_vec(&f.gravity))?;
        writeln!(
            o,
            "- M eigenvalues in [{:.3e}, {:.3e}] (condition {:.2e})",
            f.eig.0,
            f.eig.1,
            f.eig.1 / f.eig.0
        )?;
        writeln!(o, "- diagonal of M^-1 (θ1..θ5, θ0): {}", fmt_vec(&f.minv_diag))
    };
    show(o, "Upright, q = (π/2, 0, π, 0, π/2, 0)", &up)?;
    show(o, &format!("Mid stride, q = {STRIDE:?}"), &stride)?;
    writeln!(o)?;
    writeln!(o, "## Double support held still (rear foot at q_b = -0.262, front foot at q_e = 0.262)")?;
    writeln!(o, "- q = {}", fmt_vec(&q7))?;
    writeln!(o, "- minimum-norm holding torques u (τ1..τ5, τ0) [N m]: {}", fmt_vec(&hold))?;
    writeln!(
        o,
        "- toe force ({:.3}, {:.3}) N, heel force ({:.3}, {:.3}) N, CoP {:.4} m in [{:.4}, {:.4}]",
        reactions.toe.x,
        reactions.toe.y,
        reactions.heel.x,
        reactions.heel.y,
        reactions.cop,
        dsp_support.lo,
        dsp_support.hi
    )?;
    if let Some(s) = strike {
        writeln!(o)?;
        writeln!(o, "## Heel strike from mid stride at 0.2 m/s heel speed (plastic, unilateral)")?;
        writeln!(
            o,
            "- impulse ({:.4}, {:.4}) N s, kinetic energy lost {:.5} J, rear foot held flat: {}",
            s.impact.impulse.x, s.impact.impulse.y, s.impact.energy_lost, s.impact.rear_foot_held
        )?;
    }
    Ok(())
}

fn fmt_vec<const N: usize>(v: &SVector<f64, N>) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}
