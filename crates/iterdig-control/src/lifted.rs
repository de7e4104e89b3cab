//! Lifted (supervector) ILC theory for a linear SISO loop (Bristow et al. 2006).
//!
//! A pass of N samples is a vector; a causal LTI map is a lower-triangular Toeplitz
//! matrix of its Markov parameters. With y_k = T(d_k + u_k) + T_r·r (2) and the
//! learning law u_{k+1} = u_k + L·e_k (5), the error evolves as
//! e_{k+1} = (I − T·L)·e_k − T(d_{k+1} − d_k) (7). The learning converges for a
//! repeated disturbance iff ρ(I − T·L) < 1, monotonically in the 2-norm if
//! σ̄(I − T·L) < 1. DLC (8) is the choice L = F + C, which for F = G⁻¹ gives
//! I − T·L = 0 (10).

use crate::ilc::pd_learning_increment;
use nalgebra::DMatrix;
#[cfg(feature = "serde")]
use serde::Serialize;

/// Lower-triangular N×N Toeplitz matrix with `markov[m]` on the m-th sub-diagonal
/// (`markov[0]` on the diagonal); missing parameters are zero.
///
/// For a strictly proper plant use the one-sample-shifted convention: output vector
/// y(1..=N), input vector u(0..N), and `markov = [h1, h2, …]` (h_m = impulse response at
/// lag m), so that the first Markov parameter sits on the diagonal.
pub fn toeplitz_lower(markov: &[f64], n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| {
        if i >= j {
            markov.get(i - j).copied().unwrap_or(0.0)
        } else {
            0.0
        }
    })
}

/// Error-propagation matrix of (7), I − T·L.
pub fn ilc_iteration_matrix(t: &DMatrix<f64>, l: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::identity(t.nrows(), l.ncols()) - t * l
}

/// Lifted matrix of the PD learning map of [`crate::IlcController`] for one joint
/// (P, D, moving-average half width and lead as in [`crate::IlcSettings`]; no Q-filter):
/// column j is the response to a unit error at sample j. Non-causal, not triangular.
pub fn pd_learning_matrix(
    n: usize,
    dt: f64,
    p: f64,
    d: f64,
    half_width: usize,
    lead: usize,
) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut e = vec![0.0; n];
    for j in 0..n {
        e[j] = 1.0;
        let col = pd_learning_increment(&e, dt, p, d, half_width, lead);
        for (i, v) in col.into_iter().enumerate() {
            m[(i, j)] = v;
        }
        e[j] = 0.0;
    }
    m
}

/// Centred moving-average matrix (same edge rule as the ILC's smoother).
pub fn moving_average_matrix(n: usize, half_width: usize) -> DMatrix<f64> {
    pd_learning_matrix_ma(n, half_width)
}

fn pd_learning_matrix_ma(n: usize, half_width: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut e = vec![0.0; n];
    for j in 0..n {
        e[j] = 1.0;
        let col = iterdig_model::signal::moving_average_centered(&e, half_width);
        for (i, v) in col.into_iter().enumerate() {
            m[(i, j)] = v;
        }
        e[j] = 0.0;
    }
    m
}

/// Convergence of the iteration e_{k+1} = M·e_k.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize))]
pub struct ConvergenceReport {
    /// ρ(M), largest eigenvalue modulus (NaN if the eigen-solver did not converge).
    pub spectral_radius: f64,
    /// σ̄(M), largest singular value (the induced 2-norm).
    pub max_singular_value: f64,
    /// ρ(M) < 1: converges for a repeated disturbance.
    pub asymptotically_stable: bool,
    /// σ̄(M) < 1: ‖e_k‖₂ decreases at every pass.
    pub monotone: bool,
}

impl ConvergenceReport {
    /// Warning text when the iteration is stable but not monotone.
    pub const NOT_MONOTONE: &'static str = "stable but not monotone: expect a growing transient";

    /// ρ < 1 but σ̄ ≥ 1.
    pub fn stable_but_not_monotone(&self) -> bool {
        self.asymptotically_stable && !self.monotone
    }

    /// A warning when the learning is stable but not monotone (or unstable).
    pub fn warning(&self) -> Option<&'static str> {
        if self.stable_but_not_monotone() {
            Some(Self::NOT_MONOTONE)
        } else if !self.asymptotically_stable {
            Some("not asymptotically stable: the error diverges under a repeated disturbance")
        } else {
            None
        }
    }
}

impl std::fmt::Display for ConvergenceReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "rho = {:.6}, sigma_max = {:.6}",
            self.spectral_radius, self.max_singular_value
        )?;
        if let Some(w) = self.warning() {
            write!(f, " ({w})")?;
        }
        Ok(())
    }
}

fn is_triangular(m: &DMatrix<f64>) -> bool {
    let n = m.nrows();
    let lower = (0..n).all(|i| (i + 1..n).all(|j| m[(i, j)] == 0.0));
    let upper = (0..n).all(|i| (0..i).all(|j| m[(i, j)] == 0.0));
    lower || upper
}

/// ρ(M): the diagonal for a triangular M (exact; a perturbed large Jordan-like block
/// would otherwise scatter its eigenvalues by ε^(1/N)), else real Schur eigenvalues.
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    assert!(m.is_square(), "spectral_radius of a non-square matrix");
    if m.nrows() == 0 {
        return 0.0;
    }
    if is_triangular(m) {
        return m.diagonal().iter().fold(0.0, |a, v| a.max(v.abs()));
    }
    match nalgebra::linalg::Schur::try_new(m.clone(), f64::EPSILON, 100 * m.nrows()) {
        Some(s) => s
            .complex_eigenvalues()
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max),
        None => f64::NAN,
    }
}

/// ρ and σ̄ of the iteration matrix M (e.g. [`ilc_iteration_matrix`]).
pub fn check_convergence(m: &DMatrix<f64>) -> ConvergenceReport {
    let rho = spectral_radius(m);
    let sigma = if m.nrows() == 0 {
        0.0
    } else {
        m.singular_values().iter().fold(0.0, |a: f64, v| a.max(*v))
    };
    ConvergenceReport {
        spectral_radius: rho,
        max_singular_value: sigma,
        asymptotically_stable: rho < 1.0,
        monotone: sigma < 1.0,
    }
}
