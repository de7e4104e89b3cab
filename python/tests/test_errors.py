"""Errors arrive as the exception of their class with the CLI's message, word for word.

Oracle: the iterdig CLI on the same input. It prints ``error: <message>`` as its last
line of stderr and exits 2 for bad input, ``error: simulation failed: <message>`` and
exits 3 for a failed simulation (crates/iterdig/src/error.rs). The Python message must
be that ``<message>``: ``ValueError`` / ``OSError`` for the first, ``SimulationError``
for the second.
"""

from __future__ import annotations

import numpy as np
import pytest

import iterdig
from conftest import DATA, REPO, cli

CUT_A = str(DATA / "cut_A.csv")


def cli_error(code: int, *args: str) -> str:
    """The CLI's error message (without ``error: ``) after checking its exit code."""
    p = cli(*args)
    assert p.returncode == code, (p.returncode, p.stderr)
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("error: "), p.stderr
    return last[len("error: ") :]


def test_bad_machine_file_is_the_clis_value_error(tmp_path):
    bad = tmp_path / "bad.toml"
    text = (REPO / "configs" / "pc05.toml").read_text()
    bad.write_text(text.replace("substeps = 3", "substeps = 0"))
    with pytest.raises(ValueError) as e:
        iterdig.Machine.from_toml(bad)
    assert str(e.value) == cli_error(2, "replay", "--data", CUT_A, "--config", str(bad))


def test_bad_dataset_file_is_the_clis_value_error(tmp_path):
    bad = tmp_path / "cut_X.csv"
    bad.write_text("pass,time_s,boom,stick,bucket\n1,0,0,0,0\n1,0.02,0,0,0\n")
    want = cli_error(2, "replay", "--data", str(bad))
    with pytest.raises(ValueError) as e:
        iterdig.Dataset.read(bad)
    assert str(e.value) == want
    with pytest.raises(ValueError) as e:
        iterdig.replay(bad)
    assert str(e.value) == want


def test_missing_dataset_is_an_os_error_with_the_clis_message(tmp_path):
    missing = tmp_path / "cut_none.csv"
    with pytest.raises(FileNotFoundError) as e:
        iterdig.Dataset.read(missing)
    assert str(e.value) == cli_error(2, "replay", "--data", str(missing))


def test_bad_settings_file_is_the_clis_value_error(tmp_path):
    text = (REPO / "configs" / "controllers.toml").read_text()
    lines = text.splitlines()
    # diff_order of [dlc]: the first `diff_order` after the [dlc] header.
    start = lines.index("[dlc]")
    i = next(j for j in range(start, len(lines)) if lines[j].startswith("diff_order"))
    lines[i] = "diff_order = 1"
    bad = tmp_path / "controllers.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError) as e:
        iterdig.replay(CUT_A, controllers=["dlc"], settings=bad)
    msg = str(e.value)
    assert f"{bad}:{i + 1}: invalid setting `dlc.diff_order` = 1" in msg
    assert msg == cli_error(2, "replay", "--data", CUT_A, "--controllers", "dlc", "--settings", str(bad))


def test_a_diverging_machine_is_a_simulation_error_with_the_clis_message(tmp_path):
    # The CLI's own case (crates/iterdig/tests/cli_harden.rs,
    # a_diverging_machine_is_exit_3_in_every_command): oil 60× stiffer and chambers
    # 300–400× smaller with one RK4 substep per period, too stiff for the step.
    text = (
        (REPO / "configs" / "pc05.toml")
        .read_text()
        .replace("bulk_modulus = 1.5e8", "bulk_modulus = 9.0e9")
        .replace("dead_volume = 4.0e-4", "dead_volume = 1.0e-6")
        .replace("dead_volume = 3.0e-4", "dead_volume = 1.0e-6")
        .replace("substeps = 3 ", "substeps = 1 ")
    )
    stiff = tmp_path / "stiff.toml"
    stiff.write_text(text)
    m = iterdig.Machine.from_toml(stiff)  # valid input: it fails only when simulated
    want = cli_error(3, "replay", "--data", CUT_A, "--controllers", "ct", "--repeat", "0", "--config", str(stiff))
    assert want.startswith("simulation failed: ") and "diverged" in want
    with pytest.raises(iterdig.SimulationError) as e:
        iterdig.replay(CUT_A, controllers=["ct"], repeat=0, machine=m)
    assert isinstance(e.value, RuntimeError)
    assert str(e.value) == want[len("simulation failed: ") :]
    # The pass-level session has no CLI twin; same class, the cut named.
    s = iterdig.ReplaySession(iterdig.Dataset.read(CUT_A), machine=m, repeat=0)
    with pytest.raises(iterdig.SimulationError, match=r"^cut A: .*diverged"):
        s.run_pass(0, s.u0)
    with pytest.raises(iterdig.SimulationError, match="diverged"):
        s.run_passes([(0, s.u0), (1, np.zeros_like(s.u0))])


def test_counts_beyond_the_limits_are_value_errors_with_the_clis_range():
    # The bound is the library's (iterdig_experiments::limits::MAX_REPEAT), which the
    # CLI's flag parses against: both refuse 1001 and name the range 0..=1000.
    assert "1001 is not in 0..=1000" in cli(
        "replay", "--data", CUT_A, "--controllers", "ct", "--repeat", "1001"
    ).stderr
    with pytest.raises(ValueError, match=r"^repeat = 1001 is not in 0\.\.=1000$"):
        iterdig.replay(CUT_A, controllers=["ct"], repeat=1001)
    with pytest.raises(ValueError, match=r"^repeat = 1001 is not in 0\.\.=1000$"):
        iterdig.table1(DATA, repeat=1001)
    with pytest.raises(ValueError, match=r"^repeat = 1001 is not in 0\.\.=1000$"):
        iterdig.ReplaySession(iterdig.Dataset.read(CUT_A), repeat=1001)
