"""iterdig.replay and iterdig.table1 equal the CLI's JSON bit for bit; settings as a
dict go through the same validation as the file."""

from __future__ import annotations

import numpy as np
import pytest

import iterdig
from conftest import CUTS, DATA, cli, cli_json


@pytest.mark.parametrize("cut", CUTS)
def test_replay_equals_cli_json_bit_for_bit(cut):
    want = cli_json("replay", "--data", str(DATA / f"cut_{cut}.csv"), "--controllers", "ct,ilc,dlc,vso", "--json")
    ds = iterdig.Dataset.read(DATA / f"cut_{cut}.csv")
    res = iterdig.replay(ds, controllers=["ct", "ilc", "dlc", "vso"], repeat=4, machine=iterdig.Machine.builtin())
    assert list(res) == ["ct", "ilc", "dlc", "vso"] == list(want["controllers"])
    for name, r in res.items():
        for key in ("rms_m", "path_rms_m"):
            got = getattr(r, key)
            exp = np.array(want["controllers"][name][key], dtype=np.float64)
            assert got.dtype == np.float64 and got.shape == exp.shape
            # Bit for bit: the JSON holds Rust's shortest round-trip decimals.
            assert got.tobytes() == exp.tobytes(), (name, key)
        assert len(r.tips) == want["recorded_passes"] + want["repeated_passes"]


def test_table1_equals_cli_json():
    want = cli_json("table1", "--data", str(DATA), "--json")
    assert iterdig.table1(DATA) == want["cuts"]


def test_settings_dict_equals_file(shipped_settings_without_q_filters):
    ds = DATA / "cut_B.csv"
    st = iterdig.builtin_settings()
    st["dlc"]["q_filter_hz"] = None  # None = key absent
    del st["ilc"]["q_filter_hz"]
    a = iterdig.replay(ds, controllers=["ilc", "dlc"], settings=st)
    b = iterdig.replay(ds, controllers=["ilc", "dlc"], settings=shipped_settings_without_q_filters)
    c = iterdig.replay(ds, controllers=["ilc", "dlc"])
    for k in ("ilc", "dlc"):
        assert np.array_equal(a[k].rms_m, b[k].rms_m)
        assert not np.array_equal(a[k].rms_m, c[k].rms_m)


def test_bad_settings_and_controllers_give_the_cli_messages(tmp_path):
    st = iterdig.builtin_settings()
    st["dlc"]["diff_order"] = 1
    with pytest.raises(ValueError, match=r"settings dict:\d+: invalid setting `dlc.diff_order` = 1"):
        iterdig.replay(DATA / "cut_A.csv", controllers=["dlc"], settings=st)
    st = iterdig.builtin_settings()
    st["dlc"]["gain"] = 2.0
    with pytest.raises(ValueError, match="unknown field `gain`"):
        iterdig.replay(DATA / "cut_A.csv", controllers=["dlc"], settings=st)
    with pytest.raises(ValueError, match='unknown controller "pid"') as e:
        iterdig.replay(DATA / "cut_A.csv", controllers=["pid"])
    p = cli("replay", "--data", str(DATA / "cut_A.csv"), "--controllers", "pid")
    assert p.returncode == 2 and str(e.value) in p.stderr
    with pytest.raises(FileNotFoundError, match="nope.toml: cannot read"):
        iterdig.replay(DATA / "cut_A.csv", settings=tmp_path / "nope.toml")


class PythonCt(iterdig.Controller):
    """Open loop on a given feedforward, counting the calls."""

    name = "py-open-loop"

    def __init__(self, u):
        self.u, self.begun, self.ticks, self.records = u, [], 0, []

    def begin_pass(self, k):
        self.begun.append(k)

    def tick(self, i, q):
        assert q.shape == (3,)
        self.ticks += 1
        return self.u[i] * 3.0  # beyond ±1 where |u| > 1/3: clamped by the simulator

    def end_pass(self, record):
        self.records.append((record.pass_number, record.u_sent.copy(), record.q_meas.shape))


def test_python_controller_in_replay():
    ds = iterdig.Dataset.read(DATA / "cut_C.csv")
    s = iterdig.ReplaySession(ds, repeat=1)
    c = PythonCt(s.u0)
    res = iterdig.replay(ds, controllers=[c, "ct"], repeat=1)
    assert list(res) == ["py-open-loop", "ct"]
    assert c.begun == list(range(1, s.passes + 1))
    assert c.ticks == s.passes * s.samples
    for k, (p, u_sent, shape) in enumerate(c.records):
        assert p == k + 1 and shape == (s.samples, 3)
        assert np.array_equal(u_sent, np.clip(3.0 * s.u0, -1, 1))
    assert res["py-open-loop"].rms_m.shape == (s.passes,)


def test_python_controller_exception_propagates():
    class Broken(iterdig.Controller):
        def tick(self, i, q):
            if i == 10:
                raise ZeroDivisionError("tick 10")
            return np.zeros(3)

    with pytest.raises(ZeroDivisionError, match="tick 10"):
        iterdig.replay(DATA / "cut_A.csv", controllers=[Broken()])

    class Short(iterdig.Controller):
        def tick(self, i, q):
            return [0.0, 0.0]

    with pytest.raises(ValueError, match="must return 3 valve commands"):
        iterdig.replay(DATA / "cut_A.csv", controllers=[Short()])


def test_convergence_is_the_clis_json():
    # Oracle: `iterdig convergence --json` on the same cut; the same library call, so
    # the same bits (JSON floats round-trip exactly).
    want = cli_json("convergence", "--data", str(DATA / "cut_A.csv"), "--controllers", "dlc", "--json")
    got = iterdig.convergence(DATA / "cut_A.csv", controllers=["dlc"])
    assert got == want
    assert got["laws"][0]["converges"] is True and got["laws"][0]["spectral_radius"] < 0.1
    with pytest.raises(ValueError, match="vso has no pass-to-pass learning"):
        iterdig.convergence(DATA / "cut_A.csv", controllers=["vso"])
