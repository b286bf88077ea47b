//! Event location inside an integration step.

/// The step length `σ ∈ (0, h]` at which the guard `φ(σ)` (the guard
/// evaluated on the state integrated from the step's start over `σ`) reaches
/// zero, given `φ(0) = g0 > 0 ≥ φ(h) = g1`: Illinois regula falsi with a
/// bisection whenever the bracket fails to halve, until the bracket is
/// shorter than `tol`. Returns the bracket's right end, where `φ ≤ 0`: the
/// state there has just made contact.
pub(crate) fn locate(mut phi: impl FnMut(f64) -> f64, g0: f64, h: f64, g1: f64, tol: f64) -> f64 {
    let (mut a, mut fa, mut b, mut fb) = (0.0, g0, h, g1);
    // which end moved last: -1 left, 1 right
    let mut last = 0;
    for _ in 0..200 {
        let width = b - a;
        if width <= tol {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = phi(c);
        if fc > 0.0 {
            a = c;
            fa = fc;
            if last == -1 {
                fb *= 0.5;
            }
            last = -1;
        } else {
            b = c;
            fb = fc;
            if last == 1 {
                fa *= 0.5;
            }
            last = 1;
        }
        if b - a > 0.5 * width {
            // slow progress: bisect once
            let m = 0.5 * (a + b);
            let fm = phi(m);
            if fm > 0.0 {
                a = m;
                fa = fm;
            } else {
                b = m;
                fb = fm;
            }
            last = 0;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::locate;

    /// Roots of smooth functions, including a tangential (slow) approach,
    /// are bracketed to the tolerance with few evaluations.
    #[test]
    fn locates_roots_to_the_tolerance() {
        for (f, root) in [
            (Box::new(|s: f64| 0.3 - s) as Box<dyn Fn(f64) -> f64>, 0.3),
            (Box::new(|s: f64| (0.7f64 - s).powi(3)), 0.7),
            (Box::new(|s: f64| (2.0 * s).cos() - 0.1), (0.1f64).acos() / 2.0),
        ] {
            let mut n = 0;
            let s = locate(
                |s| {
                    n += 1;
                    f(s)
                },
                f(0.0),
                1.0,
                f(1.0),
                1e-12,
            );
            assert!(s >= root - 1e-12 && s - root < 2e-12, "{s} vs {root}");
            assert!(f(s) <= 0.0);
            assert!(n < 120, "{n} evaluations");
        }
    }
}
