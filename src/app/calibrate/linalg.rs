//! The little dense linear algebra a fit of a handful of parameters needs: normal equations,
//! Cholesky solves and inverses of small symmetric positive-definite matrices (row-major
//! `Vec<Vec<f64>>`, p x p with p the number of parameters).

/// `JᵀJ` and `Jᵀr` of a Jacobian given by columns (`columns[j][i]` = ∂r_i/∂θ_j).
pub fn normal_equations(columns: &[Vec<f64>], r: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let p = columns.len();
    let mut jtj = vec![vec![0.0; p]; p];
    let mut jtr = vec![0.0; p];
    for a in 0..p {
        for b in 0..p {
            jtj[a][b] = columns[a].iter().zip(&columns[b]).map(|(x, y)| x * y).sum();
        }
        jtr[a] = columns[a].iter().zip(r).map(|(x, y)| x * y).sum();
    }
    (jtj, jtr)
}

/// The Cholesky factor L (lower, `A = L Lᵀ`), or `None` if `A` is not positive definite.
pub fn cholesky(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if !(d > 0.0 && d.is_finite()) {
                    return None;
                }
                l[i][j] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves `A x = b` given A's Cholesky factor.
pub fn solve(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = l.len();
    let mut y = vec![0.0; n];
    for i in 0..n {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (y[i] - (i + 1..n).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    x
}

/// The inverse of `A` given its Cholesky factor.
pub fn inverse(l: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = l.len();
    // Column j of the inverse solves A x = e_j; A⁻¹ is symmetric, so it is row j too.
    (0..n)
        .map(|j| {
            let e: Vec<f64> = (0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect();
            solve(l, &e)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_inverts_a_small_system() {
        let a = vec![vec![4.0, 2.0], vec![2.0, 3.0]];
        let l = cholesky(&a).unwrap();
        let x = solve(&l, &[2.0, 1.0]);
        assert!((4.0 * x[0] + 2.0 * x[1] - 2.0).abs() < 1e-12);
        assert!((2.0 * x[0] + 3.0 * x[1] - 1.0).abs() < 1e-12);
        let inv = inverse(&l);
        assert!((inv[0][0] - 3.0 / 8.0).abs() < 1e-12 && (inv[0][1] + 2.0 / 8.0).abs() < 1e-12);
        assert!(cholesky(&[vec![1.0, 2.0], vec![2.0, 1.0]]).is_none());
    }

    #[test]
    fn normal_equations_of_a_line_fit() {
        // r = a + b t - y for y = 1 + 2 t: columns ∂r/∂a = 1, ∂r/∂b = t.
        let t = [0.0, 1.0, 2.0];
        let cols = vec![vec![1.0; 3], t.to_vec()];
        let r0: Vec<f64> = t.iter().map(|t| -(1.0 + 2.0 * t)).collect();
        let (jtj, jtr) = normal_equations(&cols, &r0);
        let step = solve(
            &cholesky(&jtj).unwrap(),
            &jtr.iter().map(|v| -v).collect::<Vec<_>>(),
        );
        assert!((step[0] - 1.0).abs() < 1e-12 && (step[1] - 2.0).abs() < 1e-12);
    }
}
