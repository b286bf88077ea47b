//! Scenario files: robot + gait + controller + uncertainty + disturbances +
//! settings, each part inline or by file reference.

use crate::StudyError;
use biped_control::{AnyController, ControlError, Controller, ControllerParams};
use biped_core::{ParamError, Validate};
use biped_gait::{GaitParams, GaitPlan};
use biped_model::{Robot, RobotParams};
use biped_sim::{
    Disturbance, Metrics, Outcome, ReferenceTable, Sample, SimSettings, Simulation, Uncertainty,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A part of a scenario: a file (relative to the scenario file) or inline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source<T> {
    /// `file("../robot/paper.ron")`.
    File(PathBuf),
    /// `inline(...)`.
    Inline(T),
}

/// Where a scenario sits in the comparison study (`cargo xtask reproduce`
/// groups scenarios by these labels into a controllers × conditions table).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyTags {
    /// Controller label (a table row).
    pub controller: String,
    /// Condition label (a table column).
    pub condition: String,
}

/// A scenario as written in a file (parts may be file references).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name (used in tables and file names).
    pub name: String,
    /// One line on what it reproduces.
    #[serde(default)]
    pub description: String,
    /// Place in the comparison study, if any.
    #[serde(default)]
    pub study: Option<StudyTags>,
    /// Nominal robot (the controllers' model).
    pub robot: Source<RobotParams>,
    /// Gait.
    pub gait: Source<GaitParams>,
    /// Gait cycles to walk (default 1).
    #[serde(default = "one")]
    pub cycles: usize,
    /// Controller of both phases (or of the SSP if `dsp_controller` is set).
    pub controller: Source<ControllerParams>,
    /// A different controller for the double support.
    #[serde(default)]
    pub dsp_controller: Option<Source<ControllerParams>>,
    /// Errors of the real robot against the nominal one.
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// Pushes.
    #[serde(default)]
    pub disturbances: Vec<Disturbance>,
    /// Simulation settings (defaults for missing fields).
    #[serde(default)]
    pub settings: SimSettings,
    /// Disturbance-observer feedforward around both controllers (beyond
    /// the paper; default none).
    #[serde(default)]
    pub observer: Option<ObserverSettings>,
    /// Adaptation of one model scale around both controllers, inside the
    /// observer if both are set (beyond the paper; default none).
    #[serde(default)]
    pub adaptation: Option<AdaptationSettings>,
}

/// A generalized-momentum disturbance observer whose estimate is fed
/// forward (`biped_control::Compensated`, docs/control.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverSettings {
    /// Bandwidth `K_o` [1/s]: finite, `> 0`, at most `1 / settings.control_dt`.
    pub bandwidth: f64,
}

/// Adaptation of one model scale `â` (real dynamics `a·(M0, C0, G0)`),
/// shared by both phase controllers and carried across phase switches:
/// each is wrapped in `biped_control::Adaptive`, fed `â·terms`, with
/// `â̇ = −γ Yᵀs` on `s = ė + Λe`, projected onto `[min, max]`
/// (docs/control.md). With `observer` too the order is
/// `Compensated(Adaptive(controller))`: the observer outside, on the
/// nominal model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptationSettings {
    /// Adaptation gain `γ` [1/(N m rad)], in [0, 1e4].
    pub gain: f64,
    /// `Λ` of the adaptation's sliding variable [1/s], in [1e-3, 1e3].
    pub lambda: f64,
    /// `â` at the start of the run (1: the nominal model), in `[min, max]`.
    pub initial: f64,
    /// `a_min`, in [1e-3, 1e3].
    pub min: f64,
    /// `a_max`, in [1e-3, 1e3] and at least `min`.
    pub max: f64,
}

impl AdaptationSettings {
    fn law(&self) -> biped_control::ScaleAdaptation {
        biped_control::ScaleAdaptation {
            gain: self.gain,
            initial: self.initial,
            min: self.min,
            max: self.max,
        }
    }
}

impl Validate for AdaptationSettings {
    fn validate(&self) -> Result<(), ParamError> {
        let l = biped_control::bounds::LAMBDA;
        if !l.contains(self.lambda) {
            return Err(ParamError::new("lambda", self.lambda, l.text));
        }
        self.law().validate()
    }
}

fn one() -> usize {
    1
}

/// A scenario with every part resolved (what sweeps modify and runs use).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// One line on what it reproduces.
    pub description: String,
    /// Place in the comparison study, if any.
    pub study: Option<StudyTags>,
    /// Nominal robot.
    pub robot: RobotParams,
    /// Gait.
    pub gait: GaitParams,
    /// Gait cycles.
    pub cycles: usize,
    /// Controller of both phases (or of the SSP if `dsp_controller` is set).
    pub controller: ControllerParams,
    /// A different controller for the double support.
    pub dsp_controller: Option<ControllerParams>,
    /// Errors of the real robot.
    pub uncertainty: Uncertainty,
    /// Pushes.
    pub disturbances: Vec<Disturbance>,
    /// Simulation settings.
    pub settings: SimSettings,
    /// Disturbance-observer feedforward around both controllers.
    #[serde(default)]
    pub observer: Option<ObserverSettings>,
    /// Adaptation of one model scale around both controllers.
    #[serde(default)]
    pub adaptation: Option<AdaptationSettings>,
}

/// What a run gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    /// Scenario name.
    pub scenario: String,
    /// How it ended.
    pub outcome: Outcome,
    /// What it measured.
    pub metrics: Metrics,
    /// The adapted model scale `â` at the end of the run (`adaptation`, or
    /// a Slotine–Li controller); `None` for a fixed model (left out of the
    /// JSON).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_scale: Option<f64>,
}

fn control_error(path: &Path, field: &str, e: ControlError) -> StudyError {
    let (f, value, allowed) = match &e {
        ControlError::InvalidGain { field, value, allowed } => {
            (field.clone(), value.to_string(), allowed.to_string())
        }
        ControlError::WrongLength { field, len, expected } => {
            (field.clone(), format!("{len} entries"), format!("{expected} entries"))
        }
        other => (String::new(), String::new(), other.to_string()),
    };
    let field = if f.is_empty() { field.to_owned() } else { format!("{field}.{f}") };
    invalid(path, ParamError { field, value, allowed })
}

fn model_error(path: &Path, parent: &str, e: biped_model::ModelError) -> StudyError {
    match e {
        biped_model::ModelError::InvalidParameter(p) => invalid(path, p.within(parent)),
        other => invalid(
            path,
            ParamError { field: parent.to_owned(), value: String::new(), allowed: other.to_string() },
        ),
    }
}

fn invalid(path: &Path, e: ParamError) -> StudyError {
    StudyError::Config(biped_config::ConfigError::Invalid {
        path: path.to_owned(),
        field: e.field,
        value: e.value,
        allowed: e.allowed,
    })
}

impl Validate for ScenarioFile {
    fn validate(&self) -> Result<(), ParamError> {
        if self.name.is_empty() || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_".contains(c)) {
            return Err(ParamError::new("name", format!("{:?}", self.name), "letters, digits, '-' or '_'"));
        }
        check_cycles(self.cycles)?;
        self.uncertainty.validate().map_err(|e| e.within("uncertainty"))?;
        for (i, d) in self.disturbances.iter().enumerate() {
            d.validate().map_err(|e| e.within(&format!("disturbances[{i}]")))?;
        }
        if let Some(a) = &self.adaptation {
            a.validate().map_err(|e| e.within("adaptation"))?;
        }
        self.settings.validate().map_err(|e| e.within("settings"))
    }
}

fn check_cycles(cycles: usize) -> Result<(), ParamError> {
    biped_core::check_range("cycles", cycles as f64, 1.0, crate::MAX_CYCLES as f64)
}

impl ScenarioFile {
    /// Reads and validates a scenario file (its references are not read).
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        Ok(biped_config::load(path)?)
    }

    /// Resolves the file references relative to `dir` (the scenario's folder).
    pub fn resolve(self, dir: &Path) -> Result<Scenario, StudyError> {
        fn get<T: serde::de::DeserializeOwned + Validate>(s: Source<T>, dir: &Path) -> Result<T, StudyError> {
            match s {
                Source::File(p) => Ok(biped_config::load(&dir.join(p))?),
                Source::Inline(t) => Ok(t),
            }
        }
        Ok(Scenario {
            name: self.name,
            description: self.description,
            study: self.study,
            robot: get(self.robot, dir)?,
            gait: get(self.gait, dir)?,
            cycles: self.cycles,
            controller: get(self.controller, dir)?,
            dsp_controller: self.dsp_controller.map(|c| get(c, dir)).transpose()?,
            uncertainty: self.uncertainty,
            disturbances: self.disturbances,
            settings: self.settings,
            observer: self.observer,
            adaptation: self.adaptation,
        })
    }
}

impl Scenario {
    /// Reads a scenario file and the files it references.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let dir = path.parent().unwrap_or(Path::new("."));
        ScenarioFile::load(path)?.resolve(dir)
    }

    /// The real robot (the nominal one with the uncertainty), after
    /// checking the settings and the uncertainty.
    fn real_robot(&self, path: &Path) -> Result<Robot, StudyError> {
        self.settings.validate().map_err(|e| invalid(path, e.within("settings")))?;
        self.uncertainty.validate().map_err(|e| invalid(path, e.within("uncertainty")))?;
        Robot::new(self.uncertainty.apply(&self.robot)).map_err(|e| model_error(path, "uncertainty", e))
    }

    /// The SSP and DSP controllers (fresh; an adaptive one's estimate
    /// shared by both).
    fn controllers(&self, path: &Path) -> Result<(AnyController<6>, AnyController<5>), StudyError> {
        let ssp = AnyController::new(&self.controller).map_err(|e| control_error(path, "controller", e))?;
        let (dsp, field) = match &self.dsp_controller {
            Some(c) => (c, "dsp_controller"),
            None => (&self.controller, "controller"),
        };
        let mut dsp = AnyController::new(dsp).map_err(|e| control_error(path, field, e))?;
        dsp.share_scale(&ssp);
        if self.adaptation.is_some() && (ssp.scale().is_some() || dsp.scale().is_some()) {
            // two estimates of one scale would multiply
            return Err(invalid(
                path,
                ParamError::new(
                    "adaptation",
                    "Some(..)",
                    "none with a controller that adapts its own scale (slotine_li)",
                ),
            ));
        }
        Ok((ssp, dsp))
    }

    /// Checks what a resolved scenario (e.g. a sweep case) needs before it
    /// is planned: the gait, `cycles` in `1..=MAX_CYCLES`, and the control
    /// samples of the run against [`crate::MAX_SAMPLES_PER_RUN`].
    fn check_size(&self, path: &Path) -> Result<(), StudyError> {
        self.gait.validate().map_err(|e| invalid(path, e.within("gait")))?;
        check_cycles(self.cycles).map_err(|e| invalid(path, e))?;
        self.settings.validate().map_err(|e| invalid(path, e.within("settings")))?;
        if let Some(a) = &self.adaptation {
            a.validate().map_err(|e| invalid(path, e.within("adaptation")))?;
        }
        if let Some(o) = &self.observer {
            // the sampled observer is stable for K_o dt ≤ 1
            biped_core::check_range("observer.bandwidth", o.bandwidth, 1e-6, 1.0 / self.settings.control_dt)
                .map_err(|e| invalid(path, e))?;
        }
        let samples = self.cycles as f64 * self.gait.cycle / self.settings.control_dt;
        biped_core::LimitExceeded::check(
            "control samples per run (cycles × gait.cycle / settings.control_dt)",
            samples,
            crate::MAX_SAMPLES_PER_RUN as u64,
            "biped_study::MAX_SAMPLES_PER_RUN",
            || "lower `cycles` (or `--cycles`) or raise `settings.control_dt`".into(),
        )
        .map_err(|limit| StudyError::Limit { path: path.to_owned(), limit })
    }

    /// Builds the robots, the plan and checks the controllers; `path` names
    /// the scenario in errors.
    pub fn prepare(&self, path: &Path) -> Result<Prepared, StudyError> {
        let nominal = Robot::new(self.robot).map_err(|e| model_error(path, "robot", e))?;
        let real = self.real_robot(path)?;
        self.check_size(path)?;
        let plan = GaitPlan::new(&nominal, &self.gait, self.cycles)
            .map_err(|e| StudyError::Plan { path: path.to_owned(), source: e })?;
        self.controllers(path)?;
        let table = Arc::new(
            ReferenceTable::new(&plan, self.settings.control_dt)
                .map_err(|e| StudyError::Sim { path: path.to_owned(), source: e })?,
        );
        Ok(Prepared {
            scenario: self.clone(),
            path: path.to_owned(),
            nominal,
            real,
            plan: Arc::new(plan),
            table,
        })
    }
}

/// A scenario ready to run (robots and plan built).
#[derive(Debug, Clone)]
pub struct Prepared {
    scenario: Scenario,
    path: PathBuf,
    nominal: Robot,
    real: Robot,
    plan: Arc<GaitPlan>,
    /// The plan at every control sample (shared by variants with the same plan).
    table: Arc<ReferenceTable>,
}

impl Prepared {
    /// The scenario.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The gait plan.
    #[must_use]
    pub fn plan(&self) -> &GaitPlan {
        &self.plan
    }

    /// A variant of this scenario (e.g. a sweep case): the plan and its
    /// table are shared when the variant has the same nominal robot, gait,
    /// cycles and control period, which makes many runs of one plan cheap.
    pub fn variant(&self, scenario: &Scenario) -> Result<Prepared, StudyError> {
        if !self.same_plan(scenario) {
            return scenario.prepare(&self.path);
        }
        scenario.check_size(&self.path)?;
        Ok(Prepared {
            scenario: scenario.clone(),
            real: scenario.real_robot(&self.path)?,
            path: self.path.clone(),
            nominal: self.nominal.clone(),
            plan: Arc::clone(&self.plan),
            table: Arc::clone(&self.table),
        })
    }

    /// Whether `scenario` has this one's plan (nominal robot, gait, cycles
    /// and control period), so that [`Prepared::variant`] shares it.
    #[must_use]
    pub fn same_plan(&self, scenario: &Scenario) -> bool {
        let s = &self.scenario;
        scenario.robot == s.robot
            && scenario.gait == s.gait
            && scenario.cycles == s.cycles
            && scenario.settings.control_dt.to_bits() == s.settings.control_dt.to_bits()
    }

    /// The nominal robot.
    #[must_use]
    pub fn nominal(&self) -> &Robot {
        &self.nominal
    }

    /// The real robot.
    #[must_use]
    pub fn real(&self) -> &Robot {
        &self.real
    }

    /// Runs it; `observe` sees every control sample.
    pub fn run(&self, observe: impl FnMut(&Sample)) -> Result<RunReport, StudyError> {
        let s = &self.scenario;
        let path = &self.path;
        let (ssp, dsp) = s.controllers(path)?;
        let sim = Simulation::new(&self.plan, &self.real, &self.nominal, s.settings, s.disturbances.clone())
            .and_then(|sim| sim.with_references(&self.table))
            .map_err(|e| StudyError::Sim { path: path.clone(), source: e })?;
        let (outcome, metrics, scale) = match s.adaptation {
            None => {
                // a Slotine–Li controller adapts its own estimate (shared by its phases)
                let scale = ssp.scale().cloned();
                let (o, m) = observed(path, s.observer, ssp, dsp, sim, observe)?;
                (o, m, scale)
            }
            Some(a) => {
                // one estimate per run, shared by both phases
                let (law, scale) = (a.law(), a.law().scale());
                let lambda = biped_control::PerJoint::All(a.lambda);
                let wrap = |e| control_error(path, "adaptation", e);
                let ssp = biped_control::Adaptive::new(ssp, &law, &lambda, scale.clone()).map_err(wrap)?;
                let dsp = biped_control::Adaptive::new(dsp, &law, &lambda, scale.clone()).map_err(wrap)?;
                let (o, m) = observed(path, s.observer, ssp, dsp, sim, observe)?;
                (o, m, Some(scale))
            }
        };
        let model_scale = scale.map(|h| h.get());
        Ok(RunReport { scenario: s.name.clone(), outcome, metrics, model_scale })
    }
}

/// Runs `ssp` and `dsp`, each in the disturbance observer if `observer` is set.
fn observed<S: Controller<6>, D: Controller<5>>(
    path: &Path,
    observer: Option<ObserverSettings>,
    ssp: S,
    dsp: D,
    sim: Simulation<'_>,
    observe: impl FnMut(&Sample),
) -> Result<(Outcome, Metrics), StudyError> {
    Ok(match observer {
        None => sim.run(ssp, dsp, observe),
        Some(o) => {
            let wrap = |e| control_error(path, "observer.bandwidth", e);
            let ssp = biped_control::Compensated::new(ssp, o.bandwidth).map_err(wrap)?;
            let dsp = biped_control::Compensated::new(dsp, o.bandwidth).map_err(wrap)?;
            sim.run(ssp, dsp, observe)
        }
    })
}
