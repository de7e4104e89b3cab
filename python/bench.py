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
   on several threads, and on Linux the CPU time of each busy thread shows how the
   work was shared. The load average before the runs is printed too.

Run after ``pip install ./python`` (release build):  python python/bench.py [--json]
The two sides of each comparison run alternately, and each ratio (overhead, speed-up)
or difference (per tick) is the median over those pairs; times are medians too.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import time
from pathlib import Path

# `python python/bench.py` puts python/ first on sys.path, where the package's source
# folder iterdig/ (without the compiled extension) would shadow the installed package:
# drop it, so that the wheel `pip install ./python` built is the one measured.
_HERE = str(Path(__file__).resolve().parent)
sys.path[:] = [p for p in sys.path if str(Path(p or ".").resolve()) != _HERE]

import numpy as np  # noqa: E402

import iterdig  # noqa: E402
from iterdig import _iterdig  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data" / "paper"


def _cpu_seconds() -> float:
    """User + system CPU time of this process (all its threads), s."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def paired(f, g, repeats: int) -> tuple[list[float], list[float], list[float], list[float]]:
    """Calls f and g alternately `repeats` times: wall and CPU times of each call, s
    (f's walls, g's walls, f's CPUs, g's CPUs). On a shared machine the load drifts
    within seconds; the two calls of one pair see about the same load, so the median of
    the per-pair ratios (or differences) is steadier than two medians taken apart."""
    fw, gw, fc, gc = [], [], [], []
    for _ in range(repeats):
        for fn, w, c in ((f, fw, fc), (g, gw, gc)):
            c0, t0 = _cpu_seconds(), time.perf_counter()
            fn()
            w.append(time.perf_counter() - t0)
            c.append(_cpu_seconds() - c0)
    return fw, gw, fc, gc


def _thread_cpu_seconds() -> dict[str, float]:
    """CPU time (user + system) of each thread of this process, s; empty where /proc
    is missing (not Linux)."""
    out: dict[str, float] = {}
    task = Path("/proc/self/task")
    if not task.is_dir():
        return out
    tick = os.sysconf("SC_CLK_TCK")
    for t in task.iterdir():
        try:
            f = (t / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:  # the thread ended meanwhile
            continue
        out[t.name] = (int(f[11]) + int(f[12])) / tick
    return out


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

    med = statistics.median
    # 1. The same pass from Python and entirely in Rust, alternately.
    # The Rust figure is the pass alone, timed inside Rust (not the call around it).
    py_w, rust_w = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        s.run_pass(3, u)
        py_w.append(time.perf_counter() - t0)
        rust_w.extend(_iterdig._rust_pass_seconds(s, 3, u, 1))
    py_pass, rust_pass = med(py_w), med(rust_w)
    overhead_pct = 100 * (med([a / b for a, b in zip(py_w, rust_w)]) - 1)

    # 2. Per-tick overhead: the same replay (12 passes of cut A) with a Python
    # controller and with the Rust `ct`, one controller at a time, alternately.
    reps = max(3, args.repeats // 3)
    ticks = s.passes * s.samples
    py_r, ct_r, _, _ = paired(
        lambda: iterdig.replay(ds, controllers=[FeedforwardOnly(u)]),
        lambda: iterdig.replay(ds, controllers=["ct"]),
        reps,
    )
    t_py, t_ct = med(py_r), med(ct_r)
    tick_us = med([(a - b) / ticks * 1e6 for a, b in zip(py_r, ct_r)])

    # 3. 64 passes one by one and in one run_passes, alternately.
    jobs = [(k % s.passes, u) for k in range(64)]
    # CPU each thread spent inside the run_passes calls (reading /proc costs ~0.1 ms
    # against ~100 ms per call): the rayon workers share the work while Python's
    # main thread only waits, whatever share of the cores they are given.
    thread_cpu: dict[str, float] = {}

    def parallel() -> None:
        before = _thread_cpu_seconds()
        s.run_passes(jobs)
        for t, c in _thread_cpu_seconds().items():
            thread_cpu[t] = thread_cpu.get(t, 0.0) + c - before.get(t, 0.0)

    seq_w, par_w, seq_c, par_c = paired(
        lambda: [s.run_pass(k, v) for k, v in jobs], parallel, max(3, args.repeats // 5)
    )
    t_seq, t_par = med(seq_w), med(par_w)
    speedup = med([a / b for a, b in zip(seq_w, par_w)])
    per_thread = sorted(thread_cpu.values(), reverse=True)
    busy = [c for c in per_thread if c >= 0.05 * per_thread[0]] if per_thread and per_thread[0] > 0 else []

    out = {
        "cores": os.cpu_count(),
        "load_average_1_5_15_min": list(load),
        "run_pass_python_ms": py_pass * 1e3,
        "run_pass_rust_ms": rust_pass * 1e3,
        "run_pass_overhead_percent": overhead_pct,
        "replay_ct_s": t_ct,
        "replay_python_controller_s": t_py,
        "python_tick_overhead_us": tick_us,
        "run_passes_64_sequential_s": t_seq,
        "run_passes_64_parallel_s": t_par,
        "run_passes_64_speedup": speedup,
        "run_passes_64_sequential_cpu_per_wall": med([c / w for c, w in zip(seq_c, seq_w)]),
        "run_passes_64_parallel_cpu_per_wall": med([c / w for c, w in zip(par_c, par_w)]),
        "run_passes_64_parallel_cpu_s_per_busy_thread": busy,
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
              f"load average {load[0]:.1f} before the runs; CPU s of each busy thread in run_passes: "
              f"{', '.join(f'{c:.2f}' for c in busy) or 'not measured'})")


if __name__ == "__main__":
    main()
