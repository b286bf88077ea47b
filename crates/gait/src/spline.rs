//! C² piecewise-quintic interpolation through break points.
//!
//! Each piece is the quintic Hermite polynomial fixed by value, velocity and
//! acceleration at both of its ends, so the curve is C² by construction and
//! every break point is met exactly. Where a break point's velocity or
//! acceleration is not prescribed, it is solved for so that the jerk (and,
//! with both free, the snap) is continuous there as well: with every
//! interior derivative free this is the clamped C⁴ quintic spline.

use nalgebra::{DMatrix, DVector};

/// A break point: time, value, and optionally prescribed velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    /// Time \[s\].
    pub t: f64,
    /// Value.
    pub y: f64,
    /// Prescribed velocity (required at the two ends).
    pub v: Option<f64>,
    /// Prescribed acceleration (required at the two ends).
    pub a: Option<f64>,
}

impl Knot {
    /// A knot with free derivatives.
    #[must_use]
    pub fn at(t: f64, y: f64) -> Self {
        Knot { t, y, v: None, a: None }
    }

    /// A knot with prescribed velocity and acceleration.
    #[must_use]
    pub fn clamped(t: f64, y: f64, v: f64, a: f64) -> Self {
        Knot { t, y, v: Some(v), a: Some(a) }
    }
}

/// Why a spline could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SplineError {
    /// Fewer than two knots.
    #[error("a spline needs at least two knots, got {0}")]
    TooFewKnots(usize),
    /// Knot times not strictly increasing.
    #[error("knot {index} at t = {t} s does not come after the previous one")]
    NotIncreasing {
        /// Index of the offending knot.
        index: usize,
        /// Its time.
        t: f64,
    },
    /// An end knot without velocity and acceleration.
    #[error("the end knots need a prescribed velocity and acceleration")]
    OpenEnd,
    /// A non-finite number in the knots.
    #[error("knot {0} holds a non-finite number")]
    NonFinite(usize),
    /// The continuity system is singular.
    #[error("the continuity conditions are singular")]
    Singular,
}

/// A quintic polynomial on `[t0, t0 + h]` in the local variable `s = t − t0`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    t0: f64,
    c: [f64; 6],
}

impl Piece {
    fn hermite(t0: f64, h: f64, y0: [f64; 3], y1: [f64; 3]) -> Self {
        let [p0, v0, a0] = y0;
        let [p1, v1, a1] = y1;
        let d = p1 - p0 - v0 * h - 0.5 * a0 * h * h;
        let dv = v1 - v0 - a0 * h;
        let da = a1 - a0;
        let (h2, h3) = (h * h, h * h * h);
        let c3 = (10.0 * d - 4.0 * dv * h + 0.5 * da * h2) / h3;
        let c4 = (-15.0 * d + 7.0 * dv * h - da * h2) / (h3 * h);
        let c5 = (6.0 * d - 3.0 * dv * h + 0.5 * da * h2) / (h3 * h2);
        Piece { t0, c: [p0, v0, 0.5 * a0, c3, c4, c5] }
    }

    /// Value and the first four derivatives at local time `s`.
    #[inline]
    fn derivatives(&self, s: f64) -> [f64; 5] {
        let c = &self.c;
        [
            c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5])))),
            c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5]))),
            2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5])),
            6.0 * c[3] + s * (24.0 * c[4] + s * 60.0 * c[5]),
            24.0 * c[4] + s * 120.0 * c[5],
        ]
    }
}

/// A C² piecewise-quintic curve.
#[derive(Debug, Clone, PartialEq)]
pub struct QuinticSpline {
    times: Vec<f64>,
    pieces: Vec<Piece>,
    /// `(y, v, a)` at every knot after solving.
    states: Vec<[f64; 3]>,
}

impl QuinticSpline {
    /// Interpolates the knots; free interior derivatives are chosen for
    /// continuity of jerk (and snap, where both are free).
    pub fn new(knots: &[Knot]) -> Result<Self, SplineError> {
        let n = knots.len();
        if n < 2 {
            return Err(SplineError::TooFewKnots(n));
        }
        for (i, k) in knots.iter().enumerate() {
            let finite = k.t.is_finite()
                && k.y.is_finite()
                && k.v.is_none_or(f64::is_finite)
                && k.a.is_none_or(f64::is_finite);
            if !finite {
                return Err(SplineError::NonFinite(i));
            }
            if i > 0 && k.t <= knots[i - 1].t {
                return Err(SplineError::NotIncreasing { index: i, t: k.t });
            }
        }
        let ends = [&knots[0], &knots[n - 1]];
        if ends.iter().any(|k| k.v.is_none() || k.a.is_none()) {
            return Err(SplineError::OpenEnd);
        }
        // Unknowns: the free (v, a) of interior knots.
        let mut slots = Vec::new(); // (knot, 0 = v / 1 = a)
        for (i, k) in knots.iter().enumerate().take(n - 1).skip(1) {
            if k.v.is_none() {
                slots.push((i, 0));
            }
            if k.a.is_none() {
                slots.push((i, 1));
            }
        }
        let m = slots.len();
        let build = |u: &DVector<f64>| -> Vec<[f64; 3]> {
            let mut st: Vec<[f64; 3]> =
                knots.iter().map(|k| [k.y, k.v.unwrap_or(0.0), k.a.unwrap_or(0.0)]).collect();
            for (j, &(i, d)) in slots.iter().enumerate() {
                st[i][d + 1] = u[j];
            }
            st
        };
        // Continuity residuals (jerk, and snap where both are free) are
        // affine in the unknowns: assemble them column by column.
        let residual = |st: &[[f64; 3]]| -> DVector<f64> {
            let mut r = Vec::with_capacity(m);
            for i in 1..n - 1 {
                let free = usize::from(knots[i].v.is_none()) + usize::from(knots[i].a.is_none());
                if free == 0 {
                    continue;
                }
                let h0 = knots[i].t - knots[i - 1].t;
                let h1 = knots[i + 1].t - knots[i].t;
                let left = Piece::hermite(knots[i - 1].t, h0, st[i - 1], st[i]).derivatives(h0);
                let right = Piece::hermite(knots[i].t, h1, st[i], st[i + 1]).derivatives(0.0);
                // scale by the local time step so the system is well conditioned
                let s = h0.min(h1);
                r.push((left[3] - right[3]) * s * s * s);
                if free == 2 {
                    r.push((left[4] - right[4]) * s * s * s * s);
                }
            }
            DVector::from_vec(r)
        };
        let mut u = DVector::zeros(m);
        if m > 0 {
            let b = residual(&build(&u));
            let mut a = DMatrix::zeros(m, m);
            for j in 0..m {
                let mut e = DVector::zeros(m);
                e[j] = 1.0;
                a.set_column(j, &(residual(&build(&e)) - &b));
            }
            u = a.lu().solve(&(-b)).ok_or(SplineError::Singular)?;
        }
        let states = build(&u);
        let pieces = (0..n - 1)
            .map(|i| Piece::hermite(knots[i].t, knots[i + 1].t - knots[i].t, states[i], states[i + 1]))
            .collect();
        Ok(QuinticSpline { times: knots.iter().map(|k| k.t).collect(), pieces, states })
    }

    /// `(y, ẏ, ÿ)` at `t`; outside the knots the end pieces are extended
    /// polynomially (callers clamp where that matters). Allocation-free.
    #[inline]
    #[must_use]
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let i = self.times[1..self.times.len() - 1].partition_point(|&x| x <= t);
        let p = &self.pieces[i];
        let d = p.derivatives(t - p.t0);
        [d[0], d[1], d[2]]
    }

    /// Jerk at `t` (for continuity checks).
    #[must_use]
    pub fn jerk(&self, t: f64) -> f64 {
        let i = self.times[1..self.times.len() - 1].partition_point(|&x| x <= t);
        let p = &self.pieces[i];
        p.derivatives(t - p.t0)[3]
    }

    /// Knot times.
    #[must_use]
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// `(y, v, a)` at each knot, prescribed or solved.
    #[must_use]
    pub fn knot_states(&self) -> &[[f64; 3]] {
        &self.states
    }

    /// First and last knot time.
    #[must_use]
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }
}

/// Knot states `(y, v, a)` of the periodic C⁴ quintic spline through
/// `ys` at `times[..m]`, repeating with period `times[m] − times[0]` and the
/// value shifted by `shift` each period (a walking hip: the same pattern one
/// step further on). `times` has one entry more than `ys`.
pub fn periodic_states(times: &[f64], ys: &[f64], shift: f64) -> Result<Vec<[f64; 3]>, SplineError> {
    let m = ys.len();
    if m < 1 || times.len() != m + 1 {
        return Err(SplineError::TooFewKnots(m));
    }
    for i in 1..=m {
        if times[i] <= times[i - 1] {
            return Err(SplineError::NotIncreasing { index: i, t: times[i] });
        }
    }
    if times.iter().chain(ys).any(|x| !x.is_finite()) || !shift.is_finite() {
        return Err(SplineError::NonFinite(0));
    }
    let states = |u: &DVector<f64>| -> Vec<[f64; 3]> {
        let mut st: Vec<[f64; 3]> = (0..m).map(|i| [ys[i], u[2 * i], u[2 * i + 1]]).collect();
        st.push([ys[0] + shift, u[0], u[1]]);
        st
    };
    let residual = |st: &[[f64; 3]]| -> DVector<f64> {
        let mut r = Vec::with_capacity(2 * m);
        for i in 0..m {
            // junction at knot i (for i = 0: end of the last piece against the first)
            let (prev, next) = if i == 0 { (m - 1, 0) } else { (i - 1, i) };
            let hp = times[prev + 1] - times[prev];
            let hn = times[next + 1] - times[next];
            let left = Piece::hermite(times[prev], hp, st[prev], st[prev + 1]).derivatives(hp);
            let right = Piece::hermite(times[next], hn, st[next], st[next + 1]).derivatives(0.0);
            let s = hp.min(hn);
            r.push((left[3] - right[3]) * s * s * s);
            r.push((left[4] - right[4]) * s * s * s * s);
        }
        DVector::from_vec(r)
    };
    let zero = DVector::zeros(2 * m);
    let b = residual(&states(&zero));
    let mut a = DMatrix::zeros(2 * m, 2 * m);
    for j in 0..2 * m {
        let mut e = DVector::zeros(2 * m);
        e[j] = 1.0;
        a.set_column(j, &(residual(&states(&e)) - &b));
    }
    let u = a.lu().solve(&(-b)).ok_or(SplineError::Singular)?;
    let mut st = states(&u);
    st.pop();
    Ok(st)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_piece_meets_its_end_conditions() {
        let p = Piece::hermite(1.0, 0.7, [0.3, -1.0, 2.0], [1.1, 0.5, -3.0]);
        let a = p.derivatives(0.0);
        let b = p.derivatives(0.7);
        for (x, y) in [(a[0], 0.3), (a[1], -1.0), (a[2], 2.0), (b[0], 1.1), (b[1], 0.5), (b[2], -3.0)] {
            assert!((x - y).abs() < 1e-13, "{x} vs {y}");
        }
    }

    #[test]
    fn clamped_spline_is_c4_and_reproduces_a_quintic() {
        // A single quintic through 5 knots is reproduced exactly.
        let f = |t: f64| {
            [
                1.0 + t - 2.0 * t.powi(3) + 0.5 * t.powi(5),
                1.0 - 6.0 * t * t + 2.5 * t.powi(4),
                -12.0 * t + 10.0 * t.powi(3),
            ]
        };
        let ts = [0.0, 0.4, 1.1, 1.5, 2.0];
        let mut knots: Vec<Knot> = ts.iter().map(|&t| Knot::at(t, f(t)[0])).collect();
        let (a, b) = (f(0.0), f(2.0));
        knots[0] = Knot::clamped(0.0, a[0], a[1], a[2]);
        knots[4] = Knot::clamped(2.0, b[0], b[1], b[2]);
        let s = QuinticSpline::new(&knots).unwrap();
        for i in 0..=200 {
            let t = 2.0 * f64::from(i) / 200.0;
            let e = s.eval(t);
            let g = f(t);
            for d in 0..3 {
                assert!((e[d] - g[d]).abs() < 1e-9, "t = {t}, d = {d}: {} vs {}", e[d], g[d]);
            }
        }
    }

    #[test]
    fn periodic_states_repeat_smoothly() {
        // hip-like pattern: 3 periods built from the periodic states are C⁴
        let (tc, td, ds) = (3.5, 0.7, 0.15);
        let st = periodic_states(&[0.0, td, tc], &[-0.05, -0.11 + 0.15], ds).unwrap();
        let mut knots = Vec::new();
        for k in 0..4 {
            let off = f64::from(k);
            for (i, &t) in [0.0, td].iter().enumerate() {
                knots.push(Knot::clamped(off * tc + t, st[i][0] + off * ds, st[i][1], st[i][2]));
            }
        }
        let s = QuinticSpline::new(&knots).unwrap();
        for &t in &[td, tc, tc + td, 2.0 * tc] {
            let e = 1e-7;
            let (l, r) = (s.eval(t - e), s.eval(t + e));
            assert!((l[2] - r[2]).abs() < 1e-5 && (s.jerk(t - e) - s.jerk(t + e)).abs() < 1e-4);
        }
        // the velocity pattern repeats: Eq. 8
        assert!((s.eval(0.0)[1] - s.eval(tc)[1]).abs() < 1e-12);
        assert!((s.eval(0.0)[2] - s.eval(tc)[2]).abs() < 1e-12);
    }

    #[test]
    fn errors_are_typed() {
        assert_eq!(QuinticSpline::new(&[Knot::at(0.0, 0.0)]), Err(SplineError::TooFewKnots(1)));
        let k = [Knot::clamped(0.0, 0.0, 0.0, 0.0), Knot::clamped(0.0, 1.0, 0.0, 0.0)];
        assert_eq!(QuinticSpline::new(&k), Err(SplineError::NotIncreasing { index: 1, t: 0.0 }));
        let k = [Knot::at(0.0, 0.0), Knot::clamped(1.0, 1.0, 0.0, 0.0)];
        assert_eq!(QuinticSpline::new(&k), Err(SplineError::OpenEnd));
    }
}
