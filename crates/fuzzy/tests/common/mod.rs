//! Helpers shared by the integration tests: an independent, naive re-implementation
//! of the inference (firing + max aggregation, sampled) and dense-grid integrals.

#![allow(dead_code)]

use biped_fuzzy::{AndOperator, Engine, Implication};

/// Per output set, the largest firing strength of the rules concluding it,
/// recomputed from the engine's public data.
pub(crate) fn reference_strengths<const N: usize>(engine: &Engine<N>, x: [f64; N]) -> Vec<f64> {
    let mut w = vec![0.0_f64; engine.output().sets().len()];
    for rule in engine.rules() {
        let mut s = 1.0_f64;
        for (i, clause) in rule.antecedent.iter().enumerate() {
            if let Some(set) = clause {
                let m = engine.inputs()[i].sets()[*set].mu(x[i]);
                s = match engine.config().and {
                    AndOperator::Min => s.min(m),
                    AndOperator::Product => s * m,
                };
            }
        }
        w[rule.consequent] = w[rule.consequent].max(s);
    }
    w
}

/// The aggregated output membership at `y`, by definition.
pub(crate) fn reference_mu<const N: usize>(engine: &Engine<N>, w: &[f64], y: f64) -> f64 {
    let mut best = 0.0_f64;
    for (set, &wj) in engine.output().sets().iter().zip(w) {
        let m = set.mu(y);
        let v = match engine.config().implication {
            Implication::Min => wj.min(m),
            Implication::Product => wj * m,
        };
        best = best.max(v);
    }
    best
}

/// Dense-grid (composite trapezoid, `n` cells) area, centroid and bisector of
/// `f` on `[lo, hi]`; `None` when the sampled area is 0.
pub(crate) struct GridResult {
    pub(crate) area: f64,
    pub(crate) centroid: f64,
    pub(crate) bisector: f64,
}

pub(crate) fn grid(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> Option<GridResult> {
    let h = (hi - lo) / n as f64;
    let ys: Vec<f64> = (0..=n).map(|i| if i == n { hi } else { lo + i as f64 * h }).collect();
    let vs: Vec<f64> = ys.iter().map(|&y| f(y)).collect();
    let mut cum = Vec::with_capacity(n + 1);
    cum.push(0.0);
    let (mut area, mut moment) = (0.0, 0.0);
    for i in 0..n {
        area += 0.5 * h * (vs[i] + vs[i + 1]);
        // Trapezoid rule on y·f(y).
        moment += 0.5 * h * (ys[i] * vs[i] + ys[i + 1] * vs[i + 1]);
        cum.push(area);
    }
    if area <= 0.0 {
        return None;
    }
    let half = 0.5 * area;
    // Leftmost and rightmost crossing of the half area (linear in each cell).
    let cross = |i: usize| {
        let a = cum[i + 1] - cum[i];
        if a > 0.0 { ys[i] + h * ((half - cum[i]) / a).clamp(0.0, 1.0) } else { ys[i] }
    };
    let left = (0..n).find(|&i| cum[i + 1] >= half).map(cross).unwrap_or(hi);
    let right = (0..n).rev().find(|&i| cum[i] <= half && cum[i + 1] > half).map(cross).unwrap_or(lo);
    Some(GridResult { area, centroid: moment / area, bisector: 0.5 * (left + right) })
}
