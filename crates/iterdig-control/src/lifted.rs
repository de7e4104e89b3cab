//! Lifted (supervector) ILC theory (Bristow et al. 2006): for a linear SISO loop, and
//! the pass-to-pass matrices of the shipped PD-ILC and DLC on a lifted MIMO plant
//! (`ilc_pass_matrix`, `dlc_pass_matrix`; the plant itself is identified on the
//! simulator by `iterdig_experiments::lifted`).
//!
//! A pass of N samples is a vector; a causal LTI map is a lower-triangular Toeplitz
//! matrix of its Markov parameters. With y_k = T(d_k + u_k) + T_r·r (2) and the
//! learning law u_{k+1} = u_k + L·e_k (5), the error evolves as
//! e_{k+1} = (I − T·L)·e_k − T(d_{k+1} − d_k) (7). The learning converges for a
//! repeated disturbance iff ρ(I − T·L) < 1, monotonically in the 2-norm if
//! σ̄(I − T·L) < 1. DLC (8) is the choice L = F + C, which for F = G⁻¹ gives
//! I − T·L = 0 (10).

use crate::ilc::pd_learning_increment;
use nalgebra::{DMatrix, DVector};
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

/// Lifted matrix of the ILC's Q-filter for one joint (`None`: the identity): the
/// zero-phase Butterworth of [`crate::IlcController`] with its zero padding, column j
/// the filtered unit pulse at sample j. Symmetric up to round-off (forward–backward).
pub fn q_filter_matrix(n: usize, dt: f64, cutoff_hz: Option<f64>) -> DMatrix<f64> {
    let Some(fc) = cutoff_hz else {
        return DMatrix::identity(n, n);
    };
    let mut m = DMatrix::zeros(n, n);
    let mut e = vec![0.0; n];
    for j in 0..n {
        e[j] = 1.0;
        let col = iterdig_model::signal::filtfilt_lowpass_padded(
            &e,
            dt,
            fc,
            iterdig_model::signal::Padding::Zero,
        );
        for (i, v) in col.into_iter().enumerate() {
            m[(i, j)] = v;
        }
        e[j] = 0.0;
    }
    m
}

/// The pass-to-pass matrix of the three-joint PD-ILC with its Q-filter around a
/// feedforward u*: δu_{k+1} = Q(I − L·T)·δu_k, the law of [`crate::IlcController`]
/// (u_{k+1} − F·r = Q[u_k − F·r + L·q̃_k]) with the error deviation δq̃ = −T·δu.
/// `t` is the lifted plant (3N × 3N, joint-major: row and column j·N + i are joint j at
/// sample i) from the feedforward to the encoder readings, coupling included; L and Q
/// act per joint. The learning converges locally iff ρ of the result is below 1.
pub fn ilc_pass_matrix(t: &DMatrix<f64>, s: &crate::IlcSettings, dt: f64) -> DMatrix<f64> {
    let n = t.nrows() / 3;
    assert!(
        t.is_square() && t.nrows() == 3 * n,
        "ilc_pass_matrix needs a 3N × 3N plant"
    );
    let q = q_filter_matrix(n, dt, s.q_filter_hz);
    let mut m = DMatrix::zeros(3 * n, 3 * n);
    for j in 0..3 {
        let l = pd_learning_matrix(n, dt, s.p[j], s.d[j], s.velocity_half_width, s.lead);
        let mut inner = -(&l * t.rows(j * n, n));
        for i in 0..n {
            inner[(i, j * n + i)] += 1.0;
        }
        m.rows_mut(j * n, n).copy_from(&(&q * inner));
    }
    m
}

/// ρ(M) estimated from the growth of ‖Mᵏx‖ (power iteration from a fixed start
/// vector): the geometric mean of the last `steps / 3` growth factors of `steps`. For
/// matrices too large for [`spectral_radius`]'s Schur form; a complex dominant pair
/// still gives its modulus, as the mean of the growth over its rotation, with an error
/// that goes as 1/(steps/3) (1.1e-3 of ρ at 600 steps on the dense test matrix of
/// tests/lifted.rs). The start vector must not be orthogonal to the dominant mode: it
/// is dense and irregular.
pub fn spectral_radius_by_growth(m: &DMatrix<f64>, steps: usize) -> f64 {
    assert!(m.is_square() && steps >= 3, "a square matrix and ≥ 3 steps");
    let n = m.nrows();
    if n == 0 {
        return 0.0;
    }
    let mut x = start_vector(n);
    let tail = steps / 3;
    let mut log_sum = 0.0;
    for k in 0..steps {
        x = m * &x;
        let norm = x.norm();
        if norm == 0.0 || !norm.is_finite() {
            return if norm == 0.0 { 0.0 } else { f64::INFINITY };
        }
        if k >= steps - tail {
            log_sum += norm.ln();
        }
        x /= norm;
    }
    (log_sum / tail as f64).exp()
}

/// The power methods' start: a dense, irregular unit vector of length n ≥ 1, unlikely
/// to be orthogonal to the dominant mode of a matrix from this module.
fn start_vector(n: usize) -> DVector<f64> {
    let x = DVector::from_fn(n, |i, _| ((i * 7919) % 1000) as f64 / 1000.0 - 0.4995);
    let norm = x.norm();
    x / norm
}

/// The largest singular triplet of M: σ̄ = ‖M‖₂ with its right and left singular
/// vectors, M·v = σ̄·u (unit vectors).
#[derive(Clone, Debug)]
pub struct SingularTriplet {
    /// σ̄, the largest factor by which M stretches a vector in the 2-norm.
    pub value: f64,
    /// v: the input direction stretched most.
    pub right: DVector<f64>,
    /// u = M·v/σ̄: where it goes.
    pub left: DVector<f64>,
}

/// σ̄(M) = ‖M‖₂ with its singular vectors by the power method on MᵀM (Golub and Van
/// Loan, *Matrix Computations*, 4th ed., 2013, §8.2.1): `steps` products with M (one
/// fewer with Mᵀ) from the fixed start vector of [`spectral_radius_by_growth`]; for matrices
/// too large for [`check_convergence`]'s SVD. MᵀM is symmetric and positive
/// semidefinite, so ‖M·v‖ rises towards σ̄ at every step and the error falls as
/// (σ₂/σ̄)^(2·steps); σ̄ < 1 is the monotone convergence of a learning law in the
/// 2-norm (Bristow, Tharayil and Alleyne 2006), ρ < 1 only the asymptotic one.
pub fn largest_singular_triplet(m: &DMatrix<f64>, steps: usize) -> SingularTriplet {
    assert!(steps >= 1, "at least one step");
    if m.is_empty() {
        let (right, left) = (DVector::zeros(m.ncols()), DVector::zeros(m.nrows()));
        return SingularTriplet {
            value: 0.0,
            right,
            left,
        };
    }
    let mut v = start_vector(m.ncols());
    let mut mv = m * &v;
    for _ in 1..steps {
        let w = m.tr_mul(&mv);
        let norm = w.norm();
        if norm == 0.0 || !norm.is_finite() {
            break;
        }
        v = w / norm;
        mv = m * &v;
    }
    // ‖M·v‖ for a unit v: a lower bound of σ̄ at every step.
    let value = mv.norm();
    let left = if value > 0.0 { &mv / value } else { mv };
    SingularTriplet {
        value,
        right: v,
        left,
    }
}

/// The pass-to-pass matrix of the DLC (8) around a feedforward u*: the DLC learns
/// u_{k+1} − F·r = Q·A·(u_sent,k − F·y(q_k)) (A its optional moving average, Q its
/// optional Q-filter, per joint), so δu_{k+1} = Q·A·(S − J·T)·δu_k with `sent` S the
/// lifted map from the feedforward to the commands sent (identity but for the feedback
/// and the valve stops), `inverse` J the lifted derivative of F·y with respect to the
/// readings and `readings` T the lifted plant. All 3N × 3N, joint-major. With F the
/// plant's exact inverse and no stop, S = J·T and the matrix is 0: one-pass learning,
/// (10).
pub fn dlc_pass_matrix(
    sent: &DMatrix<f64>,
    inverse: &DMatrix<f64>,
    readings: &DMatrix<f64>,
    s: &crate::DlcSettings,
    dt: f64,
) -> DMatrix<f64> {
    let n = readings.nrows() / 3;
    assert!(
        [sent, inverse, readings]
            .iter()
            .all(|m| m.nrows() == 3 * n && m.ncols() == 3 * n),
        "dlc_pass_matrix needs 3N × 3N matrices"
    );
    let inner = sent - inverse * readings;
    let q = q_filter_matrix(n, dt, s.q_filter_hz);
    let filter = if s.smooth_half_width > 0 {
        &q * moving_average_matrix(n, s.smooth_half_width)
    } else {
        q
    };
    let mut m = DMatrix::zeros(3 * n, 3 * n);
    for j in 0..3 {
        m.rows_mut(j * n, n)
            .copy_from(&(&filter * inner.rows(j * n, n)));
    }
    m
}
