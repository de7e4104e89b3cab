"""The gymnasium environments: API conformance, determinism, vectorised = single."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import iterdig  # noqa: E402
import iterdig.gym  # noqa: E402
from conftest import DATA, cli_json  # noqa: E402

CUT_A = DATA / "cut_A.csv"


def test_check_env_passes():
    # check_env raises on a broken API but reports much of what it finds (a space's
    # dtype or bounds, an observation outside its space, a reset that ignores its seed,
    # step and reset not deterministic under the same seed) only as warnings: made
    # errors here, so that "passes" means no finding at all.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(iterdig.gym.PassLearningEnv(CUT_A), skip_render_check=True)


def test_registered_and_made_by_id():
    env = gymnasium.make(iterdig.gym.ENV_ID, dataset=str(CUT_A), repeat=1)
    obs, info = env.reset(seed=5)
    assert info["pass"] == 1 and set(obs) == {"error", "u_sent"}
    steps = 0
    while True:
        obs, reward, term, trunc, info = env.step(np.zeros((801, 3)))
        steps += 1
        assert reward == -info["rms_m"] and not trunc
        if term:
            break
    assert steps == 8 + 1 - 1 and info["pass"] == 9


def test_episode_without_seed_is_the_replay_benchmark():
    # With zero corrections every pass is `ct`'s pass of the replay: compare with
    # the session run directly (same passes, same encoder streams).
    env = iterdig.gym.PassLearningEnv(CUT_A, repeat=2)
    s = iterdig.ReplaySession(iterdig.Dataset.read(CUT_A), repeat=2)
    _, info = env.reset()
    rms = [info["rms_m"]]
    for _ in range(s.passes - 1):
        _, r, *_ = env.step(np.zeros((801, 3)))
        rms.append(-r)
    assert rms == [s.run_pass(k, s.u0).rms_m for k in range(s.passes)]


def test_seeds_make_it_deterministic():
    def roll(seed):
        env = iterdig.gym.PassLearningEnv(CUT_A, repeat=0)
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out = [obs["error"]]
        for _ in range(3):
            obs, *_ = env.step(0.05 * env.action_space.sample())
            out.append(obs["error"])
        return np.stack(out)

    assert np.array_equal(roll(1), roll(1))
    assert not np.array_equal(roll(1), roll(2))


_SHIPPED = iterdig.builtin_settings()
DLC_HALF_WIDTH, DLC_ORDER = _SHIPPED["dlc"]["diff_half_width"], _SHIPPED["dlc"]["diff_order"]


def dlc_policy_episode(env, m, seed=None):
    """One episode of the DLC as a policy, eq. (8) without a Q-filter: the correction
    for the next pass is a = u_sent − F·y of the last pass, y = q_r − error. Returns
    the per-pass RMS (m) and the largest |a| asked for."""
    obs, info = env.reset(seed=seed)
    rms, a_max, term = [info["rms_m"]], 0.0, False
    while not term:
        q_meas = env.session.reference - obs["error"]
        a = obs["u_sent"] - m.inverse_measured(q_meas, DLC_HALF_WIDTH, DLC_ORDER)
        a_max = max(a_max, float(np.abs(a).max()))
        obs, r, term, _, _ = env.step(a)
        rms.append(-r)
    return np.array(rms), a_max


def test_dlc_as_a_policy_is_the_rust_dlc(shipped_settings_without_q_filters):
    """The env driven by the DLC policy is the Rust DLC: every pass's RMS equals
    `iterdig replay --controllers dlc` with the same settings (the shipped ones without
    the Q-filter, which the policy does not apply) to 1e-9 m. An independent path: the
    policy sees only the observation (error, u_sent), and the env's action bound is
    raised so that it never clips (the policy asks for up to 1.39 on cut A, 1.27–1.39
    over encoder seeds 1–8, beyond the default bound 1; 1.38 on the previous data)."""
    m = iterdig.Machine.builtin()
    env = iterdig.gym.PassLearningEnv(CUT_A, machine=m, action_bound=10.0)
    got, a_max = dlc_policy_episode(env, m)
    assert a_max < 10.0
    want = cli_json(
        "replay", "--data", str(CUT_A), "--controllers", "dlc",
        "--settings", str(shipped_settings_without_q_filters), "--json",
    )["controllers"]["dlc"]["rms_m"]
    assert len(got) == len(want) == env.session.passes
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def test_dlc_as_a_policy_learns():
    """The DLC policy learns: over the episode (8 recorded + 4 repeated passes of cut A)
    its RMS falls to a share of pass 1 set from the spread over encoder seeds, and it
    ends far below the zero-action policy (`ct`, the same passes without learning).

    Measured over encoder seeds 1–8 (``reset(seed=s)``; 1 is the machine file's), on the
    data regenerated with the soil force at every RK4 stage and the ILC's D gain 1.6
    (2026-12-22, a36a572, docs/model.md §8): pass 1 47.474–47.478 cm, last pass
    14.33–14.97 cm, last/first 0.3017–0.3153 (mean 0.3107, sd 0.0047 with n − 1); ct's
    last pass 27.618–27.622 cm, DLC/ct at the last pass 0.519–0.542 (mean 0.534, sd
    0.0081). Half the step (6 substeps, seeds 1–3) moves last/first by ≤ 0.00014 and
    DLC/ct by ≤ 0.00025. Bounds ≈ mean ± 4.5 sd, rounded outward: last/first in
    [0.289, 0.332], DLC/ct ≤ 0.571. (On the previous data, rocks captured from the near
    side only, f6cb4d3: last/first 0.2700–0.2792, mean 0.2756, sd 0.0029, DLC/ct
    0.620–0.641, mean 0.633, sd 0.0066, against a ct that ended at 20.33 cm; bounds
    [0.262, 0.289] and 0.663. On the avalanche's projection step of 2026-12-22:
    last/first 0.2799–0.2895, DLC/ct 0.607–0.628 against 21.49 cm; bounds [0.272, 0.301]
    and 0.653. On the converged avalanche of 2026-12-16: last/first 0.2807–0.2901,
    DLC/ct 0.615–0.636 against 21.29 cm; bounds [0.273, 0.300] and 0.66. Before that:
    last/first 0.2693–0.2840, DLC/ct 0.483–0.510 against 26.0 cm; bounds [0.254, 0.294]
    and 0.53.)"""
    m = iterdig.Machine.builtin()
    env = iterdig.gym.PassLearningEnv(CUT_A, machine=m, action_bound=10.0)
    for seed in (1, 2, 3):
        rms, _ = dlc_policy_episode(env, m, seed)
        obs, info = env.reset(seed=seed)
        ct_last, term = None, False
        while not term:
            obs, r, term, _, _ = env.step(np.zeros_like(obs["u_sent"]))
            ct_last = -r
        ratio = rms[-1] / rms[0]
        assert 0.289 <= ratio <= 0.332, f"seed {seed}: last/first {ratio:.4f}"
        assert rms[-1] <= 0.571 * ct_last, f"seed {seed}: DLC {rms[-1]:.4f} m, ct {ct_last:.4f} m"


def test_vector_env_equals_single_envs():
    n = 3
    venv = iterdig.gym.PassLearningVectorEnv(CUT_A, num_envs=n, repeat=1)
    obs, info = venv.reset(seed=10)
    singles = [iterdig.gym.PassLearningEnv(CUT_A, repeat=1) for _ in range(n)]
    sobs = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    for i in range(n):
        assert np.array_equal(obs["error"][i], sobs[i]["error"])
    rng = np.random.default_rng(0)
    for _ in range(8):
        a = 0.01 * rng.standard_normal((n, 801, 3))
        obs, r, term, trunc, info = venv.step(a)
        for i, e in enumerate(singles):
            o, ri, ti, _, _ = e.step(a[i])
            assert np.array_equal(obs["u_sent"][i], o["u_sent"]) and r[i] == ri and term[i] == ti
    assert term.all()
    # Next-step autoreset: back to pass 1.
    obs, r, term, trunc, info = venv.step(np.zeros((n, 801, 3)))
    assert (info["pass"] == 1).all() and not term.any()
    assert venv.observation_space.contains(obs)
