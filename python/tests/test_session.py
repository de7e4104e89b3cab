"""ReplaySession: learning laws written in Python reproduce the Rust ones.

Oracle: the iterdig CLI's `replay --json` with the shipped settings minus the
Q-filters. Tolerance 1e-9 m on every pass's RMS (the issue's bound). The measured
difference on the data of a36a572 (the soil force at every RK4 stage, the ILC's D gain
1.6, 2026-12-22): 0 for the DLC (bitwise, all four cuts), ≤ 1.1e-15 m for the PD-ILC
(cut A; B 3.6e-16, C 2.2e-16, D 1.4e-16 m), floating-point association of the
Python law's sums; on the near-side rock capture (f6cb4d3, D gain 0.8) 0 and ≤ 5.6e-16 m
(cut C); on the avalanche's projection step 0 and ≤ 2.0e-15 m (cut A); before it
≤ 3e-16 m (association of u0 + (u_sent − F·y)).
"""

from __future__ import annotations

import numpy as np
import pytest

import iterdig
from conftest import CUTS, DATA, REPO, cli_json, gil_pauses

# The [ilc] and [dlc] tables of configs/controllers.toml (the laws' parameters), read
# from the shipped settings so that a retuning (iterdig tune) does not desynchronise them.
_SHIPPED = iterdig.builtin_settings()
assert len(set(_SHIPPED["ilc"]["p"])) == 1 and len(set(_SHIPPED["ilc"]["d"])) == 1, "one gain per law"
ILC_P, ILC_D = _SHIPPED["ilc"]["p"][0], _SHIPPED["ilc"]["d"][0]
ILC_HALF_WIDTH, ILC_LEAD = _SHIPPED["ilc"]["velocity_half_width"], _SHIPPED["ilc"]["lead"]
DLC_HALF_WIDTH, DLC_ORDER = _SHIPPED["dlc"]["diff_half_width"], _SHIPPED["dlc"]["diff_order"]


@pytest.fixture(scope="module")
def machine():
    return iterdig.Machine.builtin()


@pytest.fixture(scope="module")
def cli_rms(shipped_settings_without_q_filters):
    out = {}
    for cut in CUTS:
        j = cli_json(
            "replay", "--data", str(DATA / f"cut_{cut}.csv"), "--controllers", "ilc,dlc",
            "--settings", str(shipped_settings_without_q_filters), "--json",
        )
        out[cut] = {c: np.array(v["rms_m"]) for c, v in j["controllers"].items()}
    return out


def python_dlc(s: iterdig.ReplaySession, m: iterdig.Machine) -> np.ndarray:
    """Eq. (8) without a Q-filter: u_{k+1} = F·r + u_sent,k − F·y_k."""
    u, rms = s.u0, []
    for k in range(s.passes):
        r = s.run_pass(k, u)
        rms.append(r.rms_m)
        u = s.u0 + (r.u_sent - m.inverse_measured(r.q_meas, DLC_HALF_WIDTH, DLC_ORDER))
    return np.array(rms)


def moving_average_centered(x: np.ndarray, h: int) -> np.ndarray:
    """Centred mean over 2r+1 samples, r = min(h, distance to either end)."""
    n = len(x)
    out = np.empty_like(x)
    for i in range(n):
        r = min(h, i, n - 1 - i)
        out[i] = x[i - r : i + r + 1].sum(axis=0) / (2 * r + 1)
    return out


def python_pd_ilc(s: iterdig.ReplaySession) -> np.ndarray:
    """Law (5), L = P + D·d/dt on the joint error, no Q-filter."""
    u, rms, dt = s.u0, [], s.dt
    n = s.samples
    lead = np.minimum(np.arange(n) + ILC_LEAD, n - 1)
    for k in range(s.passes):
        r = s.run_pass(k, u)
        rms.append(r.rms_m)
        e = s.reference - r.q_meas
        ed = np.gradient(e, dt, axis=0, edge_order=2)
        ed = moving_average_centered(ed, ILC_HALF_WIDTH)
        u = s.u0 + ((u - s.u0) + (ILC_P * e[lead] + ILC_D * ed[lead]))
    return np.array(rms)


@pytest.mark.parametrize("cut", CUTS)
def test_python_dlc_equals_rust_dlc(cut, machine, cli_rms):
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / f"cut_{cut}.csv"), machine=machine, repeat=4)
    got = python_dlc(s, machine)
    want = cli_rms[cut]["dlc"]
    assert len(got) == len(want) == s.passes
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


@pytest.mark.parametrize("cut", CUTS)
def test_python_pd_ilc_equals_rust_ilc(cut, machine, cli_rms):
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / f"cut_{cut}.csv"), machine=machine, repeat=4)
    np.testing.assert_allclose(python_pd_ilc(s), cli_rms[cut]["ilc"], rtol=0, atol=1e-9)


def test_run_passes_equals_one_by_one(machine):
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / "cut_B.csv"), machine=machine)
    rng = np.random.default_rng(3)
    jobs = [(k % s.passes, s.u0 + 0.02 * rng.standard_normal(s.u0.shape)) for k in range(9)]
    batch = s.run_passes(jobs)
    for (k, u), b in zip(jobs, batch):
        one = s.run_pass(k, u)
        assert b.k == k and b.pass_number == k + 1
        assert b.rms_m == one.rms_m
        assert np.array_equal(b.q_meas, one.q_meas) and np.array_equal(b.u_sent, one.u_sent)
        assert np.array_equal(b.tip, one.tip)


def test_session_shapes_and_errors(machine):
    ds = iterdig.Dataset.read(DATA / "cut_A.csv")
    s = iterdig.ReplaySession(ds, machine=machine, repeat=2)
    n = s.samples
    assert s.passes == 10 and s.recorded_passes == 8 and s.dt == 0.01
    assert s.reference.shape == (n, 3) and s.u0.shape == (n, 3) and s.reference_tip.shape == (n, 2)
    r = s.run_pass(9, s.u0)
    assert r.q_meas.shape == (n, 3) and r.u_sent.shape == (n, 3) and r.tip.shape == (n, 2)
    assert np.all(np.abs(r.u_sent) <= 1.0)
    # The RMS is the time-aligned tip distance to the reference tip.
    want = np.sqrt(np.mean(np.sum((r.tip - s.reference_tip) ** 2, axis=1)))
    assert r.rms_m == pytest.approx(want, rel=1e-12)
    with pytest.raises(ValueError, match="pass index 10 out of range"):
        s.run_pass(10, s.u0)
    with pytest.raises(ValueError, match="u has 5 samples but the reference path has"):
        s.run_pass(0, np.zeros((5, 3)))
    short = iterdig.Dataset.from_arrays("S", [np.zeros((100, 3))])
    with pytest.raises(ValueError, match=r'dataset "S": pass 1 has 100 samples'):
        iterdig.ReplaySession(short)


def test_noise_seed_changes_the_encoders_only(machine):
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / "cut_A.csv"), machine=machine)
    t = s.with_noise_seed(s.noise_seed + 1)
    a, b, c = s.run_pass(0, s.u0), t.run_pass(0, s.u0), t.run_pass(0, s.u0)
    assert np.array_equal(b.q_meas, c.q_meas)
    assert not np.array_equal(a.q_meas, b.q_meas)
    assert np.array_equal(s.reference, t.reference)


def test_run_passes_releases_the_gil(machine):
    # While a thread is inside run_passes, the main thread keeps running Python: the
    # longest pause it sees is far shorter than the call (held GIL: the whole call).
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / "cut_A.csv"), machine=machine)
    jobs = [(k % s.passes, s.u0) for k in range(32)]
    pause, call = gil_pauses(lambda: s.run_passes(jobs))
    assert call > 0.05, "the call is too short to tell"
    assert pause < 0.5 * call, (pause, call)


def test_lifted_plant_predicts_a_whole_pass_change(tmp_path):
    # Oracle: the session's own passes. T is built column by column (one sample of one
    # joint at a time); a change of the whole feedforward along a smooth direction v
    # must move the encoder readings by T @ v (superposition, to first order). Ideal
    # encoders on both sides: a quantised reading would not resolve h = 1e-6.
    # Measured on cut A at u0: the largest difference 6.1e-5 of the largest predicted
    # value (1.2e-5 with eps = 1e-7; 7.7e-3 with eps = 1e-4, whose columns straddle the
    # loop's kinks, so the bound 1e-3 fails there).
    text = (
        (REPO / "configs" / "pc05.toml")
        .read_text()
        .replace("resolution = 3.835e-4", "resolution = 0.0")
        .replace("noise_std = 1.0e-4", "noise_std = 0.0")
    )
    assert "resolution = 0.0" in text and "noise_std = 0.0" in text
    ideal = tmp_path / "ideal.toml"
    ideal.write_text(text)
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / "cut_A.csv"), machine=iterdig.Machine.from_toml(ideal), repeat=0)
    k, u, n = s.passes - 1, s.u0, s.samples
    T = s.lifted_plant(k, u)
    assert T.shape == (3 * n, 3 * n)
    t = np.arange(n) * s.dt
    v = np.stack([np.sin(2 * np.pi * t / 3), np.cos(2 * np.pi * t / 5), np.sin(2 * np.pi * t / 2 + 1)], axis=1)
    h = 1e-6
    fd = ((s.run_pass(k, u + h * v).q_meas - s.run_pass(k, u).q_meas) / h).T.reshape(-1)
    pred = T @ v.T.reshape(-1)
    assert np.abs(fd - pred).max() < 1e-3 * np.abs(pred).max()
    with pytest.raises(ValueError, match="eps"):
        s.lifted_plant(k, u, eps=0.0)


def test_the_lifted_pieces_give_the_dlcs_rho_in_numpy():
    # Oracle: the Rust check (iterdig.convergence: power iterations) against numpy's
    # eigenvalues and largest singular value of S - J @ T, built in Python from the session's lifted loop and the
    # machine's lifted F·y around the feedforward a Python DLC ends with (equal, bit for
    # bit, to the Rust DLC without its Q-filter: test_python_dlc_equals_rust_dlc).
    # Measured: numpy 1.323144, Rust 1.323385 (1.8e-4 apart; the unfiltered DLC at its
    # own final feedforward, 1.454 at the shipped DLC's); the bound is the power
    # iteration's error, 2e-3 of ρ (iterdig-control/tests/lifted.rs).
    m = iterdig.Machine.builtin()
    s = iterdig.ReplaySession(iterdig.Dataset.read(DATA / "cut_A.csv"), machine=m)
    u = s.u0
    for k in range(s.passes):
        r = s.run_pass(k, u)
        u = s.u0 + (r.u_sent - m.inverse_measured(r.q_meas, DLC_HALF_WIDTH, DLC_ORDER))
    T, S, q = s.lifted_loop(s.passes - 1, u)
    assert T.shape == S.shape == (3 * s.samples, 3 * s.samples) and q.shape == (s.samples, 3)
    assert np.array_equal(T, s.lifted_plant(s.passes - 1, u))
    J = m.lifted_inverse(q, DLC_HALF_WIDTH, DLC_ORDER)
    M = S - J @ T
    rho = np.abs(np.linalg.eigvals(M)).max()
    sigma = np.linalg.norm(M, 2)
    st = iterdig.builtin_settings()
    st["dlc"]["q_filter_hz"] = None
    law = iterdig.convergence(DATA / "cut_A.csv", controllers=["dlc"], settings=st)["laws"][0]
    assert abs(rho - law["spectral_radius"]) < 2e-3 * law["spectral_radius"]
    # The largest singular value (LAPACK's SVD against Rust's power method on MᵀM).
    # Measured: 4.978465 in both, 5.4e-16 apart (relative); bound 1e-9.
    assert abs(sigma - law["max_singular_value"]) < 1e-9 * sigma, (sigma, law["max_singular_value"])
    assert not law["monotone"] and sigma > 1
    with pytest.raises(ValueError, match="eps"):
        m.lifted_inverse(q, eps=-1.0)
