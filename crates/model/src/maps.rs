//! Phase maps: heel strike (SSP → DSP) and toe-off (DSP → SSP, legs swap),
//! with the plastic impact map.

use crate::chain::{Body, DspModel, Landmark, SspModel};
use crate::dsp::Vector7;
use crate::ik::SSP_ANGLE_CENTRES;
use biped_core::wrap_near;
use nalgebra::{DMatrix, DVector, SMatrix, Vector2, Vector6};
use std::f64::consts::PI;

/// Which contacts the heel-strike impact acts through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ImpactModel {
    /// Only the striking heel: project onto `A q̇⁺ = 0` (the rear foot may
    /// start to rotate about its toe).
    HeelOnly,
    /// The striking heel and the flat rear foot (`φ̇1⁺ = 0`).
    HeelAndRearFoot,
    /// `HeelOnly`, unless that would drive the rear heel into the ground
    /// (`φ̇1⁺ > 0`); then `HeelAndRearFoot`. The default.
    #[default]
    Unilateral,
}

/// Outcome of a plastic impact.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Impact {
    /// Impulse of the ground on the striking point (world frame) [N·s].
    pub impulse: Vector2<f64>,
    /// Kinetic energy before minus after \[J\] (never negative).
    pub energy_lost: f64,
    /// Whether the rear foot was held flat through the impact.
    pub rear_foot_held: bool,
}

/// The DSP state right after heel strike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeelStrike {
    /// DSP coordinates `[0, θ1..θ5, θ0]`.
    pub q: Vector7,
    /// Post-impact DSP velocities.
    pub qd: Vector7,
    /// The DSP origin: the rear toe's x \[m\].
    pub origin: f64,
    /// Where the front heel struck (the DSP constraint point).
    pub heel: Vector2<f64>,
    /// The impact.
    pub impact: Impact,
}

/// The SSP state right after toe-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToeOff {
    /// New SSP coordinates (the old front leg is now the stance leg).
    pub q: Vector6<f64>,
    /// New SSP velocities.
    pub qd: Vector6<f64>,
    /// New SSP origin: the new stance ankle's x \[m\].
    pub origin: f64,
    /// Angle of the new stance foot when it was put flat \[rad\] (0 if it
    /// was flat; the relabelling assumes it is).
    pub foot_angle_error: f64,
    /// Height of the new stance ankle above the ground when put down \[m\].
    pub ankle_height_error: f64,
    /// The front toe's landing impact, if the front foot was still rotating.
    pub impact: Option<Impact>,
    /// The DSP velocity after the landing impact, before relabelling.
    pub dsp_qd: Vector7,
}

/// Plastic impact: `q̇⁺ = q̇⁻ − M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹J q̇⁻`; returns `q̇⁺` and the
/// impulse `(JM⁻¹Jᵀ)⁻¹(−J q̇⁻)` per constraint row. `None` if `JM⁻¹Jᵀ` is singular.
pub fn plastic_impact<const N: usize>(
    m: &SMatrix<f64, N, N>,
    j: &DMatrix<f64>,
    qd: &SMatrix<f64, N, 1>,
) -> Option<(SMatrix<f64, N, 1>, DVector<f64>)> {
    let ch = biped_core::linalg::SmallCholesky::new(m)?;
    let k = j.nrows();
    let mut minv_jt = DMatrix::zeros(N, k);
    for r in 0..k {
        let col = SMatrix::<f64, N, 1>::from_fn(|i, _| j[(r, i)]);
        minv_jt.set_column(r, &ch.solve(&col));
    }
    let s = j * &minv_jt;
    let jv = j * DVector::from_column_slice(qd.as_slice());
    let impulse = s.lu().solve(&(-jv))?;
    let dq = &minv_jt * &impulse;
    let plus = qd + SMatrix::<f64, N, 1>::from_column_slice(dq.as_slice());
    Some((plus, impulse))
}

impl SspModel {
    /// Heel strike at the SSP state `(q, q̇)` with the stance ankle at
    /// `origin`: the same chain with `φ1 = 0` prepended and the origin moved
    /// to the stance toe; the velocities go through the plastic impact onto
    /// the heel constraint (`model` says which contacts take part).
    /// `dsp` must be the DSP chain with the same stance leg.
    #[must_use]
    pub fn heel_strike(
        &self,
        dsp: &DspModel,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        origin: f64,
        model: ImpactModel,
    ) -> Option<HeelStrike> {
        let q7 = Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { q[i - 1] });
        let qd7 = Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { qd[i - 1] });
        let toe = origin + self.stance_leg.foot.toe;
        let m = dsp.mass_matrix(&q7);
        let a = dsp.constraint_jacobian(&q7);
        let heel_rows = |hold: bool| {
            let mut j = DMatrix::zeros(if hold { 3 } else { 2 }, 7);
            for c in 0..7 {
                j[(0, c)] = a[(0, c)];
                j[(1, c)] = a[(1, c)];
            }
            if hold {
                j[(2, 0)] = 1.0;
            }
            j
        };
        let solve = |hold: bool| plastic_impact(&m, &heel_rows(hold), &qd7);
        let (plus, impulse, held) = match model {
            ImpactModel::HeelOnly => {
                let (p, i) = solve(false)?;
                (p, i, false)
            }
            ImpactModel::HeelAndRearFoot => {
                let (p, i) = solve(true)?;
                (p, i, true)
            }
            ImpactModel::Unilateral => {
                let (p, i) = solve(false)?;
                if p[0] > 0.0 {
                    let (p, i) = solve(true)?;
                    (p, i, true)
                } else {
                    (p, i, false)
                }
            }
        };
        let mut plus = plus;
        if held {
            // exact, not up to round-off: the rear foot stays flat
            plus[0] = 0.0;
        }
        let energy_lost = (dsp.kinetic_energy(&q7, &qd7) - dsp.kinetic_energy(&q7, &plus)).max(0.0);
        Some(HeelStrike {
            q: q7,
            qd: plus,
            origin: toe,
            heel: dsp.heel(&q7, toe),
            impact: Impact {
                impulse: Vector2::new(impulse[0], impulse[1]),
                energy_lost,
                rear_foot_held: held,
            },
        })
    }
}

/// The relabelling of MODEL.md (paper Eq. 30) from the six joint angles
/// `[θ1..θ5, θ0]` of one stance leg to the other's: `θ1' = π − θ5`,
/// `θ2' = −θ4`, `θ3' = 2π − θ3`, `θ4' = −θ2`, `θ5' = π − θ1`,
/// `θ0' = θ0 − θ3 − π`, each wrapped into the window of
/// [`SSP_ANGLE_CENTRES`]. It is its own inverse.
#[must_use]
pub fn relabel(theta: &Vector6<f64>) -> Vector6<f64> {
    let raw =
        [PI - theta[4], -theta[3], 2.0 * PI - theta[2], -theta[1], PI - theta[0], theta[5] - theta[2] - PI];
    Vector6::from_fn(|i, _| wrap_near(raw[i], SSP_ANGLE_CENTRES[i]))
}

/// The velocity part of [`relabel`] (its linear part).
#[must_use]
pub fn relabel_velocity(thetad: &Vector6<f64>) -> Vector6<f64> {
    Vector6::new(-thetad[4], -thetad[3], -thetad[2], -thetad[1], -thetad[0], thetad[5] - thetad[2])
}

/// The motor torques `[τ1..τ5, τ0]` of one stance leg's labelling in the
/// other's: the same physical torques, so that the power `τ·q̇` is kept
/// (`τ' = Rᵀ τ` with `R` the matrix of [`relabel_velocity`], an involution):
/// `τ1' = −τ5`, `τ2' = −τ4`, `τ3' = −τ3 − τ0`, `τ4' = −τ2`, `τ5' = −τ1`,
/// `τ0' = τ0`. It is its own inverse.
#[must_use]
pub fn relabel_torque(tau: &Vector6<f64>) -> Vector6<f64> {
    Vector6::new(-tau[4], -tau[3], -tau[2] - tau[5], -tau[1], -tau[0], tau[5])
}

/// How toe-off puts a front foot that is not exactly flat onto the ground
/// (the SSP assumes a flat stance foot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ToeOffProjection {
    /// The foot turns flat about its ankle joint; every other body keeps
    /// its absolute angle (the stance-ankle coordinate absorbs the foot
    /// angle). The body moves only by the ankle's height error. Default:
    /// a landing foot moves, not the robot.
    #[default]
    KeepBody,
    /// The joint angles are kept and the foot is declared flat: the whole
    /// robot turns by the foot-angle error about the ankle (the plain
    /// relabelling of Eq. 30).
    KeepJoints,
}

impl DspModel {
    /// Toe-off at the DSP state `(q, q̇)` with the rear toe at `origin`, with
    /// the default [`ToeOffProjection::KeepBody`] (see [`DspModel::toe_off_with`]).
    #[must_use]
    pub fn toe_off(&self, q: &Vector7, qd: &Vector7, origin: f64) -> Option<ToeOff> {
        self.toe_off_with(q, qd, origin, ToeOffProjection::KeepBody)
    }

    /// Toe-off at the DSP state `(q, q̇)` with the rear toe at `origin`: the
    /// front foot becomes the stance foot and the chain is re-rooted at its
    /// ankle. If the front foot is still rotating, its toe landing is a
    /// plastic impact onto `{heel fixed, α̇5 = 0}` first. A foot that is not
    /// flat is put flat by `projection`; its angle and ankle height at the
    /// switch are reported.
    #[must_use]
    pub fn toe_off_with(
        &self,
        q: &Vector7,
        qd: &Vector7,
        origin: f64,
        projection: ToeOffProjection,
    ) -> Option<ToeOff> {
        let foot = wrap_near(self.body_angle(Body::SwingFoot, q), 0.0);
        let alpha_dot = self.segment_angles(qd)[5];
        let mut qd_plus = *qd;
        let mut impact = None;
        if alpha_dot != 0.0 {
            let m = self.mass_matrix(q);
            let a = self.constraint_jacobian(q);
            let mut j = DMatrix::zeros(3, 7);
            for c in 0..7 {
                j[(0, c)] = a[(0, c)];
                j[(1, c)] = a[(1, c)];
                // α5 = φ1 + θ1 + … + θ5: ones on its ancestors.
                j[(2, c)] = if c <= 5 { 1.0 } else { 0.0 };
            }
            let (plus, imp) = plastic_impact(&m, &j, qd)?;
            impact = Some(Impact {
                impulse: Vector2::new(imp[0], imp[1]),
                energy_lost: (self.kinetic_energy(q, qd) - self.kinetic_energy(q, &plus)).max(0.0),
                rear_foot_held: false,
            });
            qd_plus = plus;
        }
        let theta = Vector6::from_fn(|i, _| q[i + 1]);
        let thetad = Vector6::from_fn(|i, _| qd_plus[i + 1]);
        let ankle = self.landmark(Landmark::SwingAnkle, q, origin);
        let mut q_ssp = relabel(&theta);
        if projection == ToeOffProjection::KeepBody {
            // the new stance shank's absolute angle is α4 + π = foot + π − θ5
            q_ssp[0] = wrap_near(q_ssp[0] + foot, SSP_ANGLE_CENTRES[0]);
        }
        Some(ToeOff {
            q: q_ssp,
            qd: relabel_velocity(&thetad),
            origin: ankle.x,
            foot_angle_error: foot,
            ankle_height_error: ankle.y,
            impact,
            dsp_qd: qd_plus,
        })
    }
}
