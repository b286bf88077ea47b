//! Integrators for `q̈ = f(q, q̇)` over one control period (the torque held).

use nalgebra::SVector;

type V<const N: usize> = SVector<f64, N>;

/// One classical RK4 step of size `h`; `first` is `f(q, v)` if already known.
pub(crate) fn rk4<const N: usize>(
    q: &mut V<N>,
    v: &mut V<N>,
    h: f64,
    first: Option<V<N>>,
    mut f: impl FnMut(&V<N>, &V<N>) -> V<N>,
) {
    let (q0, v0) = (*q, *v);
    let a1 = first.unwrap_or_else(|| f(&q0, &v0));
    let (q2, v2) = (q0 + v0 * (h / 2.0), v0 + a1 * (h / 2.0));
    let a2 = f(&q2, &v2);
    let (q3, v3) = (q0 + v2 * (h / 2.0), v0 + a2 * (h / 2.0));
    let a3 = f(&q3, &v3);
    let (q4, v4) = (q0 + v3 * h, v0 + a3 * h);
    let a4 = f(&q4, &v4);
    *q = q0 + (v0 + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
    *v = v0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
}

/// One integration step of size `h`: RK4, or the adaptive integrator if
/// given; `false` if the adaptive one failed.
pub(crate) fn step<const N: usize>(
    dopri: Option<&mut Dopri>,
    q: &mut V<N>,
    v: &mut V<N>,
    h: f64,
    first: Option<V<N>>,
    f: impl FnMut(&V<N>, &V<N>) -> V<N>,
) -> bool {
    match dopri {
        None => {
            rk4(q, v, h, first, f);
            true
        }
        Some(d) => d.advance(q, v, h, first, f).is_some(),
    }
}

/// Error-controlled Dormand–Prince 5(4) (FSAL, local extrapolation).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dopri {
    pub(crate) rtol: f64,
    pub(crate) atol: f64,
    pub(crate) max_steps: usize,
    /// Step size carried from period to period.
    pub(crate) h: f64,
}

const A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights minus the embedded 4th-order ones.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

impl Dopri {
    /// Integrates over `span`; returns the number of steps (accepted and
    /// rejected), or `None` if `max_steps` was exceeded or the error
    /// estimate stopped being finite.
    pub(crate) fn advance<const N: usize>(
        &mut self,
        q: &mut V<N>,
        v: &mut V<N>,
        span: f64,
        first: Option<V<N>>,
        mut f: impl FnMut(&V<N>, &V<N>) -> V<N>,
    ) -> Option<usize> {
        let mut t = 0.0;
        let mut a1 = first.unwrap_or_else(|| f(q, v));
        let mut steps = 0;
        let mut h = self.h.min(span);
        while t < span {
            if steps >= self.max_steps {
                return None;
            }
            steps += 1;
            let last = t + h >= span * (1.0 - 1e-12);
            if last {
                h = span - t;
            }
            // stages: velocity k_q = v_i, acceleration k_v = f(q_i, v_i)
            let mut kq = [V::<N>::zeros(); 7];
            let mut kv = [V::<N>::zeros(); 7];
            kq[0] = *v;
            kv[0] = a1;
            for s in 0..6 {
                let (mut qs, mut vs) = (*q, *v);
                for j in 0..=s {
                    qs += kq[j] * (h * A[s][j]);
                    vs += kv[j] * (h * A[s][j]);
                }
                kq[s + 1] = vs;
                kv[s + 1] = f(&qs, &vs);
            }
            // the 7th stage is evaluated at the 5th-order solution (FSAL)
            let (mut qn, mut vn) = (*q, *v);
            for j in 0..6 {
                qn += kq[j] * (h * A[5][j]);
                vn += kv[j] * (h * A[5][j]);
            }
            let mut err: f64 = 0.0;
            for i in 0..N {
                let (mut eq, mut ev) = (0.0, 0.0);
                for j in 0..7 {
                    eq += E[j] * kq[j][i];
                    ev += E[j] * kv[j][i];
                }
                let sq = self.atol + self.rtol * q[i].abs().max(qn[i].abs());
                let sv = self.atol + self.rtol * v[i].abs().max(vn[i].abs());
                err = err.max((h * eq).abs() / sq).max((h * ev).abs() / sv);
            }
            if !err.is_finite() {
                return None;
            }
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            if err <= 1.0 {
                t = if last { span } else { t + h };
                *q = qn;
                *v = vn;
                a1 = kv[6];
                // the last step was clipped to the period: keep the natural size
                if !last {
                    self.h = h * factor;
                }
                h = self.h;
            } else {
                h *= factor;
                self.h = h;
            }
        }
        Some(steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    /// Harmonic oscillator `q̈ = −ω²q` against its exact solution.
    #[test]
    fn both_integrators_reach_their_order_on_the_oscillator() {
        let w = 7.0;
        let f = |q: &Vector1<f64>, _: &Vector1<f64>| -q * (w * w);
        let exact = |t: f64| (t * w).cos();
        let rk = |h: f64| {
            let (mut q, mut v) = (Vector1::new(1.0), Vector1::new(0.0));
            let n = (1.0 / h).round() as usize;
            for _ in 0..n {
                rk4(&mut q, &mut v, h, None, f);
            }
            (q[0] - exact(1.0)).abs()
        };
        let (e1, e2) = (rk(1e-2), rk(5e-3));
        assert!((e1 / e2 - 16.0).abs() < 1.0, "RK4 order: ratio {}", e1 / e2);
        for tol in [1e-6, 1e-9] {
            let mut d = Dopri { rtol: tol, atol: tol, max_steps: 10_000, h: 1e-3 };
            let (mut q, mut v) = (Vector1::new(1.0), Vector1::new(0.0));
            let mut steps = 0;
            for _ in 0..10 {
                steps += d.advance(&mut q, &mut v, 0.1, None, f).unwrap();
            }
            let e = (q[0] - exact(1.0)).abs();
            assert!(e < 50.0 * tol, "tol {tol:e}: error {e:e} after {steps} steps");
        }
        // too few steps allowed is a failure, not a wrong answer
        let mut d = Dopri { rtol: 1e-12, atol: 1e-12, max_steps: 3, h: 0.1 };
        let (mut q, mut v) = (Vector1::new(1.0), Vector1::new(0.0));
        assert!(d.advance(&mut q, &mut v, 1.0, None, f).is_none());
    }
}
