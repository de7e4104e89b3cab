"""Shared fixtures: the repository's paths and the iterdig CLI (the oracle of the
identity tests, run from the same cargo workspace)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "data" / "paper"
CUTS = ["A", "B", "C", "D"]


def cli(*args: str) -> subprocess.CompletedProcess:
    """Runs the iterdig CLI: $ITERDIG_CLI if set, else `cargo run -q -p iterdig --`
    (a no-op build after the workspace's tests)."""
    exe = os.environ.get("ITERDIG_CLI")
    cmd = [exe] if exe else ["cargo", "run", "-q", "-p", "iterdig", "--"]
    return subprocess.run(cmd + list(args), cwd=REPO, capture_output=True, text=True)


def cli_json(*args: str):
    p = cli(*args)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def shipped_settings_without_q_filters(tmp_path_factory) -> Path:
    """configs/controllers.toml with the DLC's and the ILC's Q-filters removed (the
    laws as printed, which the ten-line Python versions implement)."""
    text = (REPO / "configs" / "controllers.toml").read_text()
    kept = [l for l in text.splitlines() if not l.startswith("q_filter_hz")]
    p = tmp_path_factory.mktemp("settings") / "controllers_no_q.toml"
    p.write_text("\n".join(kept) + "\n")
    return p


def gil_pauses(work) -> tuple[float, float]:
    """Runs `work()` on a thread while this one keeps running Python: returns the
    longest pause this thread saw and the length of the call, s. A call that releases
    the GIL leaves pauses far shorter than itself; one that holds it, a pause as long."""
    import threading
    import time

    span = {}

    def run():
        span["t0"] = time.perf_counter()
        work()
        span["t1"] = time.perf_counter()

    t = threading.Thread(target=run)
    last, gaps = time.perf_counter(), []
    t.start()
    while t.is_alive():
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    t.join()
    return max(gaps), span["t1"] - span["t0"]
