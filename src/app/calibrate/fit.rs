//! The fit: least squares of simulated minus measured positions over the parameters, by an
//! ensemble Gauss-Newton method whose every batch of runs goes through the sweep engine.
//!
//! 1. A seeded Latin hypercube over the bounds (batch 0) finds a starting point away from
//!    other minima (impacts make the objective multi-modal far from the truth).
//! 2. At the current point, a star of runs at ±`step` of each parameter's range gives the
//!    Jacobian by central differences (shifted inward at a bound), and the Gauss-Newton step
//!    solves the linearised least squares, cut to a trust region and to the bounds.
//! 3. The trial point is run together with its own star (one batch, so that the runs of an
//!    iteration go in parallel); a better trial is accepted and its star gives the next
//!    Jacobian, a worse one shrinks the trust region.
//! 4. It stops when a step moves every parameter by less than `tolerance` of its range.
//!
//! The uncertainty is the Gauss-Newton covariance at the optimum, `s² (JᵀJ)⁻¹`, with the
//! residual variance `s² = SSE / (n - p)`: the curvature of the objective, scaled by the
//! scatter the fit leaves. It assumes independent residuals of equal variance.

use super::evaluate::{Evaluation, Evaluator};
use super::file::Calibration;
use super::linalg::{cholesky, inverse, normal_equations, solve};
use crate::app::sweep::sample::latin_hypercube;
use crate::app::sweep::SweepError;

/// Largest trust region (fraction of each range).
const MAX_TRUST: f64 = 0.5;
/// First trust region.
const FIRST_TRUST: f64 = 0.25;

/// The result of a fit.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// The fitted parameters.
    pub theta: Vec<f64>,
    /// Their standard uncertainties (one sigma).
    pub sigma: Vec<f64>,
    /// Their covariance.
    pub covariance: Vec<Vec<f64>>,
    /// Their correlation.
    pub correlation: Vec<Vec<f64>>,
    /// Jacobian of the residuals at the optimum, by columns (m per parameter unit).
    pub jacobian: Vec<Vec<f64>>,
    /// The run at the optimum.
    pub best: Evaluation,
    /// Observations.
    pub observations: usize,
    /// The residual standard deviation s (m).
    pub residual_sd: f64,
    /// Gauss-Newton iterations.
    pub iterations: usize,
    /// Whether it stopped on the tolerance (rather than on the iteration limit).
    pub converged: bool,
}

/// Fractions of the ranges to parameter values and back.
struct Scale<'a>(&'a Calibration);

impl Scale<'_> {
    fn theta(&self, u: &[f64]) -> Vec<f64> {
        self.0
            .parameters
            .iter()
            .zip(u)
            .map(|(p, u)| p.at(*u))
            .collect()
    }
}

/// The two points of the central difference along axis `i` around `c`, shifted inward to stay
/// within [0, 1].
fn pair(c: &[f64], i: usize, h: f64) -> (Vec<f64>, Vec<f64>) {
    let lo = (c[i] - h).clamp(0.0, 1.0 - 2.0 * h);
    let (mut a, mut b) = (c.to_vec(), c.to_vec());
    a[i] = lo + 2.0 * h;
    b[i] = lo;
    (a, b)
}

/// The star of runs around `c`: for each axis, its pair.
fn star(c: &[f64], h: f64) -> Vec<Vec<f64>> {
    (0..c.len())
        .flat_map(|i| {
            let (a, b) = pair(c, i, h);
            [a, b]
        })
        .collect()
}

/// The Jacobian (columns, per unit of the fraction of the range) from a star's evaluations.
fn jacobian(star_evals: &[Evaluation], h: f64) -> Option<Vec<Vec<f64>>> {
    star_evals
        .chunks(2)
        .map(|ab| {
            let (ra, rb) = (ab[0].residuals.as_ref()?, ab[1].residuals.as_ref()?);
            Some(
                ra.iter()
                    .zip(rb)
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect(),
            )
        })
        .collect()
}

/// The Gauss-Newton step `-(JᵀJ)⁻¹ Jᵀ r`, with a small Levenberg term if JᵀJ is singular.
fn gauss_newton_step(j: &[Vec<f64>], r: &[f64]) -> Option<Vec<f64>> {
    let (mut jtj, jtr) = normal_equations(j, r);
    let scale = (0..jtj.len()).map(|i| jtj[i][i]).fold(0.0, f64::max);
    let minus: Vec<f64> = jtr.iter().map(|v| -v).collect();
    let mut lambda = 0.0;
    for _ in 0..12 {
        if let Some(l) = cholesky(&jtj) {
            return Some(solve(&l, &minus));
        }
        let add = if lambda == 0.0 {
            1e-10 * scale.max(f64::MIN_POSITIVE)
        } else {
            lambda * 9.0
        };
        for (i, row) in jtj.iter_mut().enumerate() {
            row[i] += add;
        }
        lambda += add;
    }
    None
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Fits the calibration's parameters.
pub fn fit(cal: &Calibration, ev: &mut Evaluator, progress: bool) -> Result<FitResult, SweepError> {
    let p = cal.parameters.len();
    let scale = Scale(cal);
    let settings = cal.fit;
    let h = settings.step;
    let no_fit = |message: String| SweepError::Folder {
        path: cal.path.clone(),
        message,
    };

    let design = latin_hypercube(settings.initial_points, p, settings.seed);
    let first = ev.evaluate(&design.iter().map(|u| scale.theta(u)).collect::<Vec<_>>())?;
    let Some(k) = (0..first.len())
        .filter(|&k| first[k].sse.is_finite())
        .min_by(|&a, &b| first[a].sse.total_cmp(&first[b].sse))
    else {
        return Err(no_fit(format!(
            "every run of the initial design failed; the first: {}",
            first[0].error.clone().unwrap_or_default()
        )));
    };
    let mut c = design[k].clone();
    let mut here = first[k].clone();
    let points: Vec<Vec<f64>> = star(&c, h).iter().map(|u| scale.theta(u)).collect();
    let mut j = jacobian(&ev.evaluate(&points)?, h)
        .ok_or_else(|| no_fit("a run of the first finite differences failed".to_string()))?;
    let mut trust = FIRST_TRUST;
    let (mut iterations, mut converged) = (0, false);
    while iterations < settings.max_iterations {
        iterations += 1;
        let r = here.residuals.as_ref().expect("the current point ran");
        let Some(mut step) = gauss_newton_step(&j, r) else {
            return Err(no_fit(
                "the residuals do not depend on the parameters (singular Jacobian)".into(),
            ));
        };
        let cut = (trust / max_abs(&step)).min(1.0);
        let trial: Vec<f64> = (0..p)
            .map(|i| (c[i] + cut * step[i]).clamp(0.0, 1.0))
            .collect();
        for i in 0..p {
            step[i] = trial[i] - c[i];
        }
        let moved = max_abs(&step);
        if progress {
            eprintln!(
                "iteration {iterations}: rms {:.3e} m at {:?}, step {moved:.2e} of the ranges",
                (here.sse / r.len() as f64).sqrt(),
                scale.theta(&c)
            );
        }
        if moved < settings.tolerance {
            converged = true;
            break;
        }
        let mut batch = vec![scale.theta(&trial)];
        batch.extend(star(&trial, h).iter().map(|u| scale.theta(u)));
        let evals = ev.evaluate(&batch)?;
        if evals[0].sse < here.sse {
            if let Some(jt) = jacobian(&evals[1..], h) {
                j = jt;
            }
            c = trial;
            here = evals[0].clone();
            trust = (2.0 * moved).clamp(trust, MAX_TRUST);
        } else {
            trust = moved / 4.0;
            if trust < settings.tolerance {
                converged = true;
                break;
            }
        }
    }

    let r = here.residuals.clone().expect("the current point ran");
    let n = r.len();
    if n <= p {
        return Err(no_fit(format!(
            "{n} observations for {p} parameters: no residual variance to scale the uncertainty"
        )));
    }
    // Jacobian per parameter unit.
    let jt: Vec<Vec<f64>> = (j.iter().zip(&cal.parameters))
        .map(|(col, par)| col.iter().map(|d| d / par.range()).collect())
        .collect();
    let (jtj, _) = normal_equations(&jt, &r);
    let l = cholesky(&jtj).ok_or_else(|| {
        no_fit("the parameters cannot be told apart at the optimum (JᵀJ singular)".into())
    })?;
    let s2 = here.sse / (n - p) as f64;
    let covariance: Vec<Vec<f64>> = inverse(&l)
        .into_iter()
        .map(|row| row.into_iter().map(|v| v * s2).collect())
        .collect();
    let sigma: Vec<f64> = (0..p).map(|i| covariance[i][i].sqrt()).collect();
    let correlation = (0..p)
        .map(|a| {
            (0..p)
                .map(|b| covariance[a][b] / (sigma[a] * sigma[b]))
                .collect()
        })
        .collect();
    Ok(FitResult {
        theta: scale.theta(&c),
        sigma,
        covariance,
        correlation,
        jacobian: jt,
        best: here,
        observations: n,
        residual_sd: s2.sqrt(),
        iterations,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stars_stay_inside_the_unit_box() {
        for c in [[0.0, 0.5], [1.0, 0.999], [0.3, 0.01]] {
            for p in star(&c, 0.01) {
                assert!(p.iter().all(|v| (0.0..=1.0).contains(v)), "{p:?}");
            }
            let (a, b) = pair(&c, 0, 0.01);
            assert!((a[0] - b[0] - 0.02).abs() < 1e-12);
        }
    }

    #[test]
    fn gauss_newton_solves_a_linear_problem_in_one_step() {
        // r(θ) = θ0 t + θ1 - y with y = 2 t + 1, from θ = 0.
        let t = [0.0, 1.0, 2.0, 3.0];
        let j = vec![t.to_vec(), vec![1.0; 4]];
        let r: Vec<f64> = t.iter().map(|t| -(2.0 * t + 1.0)).collect();
        let s = gauss_newton_step(&j, &r).unwrap();
        assert!((s[0] - 2.0).abs() < 1e-12 && (s[1] - 1.0).abs() < 1e-12);
    }
}
