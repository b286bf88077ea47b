//! The full trace of a run as CSV: one row per control sample.

use biped_core::Phase;
use biped_sim::Sample;
use std::io::{self, Write};

/// Column names, in order (documented in docs/metrics.md, "Trace").
#[must_use]
pub fn trace_header() -> Vec<String> {
    let mut h: Vec<String> = ["t", "phase", "stance"].map(String::from).to_vec();
    let group = |h: &mut Vec<String>, name: &str, n: usize| h.extend((0..n).map(|i| format!("{name}{i}")));
    group(&mut h, "q", 7);
    group(&mut h, "qd", 7);
    group(&mut h, "q_des", 6);
    group(&mut h, "e", 6);
    group(&mut h, "s", 6);
    group(&mut h, "eta", 6);
    group(&mut h, "gain", 6);
    group(&mut h, "tau_cmd", 6);
    group(&mut h, "tau", 6);
    h.extend(
        [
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
        ]
        .map(String::from),
    );
    h
}

/// Writes samples as CSV rows (shortest round-trip floats), header first.
#[derive(Debug)]
pub struct TraceWriter<W: Write> {
    out: W,
    line: String,
}

impl<W: Write> TraceWriter<W> {
    /// Writes the header.
    pub fn new(mut out: W) -> io::Result<Self> {
        writeln!(out, "{}", trace_header().join(","))?;
        Ok(TraceWriter { out, line: String::with_capacity(2048) })
    }

    /// Writes one sample.
    pub fn push(&mut self, s: &Sample) -> io::Result<()> {
        use std::fmt::Write as _;
        let l = &mut self.line;
        l.clear();
        let phase = match s.phase {
            Phase::Ssp => "ssp",
            Phase::Dsp => "dsp",
        };
        let _ = write!(l, "{},{phase},{}", s.t, format!("{:?}", s.stance).to_lowercase());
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
        ];
        for v in
            s.q.iter()
                .chain(&s.qd)
                .chain(&s.desired)
                .chain(&s.error)
                .chain(&s.s)
                .chain(&s.eta)
                .chain(&s.gain)
                .chain(&s.command)
                .chain(&s.torque)
                .chain(&scalars)
        {
            let _ = write!(l, ",{v}");
        }
        writeln!(self.out, "{l}")
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
