//! The aggregated output set and its exact defuzzification (see [`Aggregate`]).

use crate::engine::{Defuzzifier, Implication};
use crate::membership::Membership;
use crate::variable::LinguisticVariable;
use crate::{MAX_BREAKPOINTS, MAX_OUTPUT_SETS};

/// The output universe and sets of an engine, preprocessed for the hot path.
#[derive(Debug, Clone)]
pub(crate) struct OutputSpace {
    lo: f64,
    hi: f64,
    sets: Vec<Membership>,
    /// sup of each set's μ over `[lo, hi]`.
    peaks: Vec<f64>,
    implication: Implication,
}

impl OutputSpace {
    pub(crate) fn new(output: &LinguisticVariable, implication: Implication) -> Self {
        let (lo, hi) = output.universe();
        let sets: Vec<Membership> = output.sets().iter().map(|s| *s.membership()).collect();
        let peaks = sets.iter().map(|m| m.peak_on(lo, hi)).collect();
        Self { lo, hi, sets, peaks, implication }
    }
}

/// One straight piece of the aggregated output set: μ goes linearly from
/// `mu0` at `x0` to `mu1` at `x1` (`x0 ≤ x1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Left end.
    pub x0: f64,
    /// Right end.
    pub x1: f64,
    /// μ at the left end.
    pub mu0: f64,
    /// μ at the right end.
    pub mu1: f64,
}

impl Piece {
    /// `∫ μ` over the piece.
    #[inline]
    #[must_use]
    pub fn area(&self) -> f64 {
        0.5 * (self.x1 - self.x0) * (self.mu0 + self.mu1)
    }

    /// `∫ (y − origin) μ(y) dy` over the piece.
    #[inline]
    #[must_use]
    pub fn moment_about(&self, origin: f64) -> f64 {
        let (u0, u1) = (self.x0 - origin, self.x1 - origin);
        (u1 - u0) / 6.0 * (self.mu0 * (2.0 * u0 + u1) + self.mu1 * (u0 + 2.0 * u1))
    }

    /// The `u ∈ [0, x1 − x0]` with `∫_{x0}^{x0+u} μ = target`, for
    /// `0 ≤ target ≤ area`.
    fn abscissa_of_area(&self, target: f64) -> f64 {
        let h = self.x1 - self.x0;
        if h <= 0.0 || target <= 0.0 {
            return 0.0;
        }
        // m0 u + s u²/2 = target with s = (m1 − m0)/h; the rationalised root
        // 2 t / (m0 + sqrt(m0² + 2 s t)) is stable for either sign of s.
        let s = (self.mu1 - self.mu0) / h;
        let disc = (self.mu0 * self.mu0 + 2.0 * s * target).max(0.0);
        let den = self.mu0 + disc.sqrt();
        if den > 0.0 { (2.0 * target / den).clamp(0.0, h) } else { 0.0 }
    }
}

/// The aggregated output fuzzy set of one inference: `max_j imp(w_j, μ_j(y))`
/// on the output universe, where `w_j` is the largest firing strength among
/// the rules whose consequent is output set `j`.
///
/// Cheap to copy around (a reference and a fixed-size array); every method is
/// allocation-free.
///
/// # Exact integration
///
/// Every output membership function is continuous and piecewise linear, and
/// both implications keep it so: `w · μ_B` has the kinks of `μ_B`, and
/// `min(w, μ_B)` adds at most two kinks where a sloped edge of `μ_B` crosses
/// the level `w`. The aggregate `max_j f_j` of those functions is therefore
/// continuous and piecewise linear too, with kinks at
///
/// 1. the universe ends and the kinks of every fired `f_j` (set breakpoints
///    and clip points) — call the intervals between them *elementary*: on each
///    one every `f_j` is a single straight segment;
/// 2. inside an elementary interval, the crossings where one segment overtakes
///    the current maximum: the max of straight segments is their (convex)
///    upper envelope, walked from left to right by always jumping to the
///    earliest crossing of a steeper segment.
///
/// [`Aggregate::for_each_piece`] emits the resulting straight pieces, and the
/// defuzzifiers integrate each piece in closed form: for a linear μ from
/// `(x₀, m₀)` to `(x₁, m₁)`, with `h = x₁ − x₀`,
/// `∫ μ = h (m₀ + m₁) / 2` and `∫ y μ = h/6 · (m₀ (2x₀ + x₁) + m₁ (x₀ + 2x₁))`.
/// The only error left is floating-point rounding; there is no sampling.
#[derive(Debug, Clone, Copy)]
pub struct Aggregate<'e> {
    space: &'e OutputSpace,
    strengths: [f64; MAX_OUTPUT_SETS],
}

impl<'e> Aggregate<'e> {
    pub(crate) fn new(space: &'e OutputSpace, strengths: [f64; MAX_OUTPUT_SETS]) -> Self {
        Self { space, strengths }
    }

    /// Per output set (in the output variable's order), the strength `w_j`
    /// with which it is implied.
    #[must_use]
    pub fn strengths(&self) -> &[f64] {
        &self.strengths[..self.space.sets.len()]
    }

    /// Whether any rule fired (some `w_j > 0`). When none did, every
    /// defuzzifier returns `None`.
    #[must_use]
    pub fn fired(&self) -> bool {
        self.strengths().iter().any(|&w| w > 0.0)
    }

    /// The output universe `(lo, hi)`.
    #[must_use]
    pub fn universe(&self) -> (f64, f64) {
        (self.space.lo, self.space.hi)
    }

    /// The aggregated membership μ(y); 0 outside the universe and for NaN.
    #[must_use]
    pub fn mu(&self, y: f64) -> f64 {
        if !(y >= self.space.lo && y <= self.space.hi) {
            return 0.0;
        }
        let imp = self.space.implication;
        self.space
            .sets
            .iter()
            .zip(self.strengths())
            .filter(|&(_, &w)| w > 0.0)
            .fold(0.0, |acc, (m, &w)| acc.max(imp.apply(w, m.mu(y))))
    }

    /// The largest value of μ over the universe (0 when nothing fired).
    #[must_use]
    pub fn height(&self) -> f64 {
        let imp = self.space.implication;
        self.space.peaks.iter().zip(self.strengths()).fold(0.0, |acc, (&p, &w)| acc.max(imp.apply(w, p)))
    }

    /// Calls `f` with the straight pieces of μ, left to right. The pieces
    /// tile the universe contiguously (`x1` of one is `x0` of the next) and
    /// μ is exactly linear on each; some may have zero length. Nothing is
    /// emitted when no rule fired.
    pub fn for_each_piece(&self, mut f: impl FnMut(Piece)) {
        let sp = self.space;
        let (lo, hi) = (sp.lo, sp.hi);

        let mut active = [0_usize; MAX_OUTPUT_SETS];
        let mut k = 0;
        for (j, &w) in self.strengths().iter().enumerate() {
            if w > 0.0 {
                active[k] = j;
                k += 1;
            }
        }
        if k == 0 {
            return;
        }

        // 1. Kinks of every implied set, inside the open universe.
        let mut bp = [0.0_f64; MAX_BREAKPOINTS];
        bp[0] = lo;
        bp[1] = hi;
        let mut nb = 2;
        let mut push = |x: f64, bp: &mut [f64; MAX_BREAKPOINTS]| {
            if x > lo && x < hi {
                bp[nb] = x;
                nb += 1;
            }
        };
        for &j in &active[..k] {
            let m = &sp.sets[j];
            let (p, n) = m.breakpoints();
            for &x in &p[..n] {
                push(x, &mut bp);
            }
            let w = self.strengths[j];
            if sp.implication == Implication::Min && w < 1.0 {
                let (p, n) = m.level_points(w);
                for &x in &p[..n] {
                    push(x, &mut bp);
                }
            }
        }
        let bp = &mut bp[..nb];
        bp.sort_unstable_by(f64::total_cmp);

        // 2. Upper envelope of straight segments on each elementary interval.
        // Values of the implied sets at the current left end; each interval's
        // right-end values become the next interval's left-end values, so
        // adjacent pieces share their common vertex bit for bit.
        let value = |q: usize, x: f64| {
            let j = active[q];
            sp.implication.apply(self.strengths[j], sp.sets[j].mu(x))
        };
        let mut left = [0.0_f64; MAX_OUTPUT_SETS];
        let mut right = [0.0_f64; MAX_OUTPUT_SETS];
        for (q, v) in left[..k].iter_mut().enumerate() {
            *v = value(q, lo);
        }
        for pair in bp.windows(2) {
            let (x0, x1) = (pair[0], pair[1]);
            if x1 <= x0 {
                continue;
            }
            for (q, v) in right[..k].iter_mut().enumerate() {
                *v = value(q, x1);
            }
            envelope(x0, x1, &left[..k], &right[..k], &mut f);
            left[..k].copy_from_slice(&right[..k]);
        }
    }

    /// `∫ μ(y) dy` over the universe, exactly.
    #[must_use]
    pub fn area(&self) -> f64 {
        let mut a = 0.0;
        self.for_each_piece(|p| a += p.area());
        a
    }

    /// Exact centroid `∫ y μ / ∫ μ`; `None` when the area is 0.
    #[must_use]
    pub fn centroid(&self) -> Option<f64> {
        let lo = self.space.lo;
        let (mut a, mut m) = (0.0, 0.0);
        self.for_each_piece(|p| {
            a += p.area();
            m += p.moment_about(lo);
        });
        (a > 0.0).then(|| (lo + m / a).clamp(lo, self.space.hi))
    }

    /// Exact bisector of area (see [`Defuzzifier::Bisector`]); `None` when the
    /// area is 0.
    #[must_use]
    pub fn bisector(&self) -> Option<f64> {
        let total = self.area();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let half = 0.5 * total;
        let mut cum = 0.0;
        // Leftmost and rightmost abscissae with cumulative area = half.
        let (mut y_left, mut y_right) = (None, None);
        self.for_each_piece(|p| {
            let a = p.area();
            if a <= 0.0 {
                return;
            }
            let after = cum + a;
            if y_left.is_none() && after >= half {
                y_left = Some(p.x0 + p.abscissa_of_area(half - cum));
            }
            if cum <= half && after > half {
                y_right = Some(p.x0 + p.abscissa_of_area(half - cum));
            }
            cum = after;
        });
        let (lo, hi) = (self.space.lo, self.space.hi);
        let y = match (y_left, y_right) {
            (Some(l), Some(r)) => 0.5 * (l + r),
            (Some(y), None) | (None, Some(y)) => y,
            (None, None) => return None,
        };
        Some(y.clamp(lo, hi))
    }

    /// Mean of maximum (see [`Defuzzifier::MeanOfMaximum`]); `None` when
    /// nothing fired.
    #[must_use]
    pub fn mean_of_maximum(&self) -> Option<f64> {
        let height = self.height();
        if height.is_nan() || height <= 0.0 {
            return None;
        }
        let (lo, hi) = (self.space.lo, self.space.hi);
        let tol_mu = 1e-12 * height;
        let tol_x = 1e-12 * (hi - lo);
        let level = height - tol_mu;
        let (mut plateau_len, mut plateau_moment) = (0.0, 0.0);
        let (mut point_sum, mut point_count, mut last_point) = (0.0, 0_u32, f64::NAN);
        self.for_each_piece(|p| {
            let (top0, top1) = (p.mu0 >= level, p.mu1 >= level);
            let len = p.x1 - p.x0;
            if top0 && top1 && len > 0.0 {
                plateau_len += len;
                plateau_moment += len * 0.5 * ((p.x0 - lo) + (p.x1 - lo));
            }
            for (top, x) in [(top0, p.x0), (top1, p.x1)] {
                if top && (last_point.is_nan() || (x - last_point).abs() > tol_x) {
                    point_sum += x - lo;
                    point_count += 1;
                    last_point = x;
                }
            }
        });
        let y = if plateau_len > tol_x {
            lo + plateau_moment / plateau_len
        } else if point_count > 0 {
            lo + point_sum / f64::from(point_count)
        } else {
            return None;
        };
        Some(y.clamp(lo, hi))
    }

    /// Defuzzifies with `method`; `None` when nothing fired.
    #[must_use]
    pub fn defuzzify(&self, method: Defuzzifier) -> Option<f64> {
        match method {
            Defuzzifier::Centroid => self.centroid(),
            Defuzzifier::Bisector => self.bisector(),
            Defuzzifier::MeanOfMaximum => self.mean_of_maximum(),
        }
    }
}

/// Emits the upper envelope of the straight segments `τ ↦ l[q] + (r[q] − l[q]) τ`,
/// `τ ∈ [0, 1]`, mapped onto `[x0, x1]`.
///
/// The envelope of lines is convex, so walking left to right the active line
/// is only ever replaced by a steeper one: start with the highest line at
/// τ = 0 (ties: the steepest), then repeatedly jump to the steeper line whose
/// crossing with the active one comes first. At most `l.len()` jumps.
fn envelope(x0: f64, x1: f64, l: &[f64], r: &[f64], f: &mut impl FnMut(Piece)) {
    let k = l.len();
    let mut cur = 0;
    for q in 1..k {
        if l[q] > l[cur] || (l[q] == l[cur] && r[q] > r[cur]) {
            cur = q;
        }
    }
    let width = x1 - x0;
    let (mut t, mut x_start, mut v_start) = (0.0_f64, x0, l[cur]);
    loop {
        let slope = r[cur] - l[cur];
        let mut next = None;
        let (mut t_next, mut slope_next) = (1.0_f64, slope);
        for q in 0..k {
            let s = r[q] - l[q];
            if s > slope {
                // l[q] + s τ = l[cur] + slope τ; not before the current τ.
                let tq = ((l[cur] - l[q]) / (s - slope)).max(t);
                if tq < 1.0 && (next.is_none() || tq < t_next || (tq == t_next && s > slope_next)) {
                    next = Some(q);
                    t_next = tq;
                    slope_next = s;
                }
            }
        }
        match next {
            None => {
                f(Piece { x0: x_start, x1, mu0: v_start, mu1: r[cur] });
                return;
            }
            Some(q) => {
                let x_switch = x0 + t_next * width;
                let v_switch = l[cur] + slope * t_next;
                f(Piece { x0: x_start, x1: x_switch, mu0: v_start, mu1: v_switch });
                cur = q;
                t = t_next;
                x_start = x_switch;
                v_start = v_switch;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pieces(l: &[f64], r: &[f64]) -> Vec<Piece> {
        let mut out = Vec::new();
        envelope(0.0, 1.0, l, r, &mut |p| out.push(p));
        out
    }

    #[test]
    fn envelope_of_two_crossing_lines() {
        // 1 − τ and τ cross at τ = 1/2, value 1/2.
        let p = pieces(&[1.0, 0.0], &[0.0, 1.0]);
        assert_eq!(p.len(), 2);
        assert_eq!(p[0], Piece { x0: 0.0, x1: 0.5, mu0: 1.0, mu1: 0.5 });
        assert_eq!(p[1], Piece { x0: 0.5, x1: 1.0, mu0: 0.5, mu1: 1.0 });
    }

    #[test]
    fn envelope_skips_dominated_lines() {
        // 0.2 flat is below max(1 − τ, τ) everywhere (min 0.5).
        let p = pieces(&[1.0, 0.2, 0.0], &[0.0, 0.2, 1.0]);
        assert_eq!(p.len(), 2);
        // A flat 0.7 line cuts the V: pieces 1−τ on [0, .3], 0.7 on [.3, .7], τ on [.7, 1].
        let p = pieces(&[1.0, 0.7, 0.0], &[0.0, 0.7, 1.0]);
        assert_eq!(p.len(), 3);
        assert!((p[0].x1 - 0.3).abs() < 1e-15 && (p[1].x1 - 0.7).abs() < 1e-15);
        assert!((p[1].mu0 - 0.7).abs() < 1e-15 && (p[1].mu1 - 0.7).abs() < 1e-15);
    }

    #[test]
    fn envelope_tie_starts_with_steepest() {
        let p = pieces(&[0.0, 0.0], &[0.5, 1.0]);
        assert_eq!(p, vec![Piece { x0: 0.0, x1: 1.0, mu0: 0.0, mu1: 1.0 }]);
    }

    #[test]
    fn piece_integrals() {
        let p = Piece { x0: 1.0, x1: 3.0, mu0: 0.0, mu1: 1.0 };
        assert!((p.area() - 1.0).abs() < 1e-15);
        // ∫_1^3 y (y−1)/2 dy = [y³/6 − y²/4]_1^3 = (4.5 − 2.25) − (1/6 − 1/4) = 7/3.
        assert!((p.moment_about(0.0) - 7.0 / 3.0).abs() < 1e-14);
        // ∫_1^{1+u} (y−1)/2 = u²/4 = 1/2 → u = √2.
        assert!((p.abscissa_of_area(0.5) - 2f64.sqrt()).abs() < 1e-15);
        let q = Piece { x0: 0.0, x1: 2.0, mu0: 1.0, mu1: 0.0 };
        // ∫_0^u (1 − y/2) = u − u²/4 = 1/2 → u = 2 − √2.
        assert!((q.abscissa_of_area(0.5) - (2.0 - 2f64.sqrt())).abs() < 1e-15);
        let flat = Piece { x0: 0.0, x1: 4.0, mu0: 0.5, mu1: 0.5 };
        assert!((flat.abscissa_of_area(1.0) - 2.0).abs() < 1e-15);
    }
}
