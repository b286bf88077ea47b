//! `biped control eta`: the fuzzy regulator's control surface.

use crate::finite::{self, num};
use crate::io::{self, Input};
use anyhow::{Result, bail};
use biped_control::{ControllerParams, EtaRule, SlidingMode};
use serde_json::json;
use std::io::Write;
use std::path::Path;

pub(crate) fn eta(path: Option<&Path>, s: &[f64], as_json: bool, out: &mut dyn Write) -> Result<()> {
    let input = Input::new(path, &io::CONTROLLER);
    let label = input.label();
    let params: ControllerParams = input.load()?;
    let ControllerParams::SlidingMode(p) = params else {
        bail!("{label}: not a sliding-mode controller, it has no η rule");
    };
    let EtaRule::Fuzzy { normalize, .. } = &p.eta_rule else {
        bail!("{label}: the η rule is `constant`, not `fuzzy`");
    };
    let normalize = *normalize;
    if let Some(bad) = s.iter().find(|x| !x.is_finite()) {
        bail!("--s: {bad} is not a finite number");
    }
    let c = SlidingMode::<1>::new(&p)?;
    let rows: Vec<(f64, f64)> = s.iter().map(|&x| (x, c.fuzzy_eta(x).unwrap_or(f64::NAN))).collect();
    let v: Vec<_> = rows.iter().map(|&(x, e)| json!({"s_over_phi": num(x), "eta_hat": num(e)})).collect();
    let v = json!({"normalized": normalize, "values": v});
    finite::check("eta", &v)?;
    if as_json {
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        writeln!(
            out,
            "# η̂(s) of {label} ({}normalised; η = η_max · η̂)",
            if normalize { "" } else { "not " }
        )?;
        writeln!(out, "| s/φ | η̂ |")?;
        writeln!(out, "|---:|---:|")?;
        for (x, e) in rows {
            writeln!(out, "| {x} | {e:.6} |")?;
        }
    }
    Ok(())
}
