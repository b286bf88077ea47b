//! The full trace of a run as CSV: one row per control period.
//!
//! Every column means one thing in every phase (docs/metrics.md, "Trace"):
//! coordinates by name (`phi1, theta1..theta5, theta0`), their rates
//! `d_<coordinate>`, the controller's desired values, errors, sliding
//! variables, `η` and gains `des_`, `e_`, `s_`, `eta_`, `gain_<coordinate>`
//! (empty where the coordinate is not one of the phase's: `phi1` in the
//! SSP, `theta4`/`theta5` for the DSP controller), commanded and applied
//! torques `tau_cmd1..`, `tau1..` by motor, then the contact columns.

use biped_core::Phase;
use biped_model::{Coordinate, Motor};
use biped_sim::{Sample, Signal};
use std::io::{self, Write};

const CONTACT: [&str; 11] = [
    "zmp_plan",
    "zmp",
    "cop",
    "support_lo",
    "support_hi",
    "rear_fx",
    "rear_fz",
    "front_fx",
    "front_fz",
    "friction",
    "penetration",
];

const SIGNALS: [(&str, Signal); 5] = [
    ("des_", Signal::Desired),
    ("e_", Signal::Error),
    ("s_", Signal::Sliding),
    ("eta_", Signal::Eta),
    ("gain_", Signal::Gain),
];

/// Column names, in order (documented in docs/metrics.md, "Trace").
#[must_use]
pub fn trace_header() -> Vec<String> {
    let mut h: Vec<String> = ["t", "phase", "stance", "event"].map(String::from).to_vec();
    let names = || Coordinate::ALL.iter().map(|c| c.name());
    h.extend(names().map(String::from));
    h.extend(names().map(|n| format!("d_{n}")));
    for (prefix, _) in SIGNALS {
        h.extend(names().map(|n| format!("{prefix}{n}")));
    }
    h.extend(Motor::ALL.iter().map(|m| format!("tau_cmd{}", &m.name()[3..])));
    h.extend(Motor::ALL.iter().map(|m| m.name().to_string()));
    h.extend(CONTACT.map(String::from));
    h.extend(LAYER.map(String::from));
    h.push(GUARD.into());
    h.extend(SWING.map(String::from));
    h
}

/// The swing ankle's columns (empty in a double support; the reference's
/// also where the reference is in a double support): the real robot's and
/// the reference's `[x, z]` \[m\].
const SWING: [&str; 4] = ["swing_ankle_x", "swing_ankle_z", "des_swing_ankle_x", "des_swing_ankle_z"];

/// The support guard's column (empty without `settings.guard`): its
/// change of the commanded motor torques `|u − u_c|` [N·m].
const GUARD: &str = "guard_dtau";

/// The push-response layer's columns (empty without `settings.replan`):
/// the hip-force estimate and the force the plan accounts for \[N\], and the
/// scale estimate `â` (empty unless `identify: force_and_scale`).
const LAYER: [&str; 4] = ["layer_fx_est", "layer_fz_est", "layer_fx_plan", "layer_scale_est"];

/// Writes samples as CSV rows (shortest round-trip floats, empty where a
/// value does not exist in the phase), header first.
#[derive(Debug)]
pub struct TraceWriter<W: Write> {
    out: W,
    line: String,
    /// Keep every `every`-th sample (and every sample with an event).
    every: usize,
    /// Samples pushed so far.
    seen: usize,
}

impl<W: Write> TraceWriter<W> {
    /// Writes the header.
    pub fn new(mut out: W) -> io::Result<Self> {
        writeln!(out, "{}", trace_header().join(","))?;
        Ok(TraceWriter { out, line: String::with_capacity(4096), every: 1, seen: 0 })
    }

    /// Keeps only samples `0, n, 2n, …` of those pushed, and every sample
    /// that carries a contact event (`n ≥ 1`; 1, the default, keeps all):
    /// an `n` times smaller trace whose rows are the full trace's rows,
    /// byte for byte.
    #[must_use]
    pub fn every(mut self, n: usize) -> Self {
        self.every = n.max(1);
        self
    }

    /// Writes one sample (or skips it, see [`TraceWriter::every`]).
    pub fn push(&mut self, s: &Sample) -> io::Result<()> {
        use std::fmt::Write as _;
        let index = self.seen;
        self.seen += 1;
        if !index.is_multiple_of(self.every) && s.event.is_none() {
            return Ok(());
        }
        let l = &mut self.line;
        l.clear();
        let phase = match s.phase {
            Phase::Ssp => "ssp",
            Phase::Dsp => "dsp",
        };
        let event = s.event.map_or("", |e| e.name());
        let _ = write!(l, "{},{phase},{},{event}", s.t, format!("{:?}", s.stance).to_lowercase());
        let mut cell = |v: Option<f64>| {
            let _ = match v {
                Some(v) => write!(l, ",{v}"),
                None => write!(l, ","),
            };
        };
        for c in Coordinate::ALL {
            cell(s.state.get(c).map(|x| x.0));
        }
        for c in Coordinate::ALL {
            cell(s.state.get(c).map(|x| x.1));
        }
        for (_, which) in SIGNALS {
            for c in Coordinate::ALL {
                cell(s.control.get(which, c));
            }
        }
        let c = &s.contact;
        let scalars = [
            s.zmp_plan,
            c.zmp,
            c.cop,
            c.support[0],
            c.support[1],
            c.rear[0],
            c.rear[1],
            c.front[0],
            c.front[1],
            c.friction,
            s.penetration,
        ];
        for v in s.command.iter().chain(&s.torque).chain(&scalars) {
            cell(Some(*v));
        }
        let layer = s.layer.map(|x| [Some(x.estimate[0]), Some(x.estimate[1]), Some(x.planned), x.scale]);
        for i in 0..LAYER.len() {
            cell(layer.and_then(|v| v[i]));
        }
        cell(s.guard);
        for a in [s.swing_ankle, s.swing_ankle_plan] {
            cell(a.map(|a| a[0]));
            cell(a.map(|a| a[1]));
        }
        writeln!(self.out, "{l}")
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
