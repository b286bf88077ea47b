//! Axis ranges and "nice" 1-2-5 ticks with noise-free labels.

/// Tick positions along one axis and their labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Distance between neighbouring ticks (`m·10^e`, `m` ∈ {1, 2, 5}); 0 if there are none.
    pub step: f64,
    /// Tick positions, ascending, all inside the range asked for.
    pub values: Vec<f64>,
    /// One label per value: fixed decimals implied by `step`, or scientific
    /// notation (`2e-6`) for magnitudes below 1e-3 or from 1e6 up.
    pub labels: Vec<String>,
}

/// The data range `lo..hi` widened by 5 % on each side, as an axis range.
///
/// The ends may come in either order. A degenerate range (all values equal)
/// is widened to ±10 % of its value (±1 around zero); a non-finite end gives
/// `(0, 1)`. Magnitudes are clamped to 1e300 so the span stays finite.
pub fn pad_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let (lo, hi) = (lo.min(hi).clamp(-1e300, 1e300), lo.max(hi).clamp(-1e300, 1e300));
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()) {
        let c = 0.5 * (lo + hi);
        let half = if c == 0.0 { 1.0 } else { 0.1 * c.abs() };
        return (c - half, c + half);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// `k·10^e` as the double nearest to that decimal (no accumulated noise).
fn decimal(k: i64, e: i32) -> f64 {
    if e >= 0 { k as f64 * 10f64.powi(e) } else { k as f64 / 10f64.powi(-e) }
}

/// Ticks at multiples of a 1-2-5 step inside `lo..=hi`, as close to six of
/// them as the step choice allows (always 4–8 for a non-degenerate range).
/// An empty or non-finite range gives no ticks.
pub fn nice_ticks(lo: f64, hi: f64) -> Ticks {
    let none = Ticks { step: 0.0, values: Vec::new(), labels: Vec::new() };
    let span = hi - lo;
    if !(lo.is_finite() && hi.is_finite() && span > 0.0 && span.is_finite()) {
        return none;
    }
    let e0 = (span.log10().floor() as i32).clamp(-300, 300);
    // (score, exponent, mantissa, first index, last index)
    let mut best: Option<(f64, i32, i64, i64, i64)> = None;
    for e in (e0 - 2)..=(e0 + 1) {
        for m in [1_i64, 2, 5] {
            let step = decimal(m, e);
            if !(step > 0.0 && step.is_finite()) {
                continue;
            }
            let (i0, i1) = ((lo / step).ceil(), (hi / step).floor());
            let count = i1 - i0 + 1.0;
            if !(1.0..=50.0).contains(&count) {
                continue;
            }
            let score = (count - 6.0).abs();
            // `<=`: on a tie the later, larger step (fewer ticks) wins.
            if best.is_none_or(|b| score <= b.0) {
                best = Some((score, e, m, i0 as i64, i1 as i64));
            }
        }
    }
    let Some((_, e, m, i0, i1)) = best else { return none };
    let values: Vec<f64> = (i0..=i1).map(|i| decimal(i * m, e)).filter(|v| (lo..=hi).contains(v)).collect();
    let max_abs = values.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let scientific = max_abs >= 1e6 || (max_abs > 0.0 && max_abs < 1e-3);
    let decimals = usize::try_from(-e).unwrap_or(0);
    let labels = values
        .iter()
        .map(|&v| match (v == 0.0, scientific) {
            (true, true) => "0".to_string(),
            (false, true) => format!("{v:e}"),
            // `+ 0.0` turns -0 into 0.
            (_, false) => format!("{:.decimals$}", v + 0.0),
        })
        .collect();
    Ticks { step: decimal(m, e), values, labels }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_clean() {
        let t = nice_ticks(0.0, 1.0);
        assert_eq!(t.labels, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let t = nice_ticks(0.25, 0.35);
        assert!(t.labels.contains(&"0.30".to_string()), "{:?}", t.labels);
        let t = nice_ticks(1e-6, 5e-6);
        assert_eq!(t.labels, ["1e-6", "2e-6", "3e-6", "4e-6", "5e-6"]);
        let t = nice_ticks(0.0, 3e7);
        assert_eq!(t.labels[1], "5e6");
    }

    #[test]
    fn degenerate_inputs() {
        assert_eq!(pad_range(100.0, 100.0), (90.0, 110.0));
        assert_eq!(pad_range(0.0, 0.0), (-1.0, 1.0));
        assert_eq!(pad_range(f64::NAN, 1.0), (0.0, 1.0));
        assert_eq!(pad_range(2.0, 0.0), pad_range(0.0, 2.0));
        assert!(nice_ticks(1.0, 1.0).values.is_empty());
        assert!(nice_ticks(0.0, f64::INFINITY).values.is_empty());
        let (lo, hi) = pad_range(-f64::MAX, f64::MAX);
        assert!(!nice_ticks(lo, hi).values.is_empty());
        let (lo, hi) = pad_range(5e-320, 5e-320);
        let _ = nice_ticks(lo, hi);
    }
}
