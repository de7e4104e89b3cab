//! Offline, zero-phase smoothing and differentiation of sampled signals.
//!
//! Two users in iterdig:
//!
//! * the disturbance extraction, equation (11) of Maeda & Rye (2012),
//!   `u_dist = u_actual − F·y`: the recorded encoder positions `y` (100 Hz, quantised to
//!   ~1e-4 rad with ~1e-4 rad of noise) must be turned into q, q̇, q̈ for the inverse model
//!   F. The paper stresses that accelerations "are not adequately recovered by
//!   differentiation and causal filtering of position encoder signals"; because the
//!   extraction runs *offline* on a whole pass, non-causal, zero-phase estimators can be
//!   used instead, which introduce no time lag between `u_actual` and `F·y`;
//! * the learning controllers, whose velocity error is "filtered by a moving-average
//!   smoothing method" (Sec. IV of the paper): [`moving_average_centered`].
//!
//! All functions take a slice of samples taken every `dt` seconds and return vectors of
//! the same length. None allocates anything but its output vectors and, for the
//! Savitzky–Golay fit, one table of window weights; all are O(N·h·order) or better.
//!
//! ## Centred moving average
//! `y_i = (1/(2r+1)) Σ_{j=-r..r} x_{i+j}` with `r = min(h, i, N−1−i)`: the window shrinks
//! symmetrically at the ends, so the filter is zero-phase everywhere (a ramp is passed
//! unchanged, also at the ends).
//!
//! ## Savitzky–Golay smoothing and differentiation
//! Savitzky & Golay (1964), "Smoothing and differentiation of data by simplified least
//! squares procedures", Anal. Chem. 36(8):1627–1639. Around each sample a polynomial of
//! degree `n` is fitted by least squares to the `2m+1` samples of a window, and its value
//! and derivatives are evaluated. The fit is expressed in Gram (discrete orthogonal)
//! polynomials `P_k` on the integer points `i = −m..m` (Gorry 1990, "General least-squares
//! smoothing and differentiation by the convolution (Savitzky–Golay) method", Anal. Chem.
//! 62(6):570–573), which needs no matrix inversion and is well conditioned:
//!
//! ```text
//! P_0(i) = 1,  P_{-1}(i) = 0,
//! P_k(i) = 2(2k−1)/(k(2m−k+1)) · i·P_{k−1}(i) − (k−1)(2m+k)/(k(2m−k+1)) · P_{k−2}(i)
//! a_k    = (2k+1)·(2m)^(k) / (2m+k+1)^(k+1) · Σ_i P_k(i)·x_i      (a^(b) = a(a−1)…(a−b+1))
//! p^(s)(t) = Σ_{k=0..n} a_k · P_k^(s)(t) / dt^s
//! ```
//!
//! where the derivatives `P_k^(s)` follow from differentiating the recurrence. In the
//! interior the window is centred (`t = 0`): symmetric weights, zero phase. At the first
//! and last `m` samples the polynomial fitted to the first / last `2m+1` samples is
//! evaluated at the end positions (`t = −m..−1`, resp. `1..m`), so there is neither phase
//! lag nor a reflection artefact; the price is more noise at the ends. The estimator is
//! exact for polynomials of degree ≤ `n`, everywhere.
//!
//! ## Forward–backward Butterworth
//! A 2nd-order Butterworth low-pass is discretised with the bilinear transform and
//! frequency prewarping, `K = tan(π·f_c·dt)`:
//!
//! ```text
//! H(z) = K²(1 + 2z⁻¹ + z⁻²) / ((1 + √2K + K²) + 2(K² − 1)z⁻¹ + (1 − √2K + K²)z⁻²)
//! ```
//!
//! so that `|H(e^{j2πf_c·dt})|² = 1/2` exactly and `H(1) = 1`. [`filtfilt_lowpass`] runs it
//! forward, then backward (Gustafsson's "filtfilt", as in MATLAB/SciPy): the result is
//! zero-phase with amplitude response `|H|²` (so −6 dB at `f_c`: amplitude 1/2, power
//! `|H|⁴` = 1/4). The ends are padded ([`Padding`]): by odd reflection (`2x_0 − x_j`,
//! a generic signal whose past is unknown) or by zeros (a signal that is zero outside
//! the record, such as a learned command or a disturbance of a pass that starts and ends
//! at rest, [`filtfilt_lowpass_padded`]); each pass starts from the steady state of its
//! first (padded) input, which removes most start-up transients.
//!
//! ## A pass that starts and ends at rest
//! An arm at rest before t = 0 and after the last sample has a constant position there.
//! [`smooth_derivatives_at_rest`] prepends and appends `h` copies of the first and last
//! reading before the Savitzky–Golay fit and crops them afterwards, so every sample of
//! the pass gets the centred (interior) estimator instead of the one-sided end fits,
//! whose noise gain is several times larger.
//!
//! ## Central differences
//! `ẋ_i = (x_{i+1} − x_{i−1})/(2dt)`, with the one-sided second-order formulas
//! `(−3x_0 + 4x_1 − x_2)/(2dt)` and `(3x_{N−1} − 4x_{N−2} + x_{N−3})/(2dt)` at the ends;
//! exact for quadratics.

/// Largest polynomial order accepted by [`savgol_smooth_diff`] (higher orders are of no
/// use for smoothing, and the fixed bound keeps the per-window coefficients in arrays).
pub const SAVGOL_MAX_ORDER: usize = 10;

/// A smoothed signal and its first and second time derivatives, all sampled like the
/// input (units: those of the input, per second, per second²).
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothDiff {
    /// Smoothed value.
    pub value: Vec<f64>,
    /// First derivative, per second.
    pub first: Vec<f64>,
    /// Second derivative, per second².
    pub second: Vec<f64>,
}

/// Centred moving average over `2·half_width + 1` samples.
///
/// At the ends the window shrinks symmetrically (`r = min(h, i, N−1−i)`), so the
/// filter stays zero-phase: the first and last samples are returned unchanged and a
/// linear ramp passes exactly. `half_width = 0` returns a copy.
pub fn moving_average_centered(x: &[f64], half_width: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let r = half_width.min(i).min(n - 1 - i);
        let sum: f64 = x[i - r..=i + r].iter().sum();
        out.push(sum / (2 * r + 1) as f64);
    }
    out
}

/// Coefficient `(2k+1)·(2m)^(k) / (2m+k+1)^(k+1)` of the Gram expansion (the inverse
/// squared norm of `P_k` on `−m..m`), computed as a product of ratios to avoid overflow.
fn gram_norm_inv(m: usize, k: usize) -> f64 {
    let two_m = (2 * m) as f64;
    let mut c = (2 * k + 1) as f64 / (two_m + k as f64 + 1.0);
    for j in 0..k {
        c *= (two_m - j as f64) / (two_m + (k - j) as f64);
    }
    c
}

/// The factors of the three-term recurrence `P_k = a·i·P_{k−1} − b·P_{k−2}` on `−m..m`
/// (module doc): `a = 2(2k−1)/(k(2m−k+1))`, `b = (k−1)(2m+k)/(k(2m−k+1))`, `k ≥ 1`.
#[inline]
fn gram_recurrence(m: usize, k: usize) -> (f64, f64) {
    let (mm, kf) = (m as f64, k as f64);
    let den = kf * (2.0 * mm - kf + 1.0);
    let a = 2.0 * (2.0 * kf - 1.0) / den;
    let b = (kf - 1.0) * (2.0 * mm + kf) / den;
    (a, b)
}

/// Gram polynomials `P_0..P_n` on `−m..m` and their first two derivatives at `t`:
/// `out[k] = [P_k(t), P_k'(t), P_k''(t)]`.
fn gram_at(t: f64, m: usize, n: usize, out: &mut [[f64; 3]; SAVGOL_MAX_ORDER + 1]) {
    out[0] = [1.0, 0.0, 0.0];
    if n == 0 {
        return;
    }
    for k in 1..=n {
        let (a, b) = gram_recurrence(m, k);
        let p1 = out[k - 1];
        let p2 = if k >= 2 { out[k - 2] } else { [0.0; 3] };
        out[k] = [
            a * t * p1[0] - b * p2[0],
            a * (t * p1[1] + p1[0]) - b * p2[1],
            a * (t * p1[2] + 2.0 * p1[1]) - b * p2[2],
        ];
    }
}

/// Gram polynomial values `P_0(i)..P_n(i)` only (the fitting side of the projection).
#[inline]
fn gram_values(i: f64, m: usize, n: usize, out: &mut [f64; SAVGOL_MAX_ORDER + 1]) {
    out[0] = 1.0;
    for k in 1..=n {
        let (a, b) = gram_recurrence(m, k);
        let p2 = if k >= 2 { out[k - 2] } else { 0.0 };
        out[k] = a * i * out[k - 1] - b * p2;
    }
}

/// What a Savitzky–Golay fit of a signal of `len` samples fixes before it sees the
/// samples: the half width `m` and degree `n` (both shrunk for a short signal), the
/// inverse Gram norms, and the basis at the window centre, which every interior sample
/// uses.
struct GramFit {
    m: usize,
    n: usize,
    len: usize,
    norm: [f64; SAVGOL_MAX_ORDER + 1],
    centre: [[f64; 3]; SAVGOL_MAX_ORDER + 1],
    basis: [[f64; 3]; SAVGOL_MAX_ORDER + 1],
}

impl GramFit {
    /// For `len ≥ 1` samples.
    fn new(len: usize, half_width: usize, order: usize) -> Self {
        let m = half_width.min((len - 1) / 2);
        let n = order.min(2 * m);
        let mut norm = [0.0; SAVGOL_MAX_ORDER + 1];
        for (k, c) in norm.iter_mut().enumerate().take(n + 1) {
            *c = gram_norm_inv(m, k);
        }
        let mut centre = [[0.0; 3]; SAVGOL_MAX_ORDER + 1];
        gram_at(0.0, m, n, &mut centre);
        GramFit {
            m,
            n,
            len,
            norm,
            centre,
            basis: [[0.0; 3]; SAVGOL_MAX_ORDER + 1],
        }
    }

    /// Samples per window, `2m + 1`.
    fn width(&self) -> usize {
        2 * self.m + 1
    }

    /// The window of sample `i`: its first sample and the offset t of sample i from
    /// its centre (the first and last m samples keep a whole window at the end, t ≠ 0).
    fn window(&self, i: usize) -> (usize, f64) {
        let (m, w, len) = (self.m, self.width(), self.len);
        if i < m {
            (0, i as f64 - m as f64)
        } else if i + m >= len {
            (len - w, (i + w - len) as f64 - m as f64)
        } else {
            (i - m, 0.0)
        }
    }

    /// Value, first and second derivative (per sample, per sample²) at offset `t` of
    /// the fit whose Gram projections are `a` (`a_k = Σ_j P_k(j)·x_j`).
    fn eval(&mut self, a: &[f64; SAVGOL_MAX_ORDER + 1], t: f64) -> (f64, f64, f64) {
        let eval = if t == 0.0 {
            &self.centre
        } else {
            gram_at(t, self.m, self.n, &mut self.basis);
            &self.basis
        };
        let (mut v, mut d1, mut d2) = (0.0, 0.0, 0.0);
        for k in 0..=self.n {
            let ak = a[k] * self.norm[k];
            v += ak * eval[k][0];
            d1 += ak * eval[k][1];
            d2 += ak * eval[k][2];
        }
        (v, d1, d2)
    }
}

/// Savitzky–Golay smoothing and first/second differentiation (zero phase).
///
/// A polynomial of degree `order` is fitted by least squares to each window of
/// `2·half_width + 1` samples; value, first and second derivative are evaluated at the
/// window centre in the interior, and at the actual sample position for the first and
/// last `half_width` samples (fit to the first / last `2h+1` samples: no phase lag, no
/// reflection artefact). Exact for polynomials of degree ≤ `order`. For `order < 2` the
/// second derivative is identically 0 (and the first for `order = 0`).
///
/// Signals shorter than the window are handled by shrinking it to the largest odd
/// window that fits (`h' = (N−1)/2`, `order' = min(order, 2h')`).
///
/// **How it is computed.** The Gram values `P_k(j)`, `j = −m..m`, `k ≤ n`, depend only
/// on `(m, n)`, not on the sample: they are tabulated once per call (a table of
/// `(2m+1)·(n+1)` numbers, by the recurrence of the module doc) instead of being
/// re-derived, with their divisions, for every tap of every window. Each window's
/// projection is then `a_k = Σ_j P_k(j)·x_{s+j}`, summed in the same order `j = −m..m`
/// from 0, with the same products, so the result is bit-for-bit the one of the
/// per-window recurrence (test `savgol_table_matches_per_window_recurrence_bitwise`).
/// (Folding the projection and the evaluation into one convolution weight per tap,
/// `y_i = Σ_j w_j·x_{i+j}`, is cheaper still but rounds differently, docs/speed.md.)
///
/// Cost O(N·h·order); the only scratch allocation is that table.
///
/// # Panics
/// If `dt` is not finite and positive, if `order > 2·half_width` (the fit would be
/// under-determined) or if `order > SAVGOL_MAX_ORDER`.
pub fn savgol_smooth_diff(x: &[f64], dt: f64, half_width: usize, order: usize) -> SmoothDiff {
    assert!(
        dt.is_finite() && dt > 0.0,
        "dt must be finite and > 0, got {dt}"
    );
    assert!(
        order <= 2 * half_width,
        "Savitzky-Golay order {order} needs at least {} samples per window, window has {}",
        order + 1,
        2 * half_width + 1
    );
    assert!(
        order <= SAVGOL_MAX_ORDER,
        "Savitzky-Golay order {order} exceeds SAVGOL_MAX_ORDER = {SAVGOL_MAX_ORDER}"
    );
    let len = x.len();
    let mut out = SmoothDiff {
        value: Vec::with_capacity(len),
        first: Vec::with_capacity(len),
        second: Vec::with_capacity(len),
    };
    if len == 0 {
        return out;
    }
    let mut fit = GramFit::new(len, half_width, order);
    let (m, n, w) = (fit.m, fit.n, fit.width());

    // table[k·w + j] = P_k(j − m): one row of window weights per Gram polynomial.
    let mut table = vec![0.0; (n + 1) * w];
    let mut pk = [0.0; SAVGOL_MAX_ORDER + 1];
    for j in 0..w {
        gram_values(j as f64 - m as f64, m, n, &mut pk);
        for k in 0..=n {
            table[k * w + j] = pk[k];
        }
    }
    let inv_dt = 1.0 / dt;
    let inv_dt2 = inv_dt * inv_dt;

    for i in 0..len {
        let (start, t) = fit.window(i);
        // Gram projection coefficients a_k of the window, each summed over j in order.
        let window = &x[start..start + w];
        let mut a = [0.0; SAVGOL_MAX_ORDER + 1];
        for (ak, row) in a.iter_mut().zip(table.chunks_exact(w)) {
            *ak = row
                .iter()
                .zip(window)
                .fold(0.0, |acc, (p, xj)| acc + p * xj);
        }
        let (v, d1, d2) = fit.eval(&a, t);
        out.value.push(v);
        out.first.push(d1 * inv_dt);
        out.second.push(d2 * inv_dt2);
    }
    out
}

/// Coefficients `(b0, b1, b2, a1, a2)` of the prewarped bilinear 2nd-order Butterworth.
fn butter2(dt: f64, cutoff_hz: f64) -> [f64; 5] {
    let k = (std::f64::consts::PI * cutoff_hz * dt).tan();
    let s2 = std::f64::consts::SQRT_2;
    let norm = 1.0 / (1.0 + s2 * k + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - s2 * k + k * k) * norm,
    ]
}

/// Runs the biquad (transposed direct form II) in place over `buf`, forward or
/// backward, starting from the steady state of its first input sample.
fn biquad_in_place(buf: &mut [f64], c: [f64; 5], backward: bool) {
    let [b0, b1, b2, a1, a2] = c;
    let len = buf.len();
    if len == 0 {
        return;
    }
    let x0 = if backward { buf[len - 1] } else { buf[0] };
    // Steady state for a constant input x0 (DC gain is exactly 1).
    let mut z1 = (1.0 - b0) * x0;
    let mut z2 = (b2 - a2) * x0;
    let mut step = |v: &mut f64| {
        let x = *v;
        let y = b0 * x + z1;
        z1 = b1 * x - a1 * y + z2;
        z2 = b2 * x - a2 * y;
        *v = y;
    };
    if backward {
        buf.iter_mut().rev().for_each(&mut step);
    } else {
        buf.iter_mut().for_each(&mut step);
    }
}

/// Zero-phase low-pass: 2nd-order Butterworth (bilinear transform with prewarping)
/// applied forward and backward.
///
/// The magnitude response is `|H(f)|²` of the single filter: 1 at DC (a constant passes
/// exactly); at `cutoff_hz` the amplitude gain is 1/2 and the power gain 1/4 (twice
/// −3 dB); above, the amplitude falls as `f⁻⁴`. Both ends are padded by odd reflection
/// over `min(N−1, max(9, ⌈2.7/(f_c·dt)⌉))` samples (about twelve time constants
/// `√2/(2π·f_c)` of the filter) and each pass starts from steady state, so start-up
/// transients are small (a unit-slope ramp deviates by < 1e-5 at the ends). The output vector is the only allocation (it holds the padding
/// while filtering).
///
/// # Panics
/// If `dt` is not finite and positive or `cutoff_hz` is not in `(0, 1/(2·dt))`.
pub fn filtfilt_lowpass(x: &[f64], dt: f64, cutoff_hz: f64) -> Vec<f64> {
    filtfilt_lowpass_padded(x, dt, cutoff_hz, Padding::OddReflection)
}

/// How [`filtfilt_lowpass_padded`] extends a record beyond its ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Padding {
    /// Odd reflection about the end values, `2x_0 − x_j` (a ramp stays a ramp; the end
    /// samples are returned almost unchanged).
    OddReflection,
    /// Zeros: the signal is zero outside the record (e.g. a learned command or a
    /// disturbance of a pass that starts and ends at rest). A nonzero end value is
    /// smoothed toward zero like any other step.
    Zero,
}

/// Zero-phase low-pass as [`filtfilt_lowpass`], with the ends extended by `padding`
/// over `min(max(N − 1, 1), max(9, ⌈2.7/(f_c·dt)⌉))` samples for odd reflection and
/// `max(9, ⌈2.7/(f_c·dt)⌉)` zeros (about twelve time constants of the filter).
///
/// # Panics
/// If `dt` is not finite and positive or `cutoff_hz` is not in `(0, 1/(2·dt))`.
pub fn filtfilt_lowpass_padded(x: &[f64], dt: f64, cutoff_hz: f64, padding: Padding) -> Vec<f64> {
    assert!(
        dt.is_finite() && dt > 0.0,
        "dt must be finite and > 0, got {dt}"
    );
    let nyquist = 0.5 / dt;
    assert!(
        cutoff_hz > 0.0 && cutoff_hz < nyquist,
        "cutoff {cutoff_hz} Hz must be in (0, {nyquist}) Hz (Nyquist)"
    );
    let len = x.len();
    let pad_wanted = (2.7 / (cutoff_hz * dt)).ceil().max(9.0) as usize;
    let mut buf;
    let pad;
    match padding {
        Padding::OddReflection => {
            if len < 2 {
                return x.to_vec();
            }
            pad = pad_wanted.min(len - 1);
            buf = Vec::with_capacity(len + 2 * pad);
            let (first, last) = (x[0], x[len - 1]);
            buf.extend((1..=pad).rev().map(|j| 2.0 * first - x[j]));
            buf.extend_from_slice(x);
            buf.extend((1..=pad).map(|j| 2.0 * last - x[len - 1 - j]));
        }
        Padding::Zero => {
            if len == 0 {
                return Vec::new();
            }
            pad = pad_wanted;
            buf = vec![0.0; len + 2 * pad];
            buf[pad..pad + len].copy_from_slice(x);
        }
    }
    let c = butter2(dt, cutoff_hz);
    biquad_in_place(&mut buf, c, false);
    biquad_in_place(&mut buf, c, true);
    buf.copy_within(pad..pad + len, 0);
    buf.truncate(len);
    buf
}

/// [`smooth_derivatives`] of a pass during which the arm starts and ends at rest: the
/// record is extended by `settings.half_width` copies of its first reading before t = 0
/// and of its last reading after the end (the arm does not move there), fitted, and
/// cropped, so that every sample is estimated by the centred Savitzky–Golay weights.
/// Exact for a polynomial of degree ≤ `order` that is flat (constant) near both ends.
pub fn smooth_derivatives_at_rest(y: &[f64], dt: f64, settings: &DiffSettings) -> SmoothDiff {
    let n = y.len();
    if n == 0 {
        return smooth_derivatives(y, dt, settings);
    }
    let h = settings.half_width;
    let mut padded = Vec::with_capacity(n + 2 * h);
    padded.resize(h, y[0]);
    padded.extend_from_slice(y);
    padded.resize(n + 2 * h, y[n - 1]);
    let sd = savgol_smooth_diff(&padded, dt, h, settings.order);
    let crop = |v: Vec<f64>| v[h..h + n].to_vec();
    SmoothDiff {
        value: crop(sd.value),
        first: crop(sd.first),
        second: crop(sd.second),
    }
}

/// First derivative by central differences, second-order one-sided at the ends.
///
/// Exact for quadratics when `N ≥ 3`; `N = 2` gives the forward difference at both
/// samples, `N ≤ 1` gives zeros.
pub fn central_difference(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    match n {
        0 => Vec::new(),
        1 => vec![0.0],
        2 => {
            let d = (x[1] - x[0]) / dt;
            vec![d, d]
        }
        _ => {
            let h2 = 0.5 / dt;
            let mut out = Vec::with_capacity(n);
            out.push((-3.0 * x[0] + 4.0 * x[1] - x[2]) * h2);
            out.extend(x.windows(3).map(|w| (w[2] - w[0]) * h2));
            out.push((3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) * h2);
            out
        }
    }
}

/// Settings of [`smooth_derivatives`]: a Savitzky–Golay fit.
///
/// The default (`half_width = 10`, `order = 3`, i.e. a 21-sample = 0.21 s window at
/// 100 Hz) is chosen for the encoder logs of a slow excavator arm:
///
/// * **signal**: joint motion during a cut has a bandwidth of ~1–2 Hz. The cubic fit
///   over 21 samples has its −3 dB point near `(n+1)/(3.2h − 4.6)·f_s/2 ≈ 7 Hz` (Schafer
///   2011, "What is a Savitzky–Golay filter?", IEEE Signal Proc. Mag. 28(4)). Measured
///   gains (tests `savgol_recovers_sine_derivative_amplitudes`): at 1 Hz q 0.999,
///   q̇ 1.000, q̈ 0.970; at 2 Hz q 0.990, q̇ 0.995, q̈ 0.88. Any cubic is reproduced
///   exactly, so slow accelerations are unbiased;
/// * **noise**: quantisation to ~1e-4 rad plus ~1e-4 rad of noise is σ ≈ 1e-4 rad per
///   sample, white. Plain differences at 100 Hz would give σ_q̇ = σ/(√2·dt) ≈ 7e-3 rad/s
///   and second differences σ_q̈ = √6·σ/dt² ≈ 2.4 rad/s², as large as the accelerations of
///   the motion. The white-noise gains `√Σw²` of the default weights are 0.328 (q),
///   0.0908/dt (q̇) and 0.01335/dt² (q̈), i.e. σ_q ≈ 3.3e-5 rad, σ_q̇ ≈ 9e-4 rad/s and
///   σ_q̈ ≈ 0.013 rad/s² (test `default_settings_noise_gains`).
///
/// Trade-offs (100 Hz, σ = 1e-4 rad): `h = 12, order = 5` keeps q̈ at 0.99 at 2 Hz for
/// σ_q̈ ≈ 0.03 rad/s²; `h = 15, order = 3` nearly halves the q̇ noise but drops q̈ to 0.76
/// at 2 Hz. Within `h` samples of the ends the estimates are noisier (the fit
/// is evaluated off-centre), unless the record starts and ends at rest
/// ([`smooth_derivatives_at_rest`]). Passes shorter than the window are handled, see
/// [`savgol_smooth_diff`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffSettings {
    /// Half width `h` of the Savitzky–Golay window (window = 2h+1 samples).
    pub half_width: usize,
    /// Degree of the local polynomial (≤ 2h and ≤ [`SAVGOL_MAX_ORDER`]).
    pub order: usize,
}

impl Default for DiffSettings {
    fn default() -> Self {
        Self {
            half_width: 10,
            order: 3,
        }
    }
}

/// Smoothed positions, velocities and accelerations of a sampled position signal
/// (e.g. one joint's encoder angle), zero-phase; see [`DiffSettings`].
pub fn smooth_derivatives(y: &[f64], dt: f64, settings: &DiffSettings) -> SmoothDiff {
    savgol_smooth_diff(y, dt, settings.half_width, settings.order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    /// Small deterministic generator (SplitMix64) so tests need nothing outside std.
    struct Noise(u64);
    impl Noise {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Standard normal by Box–Muller.
        fn normal(&mut self) -> f64 {
            let u1 = self.uniform().max(1e-300);
            let u2 = self.uniform();
            (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
        }
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    /// Least-squares amplitude of a sinusoid of known frequency over a sample range.
    fn sine_amplitude(x: &[f64], dt: f64, f: f64, range: std::ops::Range<usize>) -> f64 {
        let (mut ss, mut sc, mut cc, mut xs, mut xc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in range {
            let w = 2.0 * PI * f * i as f64 * dt;
            let (s, c) = w.sin_cos();
            ss += s * s;
            sc += s * c;
            cc += c * c;
            xs += x[i] * s;
            xc += x[i] * c;
        }
        let det = ss * cc - sc * sc;
        let a = (xs * cc - xc * sc) / det;
        let b = (xc * ss - xs * sc) / det;
        a.hypot(b)
    }

    #[test]
    fn moving_average_constant_ramp_and_ends() {
        let c = vec![2.5; 17];
        assert!(max_abs_diff(&moving_average_centered(&c, 4), &c) < 1e-15);
        let ramp: Vec<f64> = (0..30).map(|i| 0.3 * i as f64 - 1.0).collect();
        // Zero-phase, also at the shrinking ends: a ramp passes exactly.
        assert!(max_abs_diff(&moving_average_centered(&ramp, 5), &ramp) < 1e-12);
        let x = [1.0, 5.0, 3.0, 0.0, 8.0];
        let y = moving_average_centered(&x, 2);
        assert_eq!(y[0], 1.0);
        assert!((y[1] - 3.0).abs() < 1e-15); // (1+5+3)/3
        assert!((y[2] - 17.0 / 5.0).abs() < 1e-15);
        assert!((y[3] - 11.0 / 3.0).abs() < 1e-15);
        assert_eq!(y[4], 8.0);
        assert_eq!(moving_average_centered(&x, 0), x.to_vec());
        assert!(moving_average_centered(&[], 3).is_empty());
    }

    #[test]
    fn moving_average_attenuates_at_analytic_gain() {
        // Interior gain of a (2h+1)-point average at frequency f:
        // sin((2h+1)πf·dt) / ((2h+1) sin(πf·dt)).
        let (dt, f, h) = (0.01, 3.0, 5usize);
        let x: Vec<f64> = (0..2000)
            .map(|i| (2.0 * PI * f * i as f64 * dt).sin())
            .collect();
        let y = moving_average_centered(&x, h);
        let w = (2 * h + 1) as f64;
        let expected = (w * PI * f * dt).sin() / (w * (PI * f * dt).sin());
        let got = sine_amplitude(&y, dt, f, 100..1900);
        assert!((got - expected).abs() < 1e-6, "{got} vs {expected}");
    }

    #[test]
    fn savgol_differentiates_cubic_exactly_everywhere() {
        let dt = 0.01;
        let p = |t: f64| 0.7 - 1.3 * t + 2.1 * t * t - 0.9 * t * t * t;
        let dp = |t: f64| -1.3 + 4.2 * t - 2.7 * t * t;
        let ddp = |t: f64| 4.2 - 5.4 * t;
        let n = 200;
        let x: Vec<f64> = (0..n).map(|i| p(i as f64 * dt)).collect();
        for (h, order) in [(10, 3), (4, 3), (7, 4), (3, 5), (10, 6)] {
            let sd = savgol_smooth_diff(&x, dt, h, order);
            for i in 0..n {
                let t = i as f64 * dt;
                assert!(
                    (sd.value[i] - p(t)).abs() < 1e-11,
                    "h{h} o{order} value at {i}"
                );
                assert!(
                    (sd.first[i] - dp(t)).abs() < 1e-8,
                    "h{h} o{order} first at {i}"
                );
                assert!(
                    (sd.second[i] - ddp(t)).abs() < 1e-5,
                    "h{h} o{order} second at {i}: {} vs {}",
                    sd.second[i],
                    ddp(t)
                );
            }
        }
    }

    /// The straightforward per-window fit (the implementation before the Gram table):
    /// every tap's `P_k(j)` re-derived by the recurrence inside every window.
    fn savgol_per_window_oracle(x: &[f64], dt: f64, half_width: usize, order: usize) -> SmoothDiff {
        let len = x.len();
        let mut out = SmoothDiff {
            value: Vec::new(),
            first: Vec::new(),
            second: Vec::new(),
        };
        if len == 0 {
            return out;
        }
        // The window placement and the evaluation of the fit come from `GramFit`, as in
        // the fast version: what is checked is the projection, tap by tap.
        let mut fit = GramFit::new(len, half_width, order);
        let (m, n, w) = (fit.m, fit.n, fit.width());
        let mut pk = [0.0; SAVGOL_MAX_ORDER + 1];
        let (inv_dt, inv_dt2) = (1.0 / dt, 1.0 / (dt * dt));
        for i in 0..len {
            let (start, t) = fit.window(i);
            let mut a = [0.0; SAVGOL_MAX_ORDER + 1];
            for (j, &xj) in x[start..start + w].iter().enumerate() {
                gram_values(j as f64 - m as f64, m, n, &mut pk);
                for k in 0..=n {
                    a[k] += pk[k] * xj;
                }
            }
            let (v, d1, d2) = fit.eval(&a, t);
            out.value.push(v);
            out.first.push(d1 * inv_dt);
            out.second.push(d2 * inv_dt2);
        }
        out
    }

    #[test]
    fn savgol_table_matches_per_window_recurrence_bitwise() {
        let mut rng = Noise(11);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for len in [0, 1, 2, 5, 9, 40, 41, 42, 300] {
            // Encoder-like signals: a slow motion plus quantised noise, and signed zeros.
            let x: Vec<f64> = (0..len)
                .map(|i| {
                    let t = i as f64 * 0.01;
                    0.4 * (1.3 * t).sin() - 0.2 * t + (rng.normal() * 1e-4 * 1e4).round() * 1e-4
                })
                .collect();
            let mut z = vec![0.0; len];
            z.iter_mut().step_by(2).for_each(|v| *v = -0.0);
            for (h, order) in [(10, 3), (20, 3), (20, 5), (1, 2), (3, 0), (12, 10), (2, 1)] {
                for sig in [&x, &z] {
                    let got = savgol_smooth_diff(sig, 0.01, h, order);
                    let want = savgol_per_window_oracle(sig, 0.01, h, order);
                    assert_eq!(
                        bits(&got.value),
                        bits(&want.value),
                        "value, N {len} h{h} o{order}"
                    );
                    assert_eq!(
                        bits(&got.first),
                        bits(&want.first),
                        "first, N {len} h{h} o{order}"
                    );
                    assert_eq!(
                        bits(&got.second),
                        bits(&want.second),
                        "second, N {len} h{h} o{order}"
                    );
                }
            }
        }
    }

    #[test]
    fn savgol_low_orders_and_short_signals() {
        let dt = 0.1;
        let line: Vec<f64> = (0..9).map(|i| 1.0 + 2.0 * i as f64 * dt).collect();
        let sd = savgol_smooth_diff(&line, dt, 2, 1);
        assert!(max_abs_diff(&sd.value, &line) < 1e-12);
        assert!(sd.first.iter().all(|d| (d - 2.0).abs() < 1e-11));
        assert!(sd.second.iter().all(|&d| d == 0.0));
        // Order 0 = moving average with the window clamped inside the signal.
        let x = [1.0, 2.0, 6.0, 3.0, 3.0];
        let sd = savgol_smooth_diff(&x, 1.0, 1, 0);
        assert!((sd.value[0] - 3.0).abs() < 1e-15 && (sd.value[2] - 11.0 / 3.0).abs() < 1e-15);
        assert!(sd.first.iter().all(|&d| d == 0.0));
        // A signal shorter than the window: still exact for a quadratic.
        let q: Vec<f64> = (0..6).map(|i| (i as f64).powi(2)).collect();
        let sd = savgol_smooth_diff(&q, 1.0, 10, 3);
        for (i, qi) in q.iter().enumerate() {
            assert!((sd.value[i] - qi).abs() < 1e-10);
            assert!((sd.first[i] - 2.0 * i as f64).abs() < 1e-10);
            assert!((sd.second[i] - 2.0).abs() < 1e-10);
        }
        let one = savgol_smooth_diff(&[4.0], 0.01, 10, 3);
        assert_eq!((one.value[0], one.first[0], one.second[0]), (4.0, 0.0, 0.0));
        assert!(savgol_smooth_diff(&[], 0.01, 10, 3).value.is_empty());
    }

    #[test]
    fn savgol_interior_weights_match_published_table() {
        // Savitzky & Golay (1964) 5-point quadratic smoothing: (−3, 12, 17, 12, −3)/35;
        // first derivative (−2, −1, 0, 1, 2)/10; second (2, −1, −2, −1, 2)/7.
        for j in 0..5 {
            let mut e = vec![0.0; 5];
            e[j] = 1.0;
            let sd = savgol_smooth_diff(&e, 1.0, 2, 2);
            let smooth = [-3.0, 12.0, 17.0, 12.0, -3.0][j] / 35.0;
            // Output at the centre (i = 2) picks weight of tap j.
            assert!((sd.value[2] - smooth).abs() < 1e-15);
            let d1 = [-2.0, -1.0, 0.0, 1.0, 2.0][j] / 10.0;
            assert!((sd.first[2] - d1).abs() < 1e-15);
            let d2 = [2.0, -1.0, -2.0, -1.0, 2.0][j] / 7.0;
            assert!((sd.second[2] - d2).abs() < 1e-14);
        }
    }

    #[test]
    fn savgol_recovers_sine_derivative_amplitudes() {
        // Default settings at 100 Hz; gains stated in the DiffSettings doc.
        let dt = 0.01;
        for (f, tol0, tol1, gain2, tol2) in [
            (1.0, 0.002, 0.002, 0.970, 0.01),
            (2.0, 0.012, 0.008, 0.883, 0.01),
        ] {
            let w = 2.0 * PI * f;
            let x: Vec<f64> = (0..1000).map(|i| 0.3 * (w * i as f64 * dt).sin()).collect();
            let sd = smooth_derivatives(&x, dt, &DiffSettings::default());
            let a0 = sine_amplitude(&sd.value, dt, f, 0..1000) / 0.3;
            let a1 = sine_amplitude(&sd.first, dt, f, 0..1000) / (0.3 * w);
            let a2 = sine_amplitude(&sd.second, dt, f, 0..1000) / (0.3 * w * w);
            assert!((a0 - 1.0).abs() < tol0, "{f} Hz: value gain {a0}");
            assert!(
                (a1 - 1.0).abs() < tol1,
                "{f} Hz: first-derivative gain {a1}"
            );
            assert!(
                (a2 - gain2).abs() < tol2,
                "{f} Hz: second-derivative gain {a2}"
            );
            // Zero phase: the derivative is in phase with the exact cosine (interior).
            for i in (50..950).step_by(37) {
                let exact = 0.3 * w * (w * i as f64 * dt).cos();
                assert!(
                    (sd.first[i] - a1 * exact).abs() < 1e-3 * 0.3 * w,
                    "phase at {i}"
                );
            }
        }
        // Order 5 over 25 samples is flatter: q̈ within 1 % at 2 Hz.
        let w = 2.0 * PI * 2.0;
        let x: Vec<f64> = (0..1000).map(|i| (w * i as f64 * dt).sin()).collect();
        let sd = savgol_smooth_diff(&x, dt, 12, 5);
        let a2 = sine_amplitude(&sd.second, dt, 2.0, 0..1000) / (w * w);
        assert!((a2 - 1.0).abs() < 0.01, "order 5: {a2}");
    }

    /// White-noise gain sqrt(Σ w²) of the interior weights, from the impulse response.
    fn interior_noise_gains(h: usize, order: usize) -> [f64; 3] {
        let mut g = [0.0; 3];
        for j in 0..=2 * h {
            let mut e = vec![0.0; 4 * h + 1];
            e[h + j] = 1.0;
            let sd = savgol_smooth_diff(&e, 1.0, h, order);
            g[0] += sd.value[2 * h].powi(2);
            g[1] += sd.first[2 * h].powi(2);
            g[2] += sd.second[2 * h].powi(2);
        }
        g.map(f64::sqrt)
    }

    #[test]
    fn default_settings_noise_gains() {
        let g = interior_noise_gains(10, 3);
        for (got, stated) in g.iter().zip([0.328, 0.0908, 0.01335]) {
            assert!(
                (got / stated - 1.0).abs() < 0.005,
                "gain {got} vs doc {stated}"
            );
        }
        // Encoder-like noise: σ = 1e-4 rad white Gaussian, quantised to 1e-4 rad.
        let dt = 0.01;
        let mut rng = Noise(7);
        let n = 40_000;
        let noise: Vec<f64> = (0..n)
            .map(|_| (rng.normal() + 0.5 * (rng.uniform() - 0.5)).round() * 1e-4)
            .collect();
        let sigma = rms(&noise);
        let sd = smooth_derivatives(&noise, dt, &DiffSettings::default());
        let interior = 10..n - 10;
        let s = [
            rms(&sd.value[interior.clone()]),
            rms(&sd.first[interior.clone()]) * dt,
            rms(&sd.second[interior]) * dt * dt,
        ];
        for (k, (sk, gk)) in s.iter().zip(g).enumerate() {
            let ratio = sk / (gk * sigma);
            assert!((ratio - 1.0).abs() < 0.05, "derivative {k}: {ratio}");
        }
        // The stated absolute figures for σ ≈ 1e-4 rad.
        assert!(s[1] / dt < 1.0e-3 && s[2] / (dt * dt) < 0.015);
        // Plain differences are far noisier.
        let cd = central_difference(&noise, dt);
        assert!(rms(&cd) > 7.0 * s[1] / dt);
    }

    #[test]
    fn central_difference_exact_for_quadratic() {
        let dt = 0.05;
        let x: Vec<f64> = (0..20)
            .map(|i| {
                let t = i as f64 * dt;
                3.0 - t + 4.0 * t * t
            })
            .collect();
        let d = central_difference(&x, dt);
        for (i, di) in d.iter().enumerate() {
            let t = i as f64 * dt;
            assert!((di - (-1.0 + 8.0 * t)).abs() < 1e-11, "at {i}: {di}");
        }
        assert_eq!(central_difference(&[1.0, 3.0], 0.5), vec![4.0, 4.0]);
        assert_eq!(central_difference(&[1.0], 0.5), vec![0.0]);
        assert!(central_difference(&[], 0.5).is_empty());
    }

    #[test]
    fn butterworth_design_is_exact_at_dc_and_cutoff() {
        let (dt, fc) = (0.01, 2.0);
        let [b0, b1, b2, a1, a2] = butter2(dt, fc);
        let h = |f: f64| {
            let w = 2.0 * PI * f * dt;
            let (re_n, im_n) = (
                b0 + b1 * w.cos() + b2 * (2.0 * w).cos(),
                -b1 * w.sin() - b2 * (2.0 * w).sin(),
            );
            let (re_d, im_d) = (
                1.0 + a1 * w.cos() + a2 * (2.0 * w).cos(),
                -a1 * w.sin() - a2 * (2.0 * w).sin(),
            );
            (re_n * re_n + im_n * im_n) / (re_d * re_d + im_d * im_d)
        };
        assert!((h(0.0) - 1.0).abs() < 1e-12);
        assert!((h(fc) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn filtfilt_magnitude_at_cutoff_is_quarter() {
        let (dt, fc) = (0.01, 2.0);
        let x: Vec<f64> = (0..4000)
            .map(|i| (2.0 * PI * fc * i as f64 * dt + 0.3).sin())
            .collect();
        let y = filtfilt_lowpass(&x, dt, fc);
        let amp = sine_amplitude(&y, dt, fc, 500..3500);
        // Double pass of −3 dB: amplitude |H|² = 1/2, power 1/4.
        assert!((amp * amp - 0.25).abs() < 1e-6, "power gain {}", amp * amp);
        // Zero phase: the output is the input scaled by 1/2, sample by sample.
        for i in (500..3500).step_by(13) {
            assert!((y[i] - 0.5 * x[i]).abs() < 1e-6, "phase at {i}");
        }
        // Well below cutoff the signal passes; well above it is removed.
        let slow: Vec<f64> = (0..4000)
            .map(|i| (2.0 * PI * 0.2 * i as f64 * dt).sin())
            .collect();
        let ys = filtfilt_lowpass(&slow, dt, fc);
        assert!((sine_amplitude(&ys, dt, 0.2, 500..3500) - 1.0).abs() < 1e-3);
        let fast: Vec<f64> = (0..4000)
            .map(|i| (2.0 * PI * 20.0 * i as f64 * dt).sin())
            .collect();
        assert!(rms(&filtfilt_lowpass(&fast, dt, fc)[500..3500]) < 1e-3);
    }

    #[test]
    fn filtfilt_passes_dc_exactly_and_ramp_without_lag() {
        let c = vec![-3.25; 300];
        let y = filtfilt_lowpass(&c, 0.01, 1.5);
        assert!(max_abs_diff(&y, &c) < 1e-12);
        // Odd reflection keeps a ramp a ramp at the ends; zero phase keeps it unlagged.
        let ramp: Vec<f64> = (0..500).map(|i| 0.01 * i as f64).collect();
        let yr = filtfilt_lowpass(&ramp, 0.01, 2.0);
        assert!(max_abs_diff(&yr[100..400], &ramp[100..400]) < 1e-9);
        assert!(max_abs_diff(&yr, &ramp) < 1e-5, "end transients");
        assert_eq!(filtfilt_lowpass(&[2.0], 0.01, 1.0), vec![2.0]);
        assert!(filtfilt_lowpass(&[], 0.01, 1.0).is_empty());
        // Very short signals (padding clamped to N − 1) still work.
        let short = filtfilt_lowpass(&[1.0, 1.0, 1.0], 0.01, 1.0);
        assert!(max_abs_diff(&short, &[1.0; 3]) < 1e-12);
    }

    #[test]
    fn zero_padding_filters_as_if_the_record_were_embedded_in_zeros() {
        let (dt, fc) = (0.01, 1.5);
        let x: Vec<f64> = (0..300)
            .map(|i| 0.2 + (2.0 * PI * 0.7 * i as f64 * dt).sin())
            .collect();
        let y = filtfilt_lowpass_padded(&x, dt, fc, Padding::Zero);
        // Oracle: the same filter on the record embedded in 2000 zeros each side.
        let mut long = vec![0.0; 2000];
        long.extend_from_slice(&x);
        long.resize(long.len() + 2000, 0.0);
        let yl = filtfilt_lowpass(&long, dt, fc);
        // Differences: the finite zero pad (≈ 12 filter time constants) vs 2000 zeros.
        assert!(max_abs_diff(&y, &yl[2000..2300]) < 1e-4);
        // The first sample is filtered, not passed through (odd reflection keeps it).
        assert!((y[0] - x[0]).abs() > 0.05, "{} vs {}", y[0], x[0]);
        let odd = filtfilt_lowpass(&x, dt, fc);
        assert!((odd[0] - x[0]).abs() < 1e-3);
        // A signal that is zero near both ends passes like the interior (DC gain 1).
        // (Odd reflection over its 180-sample pad sees only the bump's e⁻³⁰ tails.)
        let bump: Vec<f64> = (0..800)
            .map(|i| (-((i as f64 - 400.0) / 40.0).powi(2)).exp())
            .collect();
        let yb = filtfilt_lowpass_padded(&bump, dt, fc, Padding::Zero);
        let dd = max_abs_diff(&yb, &filtfilt_lowpass(&bump, dt, fc));
        assert!(dd < 1e-9, "{dd}");
        assert!(filtfilt_lowpass_padded(&[], dt, fc, Padding::Zero).is_empty());
        assert_eq!(
            filtfilt_lowpass_padded(&[2.0], dt, fc, Padding::Zero).len(),
            1
        );
    }

    #[test]
    fn at_rest_differentiation_uses_centred_weights_at_the_ends() {
        let dt = 0.01;
        let s = DiffSettings::default();
        let h = s.half_width;
        // White-noise gain of q̈ at the first sample: with at-rest padding it is that of
        // the centred weights on the readings actually inside the pass, i.e. at most the
        // interior gain; the one-sided end fit is far noisier.
        let gain_at = |f: &dyn Fn(&[f64]) -> SmoothDiff, i: usize| {
            let n = 200;
            let mut g = 0.0;
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                g += f(&e).second[i].powi(2);
            }
            g.sqrt() * dt * dt
        };
        let rest = gain_at(&|e| smooth_derivatives_at_rest(e, dt, &s), 0);
        let rest_end = gain_at(&|e| smooth_derivatives_at_rest(e, dt, &s), 199);
        let one_sided = gain_at(&|e| smooth_derivatives(e, dt, &s), 0);
        let interior = gain_at(&|e| smooth_derivatives(e, dt, &s), 100);
        assert!((interior - 0.01335).abs() < 1e-4, "{interior}");
        assert!(rest <= interior * 1.0001 && rest_end <= interior * 1.0001);
        assert!(one_sided > 5.0 * interior, "{one_sided} vs {interior}");
        // Exact in the interior as before; a record at rest at both ends (a septic step,
        // flat to third order) gives q̇ ≈ 0 and q̈ ≈ 0 at its end samples.
        let n = 300;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                t.powi(4) * (35.0 - 84.0 * t + 70.0 * t * t - 20.0 * t.powi(3))
            })
            .collect();
        let sd = smooth_derivatives_at_rest(&x, dt, &s);
        let sd_plain = smooth_derivatives(&x, dt, &s);
        assert!(max_abs_diff(&sd.value[h..n - h], &sd_plain.value[h..n - h]) < 0.02);
        let vmax = sd.first.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(sd.first[0].abs() < 1e-3 * vmax && sd.first[n - 1].abs() < 1e-3 * vmax);
        assert!(smooth_derivatives_at_rest(&[], dt, &s).value.is_empty());
    }

    #[test]
    #[should_panic(expected = "Nyquist")]
    fn filtfilt_rejects_cutoff_above_nyquist() {
        filtfilt_lowpass(&[0.0; 10], 0.01, 60.0);
    }

    #[test]
    #[should_panic(expected = "needs at least")]
    fn savgol_rejects_underdetermined_order() {
        savgol_smooth_diff(&[0.0; 10], 0.01, 1, 3);
    }
}
