//! Lifted-system theory: eqs. (2), (7), (9), (10) on a simulated discrete SISO loop, and
//! the convergence checks.
#![allow(clippy::needless_range_loop)]

use iterdig_control::lifted::*;
use nalgebra::{DMatrix, DVector};

const N: usize = 60;
const DT: f64 = 0.01;

/// Second-order lag, relative degree 1: x1⁺ = a1·x1 + b·v, x2⁺ = a2·x2 + x1,
/// y = x1 + 0.5·x2.
struct Plant {
    a1: f64,
    a2: f64,
    b: f64,
}

const G: Plant = Plant {
    a1: 0.8,
    a2: 0.6,
    b: 0.4,
};
const KP: f64 = 0.7;

impl Plant {
    /// Run t = 0..N−1 with command u(t) = kp·(r(t) − y(t)) + w(t) and plant input
    /// u + dist; returns the commands sent (without `dist`) and y(1..=N).
    fn run(
        &self,
        kp: f64,
        r: &DVector<f64>,
        w: &DVector<f64>,
        dist: &DVector<f64>,
    ) -> (DVector<f64>, DVector<f64>) {
        let (mut x1, mut x2) = (0.0, 0.0);
        let mut y = DVector::zeros(N);
        let mut sent = DVector::zeros(N);
        for t in 0..N {
            let yt = x1 + 0.5 * x2;
            let u = kp * (r[t] - yt) + w[t];
            sent[t] = u;
            let v = u + dist[t];
            let nx1 = self.a1 * x1 + self.b * v;
            let nx2 = self.a2 * x2 + x1;
            x1 = nx1;
            x2 = nx2;
            y[t] = x1 + 0.5 * x2;
        }
        (sent, y)
    }
}

fn impulse() -> DVector<f64> {
    let mut e = DVector::zeros(N);
    e[0] = 1.0;
    e
}

fn disturbance(k: usize) -> DVector<f64> {
    DVector::from_fn(N, |t, _| {
        let s = t as f64 / N as f64;
        -(0.5 + 0.15 * k as f64) * (std::f64::consts::PI * s).sin()
            + 0.05 * (k as f64 * s * 7.0).cos()
    })
}

/// Reference on the input grid t = 0..N−1 (used by the feedback) and on the output grid
/// 1..=N (the error). Rest-to-rest with r(0) = 0.
fn reference() -> (DVector<f64>, DVector<f64>) {
    let f = |t: usize| {
        let s = t as f64 / N as f64;
        0.5 - 0.5 * (std::f64::consts::PI * s).cos()
    };
    (
        DVector::from_fn(N, |t, _| f(t)),
        DVector::from_fn(N, |t, _| f(t + 1)),
    )
}

/// T = G/(1+CG) and T_r = CG/(1+CG) from the closed loop's impulse responses.
fn lifted_closed_loop() -> (DMatrix<f64>, DMatrix<f64>) {
    let z = DVector::zeros(N);
    let (_, t_markov) = G.run(KP, &z, &impulse(), &z);
    let (_, tr_markov) = G.run(KP, &impulse(), &z, &z);
    (
        toeplitz_lower(t_markov.as_slice(), N),
        toeplitz_lower(tr_markov.as_slice(), N),
    )
}

fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn toeplitz_layout() {
    let t = toeplitz_lower(&[1.0, 2.0, 3.0], 4);
    #[rustfmt::skip]
    let want = DMatrix::from_row_slice(4, 4, &[
        1.0, 0.0, 0.0, 0.0,
        2.0, 1.0, 0.0, 0.0,
        3.0, 2.0, 1.0, 0.0,
        0.0, 3.0, 2.0, 1.0,
    ]);
    assert_eq!(t, want);
}

#[test]
fn a_ilc_error_recursion_eq7_holds_to_machine_precision() {
    let (t, tr) = lifted_closed_loop();
    let (r_in, r_out) = reference();
    // (2): the lifted model reproduces the simulated loop.
    let w = disturbance(9);
    let dd = disturbance(3);
    let (_, y) = G.run(KP, &r_in, &w, &dd);
    assert!(rel(&y, &(&t * (&w + &dd) + &tr * &r_in)) < 1e-13);

    // The IlcController's PD learning function (non-causal moving average); the one-step
    // lead is implicit in the grids (u(t) learns from e(t+1)).
    let l = pd_learning_matrix(N, DT, 0.8, 0.004, 2, 0);
    let m = ilc_iteration_matrix(&t, &l);
    let mut u = DVector::zeros(N);
    let mut d_prev = disturbance(1);
    let (_, y) = G.run(KP, &r_in, &u, &d_prev);
    let mut e = &r_out - y;
    for k in 2..=10 {
        u += &l * &e; // (5)
        let d = disturbance(k);
        let (_, y) = G.run(KP, &r_in, &u, &d);
        let e_next = &r_out - y;
        let predicted = &m * &e - &t * (&d - &d_prev); // (7)
        let err = rel(&e_next, &predicted);
        assert!(err < 1e-12, "pass {k}: {err}");
        e = e_next;
        d_prev = d;
    }
    // M of this PD-type law with lead has no closed-form spectral radius, so ρ is
    // checked where it is known exactly: the P-type case below. Known value, P-type case (Arimoto, Kawamura & Miyazaki, "Bettering operation of
    // robots by learning", 1984): T is lower triangular (causal), so M = I − p·T is too
    // and its spectral radius is |1 − p·T₁₁| exactly.
    for i in 0..N {
        for j in i + 1..N {
            assert_eq!(t[(i, j)], 0.0, "T not causal at ({i}, {j})");
        }
    }
    assert!(t[(0, 0)] != 0.0);
    // p = 1.5/T₁₁ puts every eigenvalue at 1 − 1.5 = −0.5: ρ = 0.5 (a negative eigenvalue).
    let p = 1.5 / t[(0, 0)];
    let mp = ilc_iteration_matrix(&t, &pd_learning_matrix(N, DT, p, 0.0, 2, 0));
    let want = (1.0 - p * t[(0, 0)]).abs();
    assert!((want - 0.5).abs() < 1e-15);
    let rho = check_convergence(&mp).spectral_radius;
    assert!(
        (rho - want).abs() < 1e-9 * want.max(1e-300),
        "{rho} vs {want}"
    );
}

#[test]
fn b_dlc_with_exact_inverse_eq10_and_one_step_convergence() {
    let (t, _) = lifted_closed_loop();
    let z = DVector::zeros(N);
    let (_, g_markov) = G.run(0.0, &z, &impulse(), &z);
    let g = toeplitz_lower(g_markov.as_slice(), N);
    let f = g.try_inverse().expect("first Markov parameter b != 0");
    let (r_in, r_out) = reference();
    let ff = &f * &r_out; // F·r
                          // disturbance changes for 5 passes, then repeats
    let ds: Vec<DVector<f64>> = (1..=8).map(|k| disturbance(k.min(5))).collect();
    let mut learned = DVector::zeros(N); // u_1 = 0
    for (k, d) in ds.iter().enumerate() {
        let (sent, y) = G.run(KP, &r_in, &(&ff + &learned), d);
        let e = &r_out - &y;
        if k > 0 {
            // (10): e_{k+1} = −T(d_{k+1} − d_k)
            let predicted = -(&t * (d - &ds[k - 1]));
            assert!((&e - &predicted).amax() < 1e-12, "pass {}", k + 1);
        }
        if k >= 5 {
            assert!(e.amax() < 1e-9, "pass {}: {}", k + 1, e.amax());
        } else {
            assert!(e.amax() > 1e-3);
        }
        // (8): u_{k+1} = (u_actual)_k − F·y_k with u_actual = C·e + F·r + u_k (= sent)
        learned = &sent - &f * &y;
        assert!((&learned + d).amax() < 1e-9, "learned = −d");
    }
    // (9) with F = G⁻¹: 1 − T(F + C) = 0. C reaches the output grid through a one-sample
    // shift S (u(t) sees y(t)).
    let s = DMatrix::from_fn(N, N, |i, j| if i == j + 1 { 1.0 } else { 0.0 });
    let m = ilc_iteration_matrix(&t, &(&f + &s * KP));
    assert!(m.amax() < 1e-9);
    let rep = check_convergence(&m);
    assert!(rep.spectral_radius < 1e-9 && rep.monotone);
}

/// P(z) = z/(z − 0.9)²: h_m = m·0.9^(m−1), m ≥ 1; L = 0.5; N = 50.
fn classic() -> DMatrix<f64> {
    let markov: Vec<f64> = (1..=50)
        .map(|m: i32| m as f64 * 0.9f64.powi(m - 1))
        .collect();
    DMatrix::identity(50, 50) - toeplitz_lower(&markov, 50) * 0.5
}

#[test]
fn c_stable_but_not_monotone_classic_example() {
    let m = classic();
    let rep = check_convergence(&m);
    eprintln!("{rep}");
    assert!((rep.spectral_radius - 0.5).abs() < 1e-15);
    assert!(rep.max_singular_value > 10.0, "{}", rep.max_singular_value);
    assert!(rep.asymptotically_stable && !rep.monotone && rep.stable_but_not_monotone());
    assert_eq!(rep.warning(), Some(ConvergenceReport::NOT_MONOTONE));
    assert!(rep.to_string().contains("stable but not monotone"));
    // The transient: ‖e_k‖ grows by orders of magnitude before it decays.
    let mut e = DVector::from_element(50, 1.0);
    let e0 = e.norm();
    let mut peak = (0usize, e0);
    let mut k_small = None;
    for k in 1..=5000 {
        e = &m * &e;
        let n = e.norm();
        if n > peak.1 {
            peak = (k, n);
        }
        if k_small.is_none() && k > peak.0 && n < 1e-3 * e0 {
            k_small = Some(k);
        }
    }
    eprintln!(
        "peak |e|/|e0| = {:e} at pass {}, below 1e-3 at pass {:?}",
        peak.1 / e0,
        peak.0,
        k_small
    );
    // The classic transient-growth example: ~1e10-fold by iteration ~12 (here 1.2e11 at pass 13)
    assert!(peak.1 / e0 > 1e9 && (8..=20).contains(&peak.0));
    assert!(k_small.is_some(), "the iteration eventually converges");
}

#[test]
fn d_monotone_case_passes() {
    // P(z) = 0.5/(z − 0.5): h_m = 0.5^m; L = 1 → ‖1 − zP‖∞ = 2/3.
    let markov: Vec<f64> = (1..=40).map(|m| 0.5f64.powi(m)).collect();
    let m = DMatrix::identity(40, 40) - toeplitz_lower(&markov, 40);
    let rep = check_convergence(&m);
    assert!(
        rep.asymptotically_stable && rep.monotone && rep.warning().is_none(),
        "{rep}"
    );
    assert!((rep.spectral_radius - 0.5).abs() < 1e-15);
    assert!(rep.max_singular_value < 2.0 / 3.0 + 1e-9);
    let mut e = DVector::from_fn(40, |i, _| (i as f64 * 0.3).sin() + 1.0);
    for _ in 0..30 {
        let next = &m * &e;
        assert!(next.norm() < e.norm());
        e = next;
    }
}

/// S·D·S⁻¹ with D diagonal (`diag(i)`) but for its last 2×2 block, the rotation-scaling
/// of the pair 0.9·e^{±0.5i}: eigenvalues known by construction.
fn similar_with_a_pair(s: &DMatrix<f64>, diag: impl Fn(usize) -> f64) -> DMatrix<f64> {
    let n = s.nrows();
    let mut d = DMatrix::zeros(n, n);
    for i in 0..n - 2 {
        d[(i, i)] = diag(i);
    }
    let (c, si) = (0.9 * 0.5f64.cos(), 0.9 * 0.5f64.sin());
    d[(n - 2, n - 2)] = c;
    d[(n - 2, n - 1)] = -si;
    d[(n - 1, n - 2)] = si;
    d[(n - 1, n - 1)] = c;
    s * d * s.clone().try_inverse().unwrap()
}

#[test]
fn non_triangular_matrices_use_the_general_eigen_solver() {
    // M = S·D·S⁻¹ with known eigenvalues, largest modulus 0.9 (a complex pair).
    let n = 12;
    let s = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            1.0
        } else {
            0.1 * ((i * 7 + j * 3) % 5) as f64 - 0.2
        }
    });
    let m = similar_with_a_pair(&s, |i| 0.8 - 0.1 * i as f64);
    let rep = check_convergence(&m);
    assert!(
        (rep.spectral_radius - 0.9).abs() < 1e-9,
        "{}",
        rep.spectral_radius
    );
    // The PD learning matrix with a centred average is not triangular.
    let l = pd_learning_matrix(20, DT, 1.0, 0.01, 3, 0);
    assert!(l[(6, 9)] != 0.0 && l[(9, 6)] != 0.0);
    let ma = moving_average_matrix(20, 3);
    for i in 0..20 {
        assert!((ma.row(i).sum() - 1.0).abs() < 1e-12);
    }
    assert!(ma[(5, 8)] != 0.0 && ma[(8, 5)] != 0.0);
}

#[test]
fn the_growth_estimate_of_rho_agrees_with_the_schur_form() {
    // A dense non-symmetric matrix, and one whose dominant eigenvalues are a complex
    // pair (0.9·e^{±0.5i}) with a real 0.85 close behind.
    let n = 40;
    let a = DMatrix::from_fn(n, n, |i, j| (((i * 31 + j * 17) % 23) as f64 - 11.0) / 60.0);
    let exact = spectral_radius(&a);
    let est = spectral_radius_by_growth(&a, 600);
    // The growth over a window of W steps oscillates with the angle of a complex pair
    // or the beat of close moduli: the estimate's error goes as 1/W (here 1.1e-3 of ρ
    // at W = 200, 600 steps).
    assert!((est - exact).abs() < 2e-3 * exact, "{est} vs {exact}");
    let basis = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            2.0
        } else {
            ((i + 2 * j) % 5) as f64 / 10.0
        }
    });
    let m = similar_with_a_pair(&basis, |i| 0.85 - 0.01 * i as f64);
    let est = spectral_radius_by_growth(&m, 3000);
    assert!((est - 0.9).abs() < 2e-3 * 0.9, "{est}");
}

#[test]
fn the_power_method_gives_the_largest_singular_triplet_of_the_svd() {
    // Oracle: nalgebra's SVD. The dense non-symmetric matrix of the growth test, the
    // classic stable-but-not-monotone example (σ̄ = 38.3 at ρ = 0.5) and a matrix with
    // σ₂/σ̄ = 0.95 (slow: the error falls as 0.95^(2·steps)).
    let n = 40;
    let dense = DMatrix::from_fn(n, n, |i, j| (((i * 31 + j * 17) % 23) as f64 - 11.0) / 60.0);
    let q = DMatrix::from_fn(n, n, |i, j| {
        ((i * 5 + j * 11) % 7) as f64 - 3.0 + if i == j { 9.0 } else { 0.0 }
    })
    .qr()
    .q();
    let close = &q
        * DMatrix::from_diagonal(&DVector::from_fn(n, |i, _| 2.0 * 0.95f64.powi(i as i32)))
        * q.transpose();
    for (name, m, steps) in [
        ("dense", dense, 1000),
        ("classic", classic(), 200),
        ("close", close, 400),
    ] {
        let svd = m.clone().svd(true, true);
        let exact = svd.singular_values.max();
        let t = largest_singular_triplet(&m, steps);
        let mut sv: Vec<f64> = svd.singular_values.iter().copied().collect();
        sv.sort_by(|a, b| b.total_cmp(a));
        eprintln!(
            "{name}: sigma2/sigma1 {:.4}, rel error {:e}, |M^T u - s v| {:e}",
            sv[1] / sv[0],
            (exact - t.value) / exact,
            (m.tr_mul(&t.left) - &t.right * t.value).norm() / exact
        );
        // Measured relative errors 8.9e-16 / 3.7e-16 / 1.8e-15 (σ₂/σ̄ = 0.987, 0.603,
        // 0.950); the dense one at 200 steps is 4.9e-6 off, as (σ₂/σ̄)^(2·steps) says.
        // ‖M·v‖ is a lower bound of σ̄ by construction.
        assert!(
            t.value <= exact * (1.0 + 1e-14),
            "{name}: {} > {exact}",
            t.value
        );
        assert!(
            exact - t.value < 1e-12 * exact,
            "{name}: {} vs {exact}",
            t.value
        );
        assert!((t.right.norm() - 1.0).abs() < 1e-12 && (t.left.norm() - 1.0).abs() < 1e-12);
        assert!(
            (&m * &t.right - &t.left * t.value).norm() < 1e-12 * exact,
            "{name}: M v = σ u"
        );
        // Measured ≤ 2.7e-13 of σ̄ (dense).
        assert!(
            (m.tr_mul(&t.left) - &t.right * t.value).norm() < 1e-10 * exact,
            "{name}: Mᵀ u = σ v"
        );
    }
    assert!((largest_singular_triplet(&classic(), 200).value - 38.3).abs() < 0.05);
    assert_eq!(
        largest_singular_triplet(&DMatrix::zeros(0, 0), 5).value,
        0.0
    );
    assert_eq!(
        largest_singular_triplet(&DMatrix::zeros(3, 3), 5).value,
        0.0
    );
}
