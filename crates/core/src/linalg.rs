//! Small dense solves (SPD Cholesky, pivoted LU), written out for
//! fixed-size matrices: a hand-rolled Cholesky is several times faster than
//! the generic one for the 5×5 to 7×7 systems of this workspace, and it
//! allocates nothing.

use nalgebra::{SMatrix, SVector};

/// The Cholesky factor `L` (lower triangular, `A = L Lᵀ`) of a small SPD
/// matrix, with the reciprocals of its diagonal.
#[derive(Debug, Clone, Copy)]
pub struct SmallCholesky<const N: usize> {
    l: [[f64; N]; N],
    inv_diag: [f64; N],
}

impl<const N: usize> SmallCholesky<N> {
    /// Factors `a` (only its lower triangle is read). `None` if a pivot is
    /// not positive and finite, i.e. `a` is not positive definite.
    #[inline]
    #[must_use]
    pub fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut l = [[0.0; N]; N];
        let mut inv_diag = [0.0; N];
        for j in 0..N {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let ljj = d.sqrt();
            let inv = 1.0 / ljj;
            l[j][j] = ljj;
            inv_diag[j] = inv;
            for i in (j + 1)..N {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        Some(Self { l, inv_diag })
    }

    /// Solves `A x = b`.
    #[inline]
    #[must_use]
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut y = [0.0; N];
        for i in 0..N {
            let mut s = b[i];
            for k in 0..i {
                s -= self.l[i][k] * y[k];
            }
            y[i] = s * self.inv_diag[i];
        }
        for i in (0..N).rev() {
            let mut s = y[i];
            for k in (i + 1)..N {
                s -= self.l[k][i] * y[k];
            }
            y[i] = s * self.inv_diag[i];
        }
        SVector::from(y)
    }

    /// Solves `A X = B` column by column.
    #[inline]
    #[must_use]
    pub fn solve_matrix<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let mut x = SMatrix::<f64, N, C>::zeros();
        for c in 0..C {
            x.set_column(c, &self.solve(&b.column(c).into_owned()));
        }
        x
    }

    /// `A⁻¹`.
    #[must_use]
    pub fn inverse(&self) -> SMatrix<f64, N, N> {
        self.solve_matrix(&SMatrix::<f64, N, N>::identity())
    }
}

/// Solves `A x = b` for a small square matrix by Gaussian elimination with
/// partial pivoting. `None` if a pivot is below `1e-13` times the largest
/// entry of `A` (singular to working precision) or not finite.
#[must_use]
pub fn lu_solve<const N: usize>(a: &SMatrix<f64, N, N>, b: &SVector<f64, N>) -> Option<SVector<f64, N>> {
    SmallLu::new(a).map(|lu| lu.solve(b))
}

/// The pivoted LU factorisation behind [`lu_solve`], kept to solve several
/// right-hand sides with one matrix: each [`SmallLu::solve`] gives exactly
/// (bit for bit) what [`lu_solve`] gives for that right-hand side.
#[derive(Debug, Clone, Copy)]
pub struct SmallLu<const N: usize> {
    /// The eliminated matrix (its upper triangle is `U`).
    m: [[f64; N]; N],
    /// The row swapped with row `c` at elimination step `c`.
    pivot: [usize; N],
    /// `f[c][r]`: the multiple of row `c` taken from row `r` at step `c`.
    f: [[f64; N]; N],
}

impl<const N: usize> SmallLu<N> {
    /// Factors `a`. `None` where [`lu_solve`] is `None`.
    #[inline]
    #[must_use]
    pub fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut m = [[0.0; N]; N];
        let mut scale: f64 = 0.0;
        for i in 0..N {
            for j in 0..N {
                m[i][j] = a[(i, j)];
                scale = scale.max(a[(i, j)].abs());
            }
        }
        let tiny = 1e-13 * scale;
        let mut pivot = [0; N];
        let mut f = [[0.0; N]; N];
        for c in 0..N {
            let mut best = c;
            for r in (c + 1)..N {
                if m[r][c].abs() > m[best][c].abs() {
                    best = r;
                }
            }
            let piv = m[best][c];
            if !(piv.abs() > tiny && piv.is_finite()) {
                return None;
            }
            m.swap(c, best);
            pivot[c] = best;
            let inv = 1.0 / piv;
            for r in (c + 1)..N {
                let fr = m[r][c] * inv;
                f[c][r] = fr;
                if fr != 0.0 {
                    for k in c..N {
                        m[r][k] -= fr * m[c][k];
                    }
                }
            }
        }
        Some(SmallLu { m, pivot, f })
    }

    /// Solves `A x = b`.
    #[inline]
    #[must_use]
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = [0.0; N];
        for i in 0..N {
            x[i] = b[i];
        }
        // the row operations of the elimination, in its order
        for c in 0..N {
            x.swap(c, self.pivot[c]);
            for r in (c + 1)..N {
                let fr = self.f[c][r];
                if fr != 0.0 {
                    x[r] -= fr * x[c];
                }
            }
        }
        let m = &self.m;
        for c in (0..N).rev() {
            let mut s = x[c];
            for k in (c + 1)..N {
                s -= m[c][k] * x[k];
            }
            x[c] = s / m[c][c];
        }
        SVector::from(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix6;

    /// Gaussian elimination with partial pivoting as `lu_solve` had it before
    /// `SmallLu` (the right-hand side eliminated along with the matrix).
    fn eliminate<const N: usize>(a: &SMatrix<f64, N, N>, b: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        let mut m = [[0.0; N]; N];
        let mut x = [0.0; N];
        let mut scale: f64 = 0.0;
        for i in 0..N {
            for j in 0..N {
                m[i][j] = a[(i, j)];
                scale = scale.max(a[(i, j)].abs());
            }
            x[i] = b[i];
        }
        let tiny = 1e-13 * scale;
        for c in 0..N {
            let mut best = c;
            for r in (c + 1)..N {
                if m[r][c].abs() > m[best][c].abs() {
                    best = r;
                }
            }
            let piv = m[best][c];
            if !(piv.abs() > tiny && piv.is_finite()) {
                return None;
            }
            m.swap(c, best);
            x.swap(c, best);
            let inv = 1.0 / piv;
            for r in (c + 1)..N {
                let f = m[r][c] * inv;
                if f != 0.0 {
                    for k in c..N {
                        m[r][k] -= f * m[c][k];
                    }
                    x[r] -= f * x[c];
                }
            }
        }
        for c in (0..N).rev() {
            let mut s = x[c];
            for k in (c + 1)..N {
                s -= m[c][k] * x[k];
            }
            x[c] = s / m[c][c];
        }
        Some(SVector::from(x))
    }

    /// One factorisation solves every right-hand side bit for bit as the
    /// elimination with that right-hand side does (pivoting rows, zero
    /// multipliers, a singular matrix).
    #[test]
    fn lu_factor_solves_bit_for_bit_as_elimination() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for trial in 0..200 {
            let mut a = SMatrix::<f64, 7, 7>::from_fn(|_, _| next());
            if trial % 3 == 0 {
                // exact zeros below the diagonal: skipped multipliers
                a[(3, 1)] = 0.0;
                a[(5, 0)] = 0.0;
                a[(6, 2)] = 0.0;
            }
            let lu = SmallLu::new(&a).unwrap();
            for _ in 0..3 {
                let b = SVector::<f64, 7>::from_fn(|_, _| next());
                let (x, y) = (lu.solve(&b), eliminate(&a, &b).unwrap());
                assert!(x.iter().zip(y.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "{x} vs {y}");
                assert_eq!(lu_solve(&a, &b).map(|v| v.map(f64::to_bits)), Some(y.map(f64::to_bits)));
            }
        }
        let mut singular = SMatrix::<f64, 6, 6>::from_fn(|i, j| (i + j) as f64);
        singular[(0, 0)] = 1.0;
        let b = SVector::<f64, 6>::repeat(1.0);
        assert!(eliminate(&singular, &b).is_none() && SmallLu::new(&singular).is_none());
    }

    #[test]
    fn agrees_with_nalgebra_and_rejects_indefinite() {
        let b = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0 + if i == j { 1.0 } else { 0.0 });
        let a = b * b.transpose() + Matrix6::identity() * 0.1;
        let rhs = SVector::<f64, 6>::from_fn(|i, _| i as f64 - 2.5);
        let x = SmallCholesky::new(&a).unwrap().solve(&rhs);
        let y = a.cholesky().unwrap().solve(&rhs);
        assert!((x - y).abs().max() < 1e-9 * y.abs().max());
        assert!((a * x - rhs).abs().max() < 1e-10);
        let inv = SmallCholesky::new(&a).unwrap().inverse();
        assert!((inv * a - Matrix6::identity()).abs().max() < 1e-9);
        let lu = lu_solve(&b, &rhs).unwrap();
        assert!((b * lu - rhs).abs().max() < 1e-10);
        assert!(lu_solve(&Matrix6::<f64>::zeros(), &rhs).is_none());
        let mut bad = a;
        bad[(3, 3)] = -1.0;
        assert!(SmallCholesky::new(&bad).is_none());
        assert!(SmallCholesky::new(&(a * f64::NAN)).is_none());
    }
}
