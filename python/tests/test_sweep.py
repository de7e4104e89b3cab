"""iterdig.sweep: the rows of `iterdig sweep`, the same bit for bit on a Dask
cluster (two worker processes on loopback) as in this process, and as the CLI's
rows.csv (issue 12)."""

from __future__ import annotations

import csv
from concurrent.futures import ThreadPoolExecutor

import pytest

import iterdig

from conftest import cli

ARGS = dict(passes=2, repeat=1, mismatch=["valve_gain=1,1.2"], seed=7)
SITES = 4


@pytest.fixture(scope="module")
def serial():
    rows = iterdig.sweep(SITES, **ARGS)
    # 4 sites × 2 mismatch points × 3 controllers, in site order.
    assert len(rows) == SITES * 2 * 3
    assert [r["site"] for r in rows] == sorted(r["site"] for r in rows)
    return rows


def test_rows_are_the_clis(serial, tmp_path):
    out = tmp_path / "sweep"
    p = cli(
        "sweep", "--sites", str(SITES), "--passes", "2", "--repeat", "1",
        "--mismatch", "valve_gain=1,1.2", "--seed", "7", "--out", str(out),
    )
    assert p.returncode == 0, p.stderr
    with open(out / "rows.csv", newline="") as f:
        got = list(csv.DictReader(f))
    assert len(got) == len(serial)
    ints = {"site", "seed", "passes_needed", "extra_passes", "vso_min_pass",
            "sustained_passes_needed", "sustained_extra_passes"}
    floats = {"final_rms_m", "vso_min_rms_m", "clamped_fraction"}
    for c, r in zip(got, serial):
        assert list(c) == list(r)
        for k, v in c.items():
            want = r[k]
            if v == "":
                assert want is None, k
            elif k in ints:
                assert int(v) == want, k
            elif k in floats:
                # Shortest round-trip text: the same double.
                assert float(v) == want, k
            else:
                assert v == want, k


def test_a_thread_pool_gives_the_same_rows(serial):
    with ThreadPoolExecutor(max_workers=2) as ex:
        assert iterdig.sweep(SITES, executor=ex, sites_per_task=3, **ARGS) == serial


def test_a_dask_cluster_gives_the_same_rows(serial):
    import distributed
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster, distributed.Client(cluster) as client:
        rows = iterdig.sweep(SITES, executor=client.get_executor(), **ARGS)
        # Two worker processes did the work.
        assert len(client.scheduler_info()["workers"]) == 2
    assert rows == serial


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="--mismatch"):
        iterdig.sweep(2, mismatch=["no_such_key=1.1"])
    with pytest.raises(ValueError, match="--sites"):
        iterdig.sweep(0)
    with pytest.raises(ValueError, match="unknown controller"):
        iterdig.sweep(1, controllers="pid")


# A CLI sweep with nulls (ct never reaches the VSO minimum) and non-zero DLC − ILC
# differences, read by pandas and polars and summarised against scipy.
WIDE = ["--sites", "12", "--passes", "6", "--repeat", "2", "--seed", "7",
        "--controllers", "ct,ilc,dlc,vso", "--mismatch", "valve_gain=1,1.2"]
COLUMNS = ["site", "seed", "soil", "mismatch", "controller", "passes_needed",
           "extra_passes", "final_rms_m", "vso_min_rms_m", "vso_min_pass",
           "clamped_fraction", "sustained_passes_needed", "sustained_extra_passes",
           "rms_m"]
INTS = ["site", "seed", "passes_needed", "extra_passes", "vso_min_pass",
        "sustained_passes_needed", "sustained_extra_passes"]
FLOATS = ["final_rms_m", "vso_min_rms_m", "clamped_fraction"]


@pytest.fixture(scope="module")
def wide(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "wide"
    p = cli("sweep", *WIDE, "--out", str(out))
    assert p.returncode == 0, p.stderr
    with open(out / "rows.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 12 * 2 * 4
    # The fixture has what the readers must handle: nulls and non-null integers.
    assert any(r["passes_needed"] == "" for r in rows)
    assert any(r["passes_needed"] != "" for r in rows)
    return out, rows


def _records(df) -> list[dict]:
    """Rows of a pandas or polars frame as dicts of Python values, None for null."""
    import math
    if hasattr(df, "to_dicts"):  # polars
        recs = df.to_dicts()
    else:
        recs = df.astype(object).where(df.notna(), None).to_dict("records")
    out = []
    for r in recs:
        out.append({k: (None if isinstance(v, float) and math.isnan(v) else v)
                    for k, v in r.items()})
    return out


def test_pandas_and_polars_read_both_files_without_help(wide):
    import pandas as pd
    import polars as pl

    out, rows = wide
    frames = {
        "pandas csv": pd.read_csv(out / "rows.csv"),
        "pandas parquet": pd.read_parquet(out / "rows.parquet"),
        "polars csv": pl.read_csv(out / "rows.csv"),
        "polars parquet": pl.read_parquet(out / "rows.parquet"),
    }
    for name, df in frames.items():
        assert list(df.columns) == COLUMNS, name
        assert len(df) == len(rows), name
        for c in FLOATS:
            assert str(df[c].dtype).lower().startswith("float"), (name, c)
        for c in ["soil", "mismatch", "controller", "rms_m"]:
            assert str(df[c].dtype).lower() in ("object", "str", "string", "utf8"), (name, c)
        for got, want in zip(_records(df), rows):
            for k in COLUMNS:
                w = want[k]
                g = got[k]
                if w == "":
                    assert g is None, (name, k, g)
                elif k in INTS:
                    # Nullable integer columns may come as float with NaN (pandas).
                    assert g == int(w) and float(g).is_integer(), (name, k, g, w)
                elif k in FLOATS:
                    # The shortest round-trip text: the same double (pandas' default
                    # CSV float parser included, checked here).
                    assert g == float(w), (name, k, g, w)
                else:
                    assert g == w, (name, k)
    # The Parquet files' integer columns are integers, not floats, where no null is.
    assert str(frames["polars parquet"]["site"].dtype).startswith("UInt64")
    assert str(frames["polars parquet"]["passes_needed"].dtype).startswith("Int64")
    assert frames["pandas parquet"]["seed"].dtype == "uint64"


def test_the_summary_matches_scipy_and_numpy(wide):
    """`sweep summarize --json`: the issue's shape; mean and median as numpy gives
    them; the DLC − ILC Wilcoxon p as scipy gives it with the documented options."""
    import numpy as np
    from scipy.stats import wilcoxon

    out, rows = wide
    p = cli("sweep", "summarize", str(out), "--json")
    assert p.returncode == 0, p.stderr
    import json
    s = json.loads(p.stdout)
    censored = 6 + 2 + 1
    assert s["censored_at"] == censored and s["bootstrap_resamples"] >= 2000
    assert [g["mismatch"] for g in s["groups"]] == [{"valve_gain": 1.0}, {"valve_gain": 1.2}]
    checked = 0
    for g in s["groups"]:
        assert set(g) >= {"soil", "mismatch", "sites", "controllers", "dlc_vs_ilc"}
        assert g["sites"] == 12 and list(g["controllers"]) == ["ct", "ilc", "dlc", "vso"]
        label = "valve_gain=" + ("1" if g["mismatch"]["valve_gain"] == 1.0 else "1.2")
        per = {c: [r for r in rows if r["mismatch"] == label and r["controller"] == c]
               for c in g["controllers"]}
        pn = {c: np.array([float(r["passes_needed"] or censored) for r in v])
              for c, v in per.items()}
        for c, stats in g["controllers"].items():
            assert set(stats) >= {"passes_needed", "extra_passes", "final_rms_m"}
            st = stats["passes_needed"]
            assert set(st) == {"mean", "median", "ci95"}
            assert st["mean"] == pytest.approx(pn[c].mean(), rel=1e-15)
            assert st["median"] == np.median(pn[c])
            lo, hi = st["ci95"]
            assert pn[c].min() <= lo <= st["mean"] <= hi <= pn[c].max()
            rms = np.array([float(r["final_rms_m"]) for r in per[c]])
            assert stats["final_rms_m"]["mean"] == pytest.approx(rms.mean(), rel=1e-14)
            assert stats["never"] == sum(r["passes_needed"] == "" for r in per[c])
        t = g["dlc_vs_ilc"]
        d = pn["dlc"] - pn["ilc"]
        assert t["median_difference"] == np.median(d)
        assert t["nonzero_pairs"] == int(np.count_nonzero(d))
        if np.any(d != 0):
            ref = wilcoxon(pn["dlc"], pn["ilc"], zero_method="wilcox",
                           correction=False, method="approx")
            assert t["wilcoxon_p"] == pytest.approx(ref.pvalue, rel=1e-12)
            checked += 1
        else:
            assert t["wilcoxon_p"] is None
    # The test compared at least one p (the fixture has non-zero differences).
    assert checked >= 1
