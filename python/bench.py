"""Speed of the Python bindings (a speed bench, not a test; docs/python.md).

1. ``ReplaySession.run_pass`` called from Python against the same pass run entirely
   in Rust (no conversion): the overhead of the binding (arrays in and out).
2. A per-tick controller written in Python (``iterdig.Controller``) against the same
   replay with the Rust ``ct``: overhead per tick (one Rust → Python call).
3. ``run_passes`` of 64 passes against 64 ``run_pass`` calls one after another:
   the parallel speed-up (rayon, all cores), and the process's CPU time over its wall
   time in each (how many cores it kept busy: about 1 one by one, up to the core count
   in parallel). On a machine that other jobs load, the wall-clock speed-up is limited
   by the cores they leave free; the CPU/wall ratio still shows whether the passes ran
   on several threads. The load average before the runs is printed too.

Run after ``pip install ./python`` (release build):  python python/bench.py [--json]
Every figure is the median of repeated runs.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import time
from pathlib import Path

import numpy as np

import iterdig
from iterdig import _iterdig

DATA = Path(__file__).resolve().parents[1] / "data" / "paper"


def median_time(f, repeats: int) -> float:
    return median_wall_and_cpu(f, repeats)[0]


def _cpu_seconds() -> float:
    """User + system CPU time of this process (all its threads), s."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def median_wall_and_cpu(f, repeats: int) -> tuple[float, float]:
    """Median wall time and median CPU time (all threads) of `repeats` calls, s."""
    walls, cpus = [], []
    for _ in range(repeats):
        c, t = _cpu_seconds(), time.perf_counter()
        f()
        walls.append(time.perf_counter() - t)
        cpus.append(_cpu_seconds() - c)
    return statistics.median(walls), statistics.median(cpus)


class FeedforwardOnly(iterdig.Controller):
    """Sends a precomputed feedforward, nothing else: the cheapest Python tick."""

    name = "py-ff"

    def __init__(self, u: np.ndarray) -> None:
        self.u = u

    def tick(self, i: int, q: np.ndarray) -> np.ndarray:
        return self.u[i]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args()

    load = os.getloadavg()
    ds = iterdig.Dataset.read(DATA / "cut_A.csv")
    s = iterdig.ReplaySession(ds, repeat=4)
    u = s.u0
    s.run_pass(0, u)  # warm-up

    py_pass = median_time(lambda: s.run_pass(3, u), args.repeats)
    rust_pass = statistics.median(_iterdig._rust_pass_seconds(s, 3, u, args.repeats))

    # Per-tick overhead: the same replay (12 passes of cut A) with a Python
    # controller and with the Rust `ct`, one controller at a time.
    reps = max(3, args.repeats // 3)
    ticks = s.passes * s.samples
    t_ct = median_time(lambda: iterdig.replay(ds, controllers=["ct"]), reps)
    t_py = median_time(lambda: iterdig.replay(ds, controllers=[FeedforwardOnly(u)]), reps)

    jobs = [(k % s.passes, u) for k in range(64)]
    t_seq, c_seq = median_wall_and_cpu(lambda: [s.run_pass(k, v) for k, v in jobs], max(3, args.repeats // 5))
    t_par, c_par = median_wall_and_cpu(lambda: s.run_passes(jobs), max(3, args.repeats // 5))

    out = {
        "cores": os.cpu_count(),
        "load_average_1_5_15_min": list(load),
        "run_pass_python_ms": py_pass * 1e3,
        "run_pass_rust_ms": rust_pass * 1e3,
        "run_pass_overhead_percent": 100 * (py_pass / rust_pass - 1),
        "replay_ct_s": t_ct,
        "replay_python_controller_s": t_py,
        "python_tick_overhead_us": (t_py - t_ct) / ticks * 1e6,
        "run_passes_64_sequential_s": t_seq,
        "run_passes_64_parallel_s": t_par,
        "run_passes_64_speedup": t_seq / t_par,
        "run_passes_64_sequential_cpu_per_wall": c_seq / t_seq,
        "run_passes_64_parallel_cpu_per_wall": c_par / t_par,
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"run_pass (cut A, pass 4, {s.samples} samples): Python {py_pass * 1e3:.2f} ms, "
              f"Rust {rust_pass * 1e3:.2f} ms ({out['run_pass_overhead_percent']:+.1f} %)")
        print(f"replay of cut A ({s.passes} passes, {ticks} ticks): Rust ct {t_ct:.3f} s, "
              f"Python per-tick controller {t_py:.3f} s -> {out['python_tick_overhead_us']:.2f} µs per tick")
        print(f"64 passes: one by one {t_seq:.3f} s, run_passes {t_par:.3f} s "
              f"-> speed-up {out['run_passes_64_speedup']:.2f} on {out['cores']} cores "
              f"(CPU/wall {out['run_passes_64_sequential_cpu_per_wall']:.2f} one by one, "
              f"{out['run_passes_64_parallel_cpu_per_wall']:.2f} in parallel; "
              f"load average {load[0]:.1f} before the runs)")


if __name__ == "__main__":
    main()
