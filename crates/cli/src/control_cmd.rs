//! `biped control eta`: the fuzzy regulator's control surface.

use anyhow::{Result, bail};
use biped_control::{ControllerParams, EtaRule, SlidingMode};
use serde_json::json;
use std::path::Path;

pub(crate) fn eta(path: &Path, s: &[f64], as_json: bool) -> Result<()> {
    let params: ControllerParams = biped_config::load(path)?;
    let ControllerParams::SlidingMode(p) = params else {
        bail!("{}: not a sliding-mode controller, it has no η rule", path.display());
    };
    let EtaRule::Fuzzy { normalize, .. } = &p.eta_rule else {
        bail!("{}: the η rule is `constant`, not `fuzzy`", path.display());
    };
    let normalize = *normalize;
    if let Some(bad) = s.iter().find(|x| !x.is_finite()) {
        bail!("--s: {bad} is not a finite number");
    }
    let c = SlidingMode::<1>::new(&p)?;
    let rows: Vec<(f64, f64)> = s.iter().map(|&x| (x, c.fuzzy_eta(x).unwrap_or(f64::NAN))).collect();
    if as_json {
        let v: Vec<_> = rows.iter().map(|(x, e)| json!({"s_over_phi": x, "eta_hat": e})).collect();
        println!("{}", serde_json::to_string_pretty(&json!({"normalized": normalize, "values": v}))?);
    } else {
        println!(
            "# η̂(s) of {} ({}normalised; η = η_max · η̂)",
            path.display(),
            if normalize { "" } else { "not " }
        );
        println!("| s/φ | η̂ |");
        println!("|---:|---:|");
        for (x, e) in rows {
            println!("| {x} | {e:.6} |");
        }
    }
    Ok(())
}
