"""tools/sweep: --jobs / --threads parsing, and that the runs get those threads and run side by side
(against a stand-in for the screwdem binary that writes a summary.json)."""
import csv
import importlib.machinery
import importlib.util
import json
import os
import stat

import pytest

from conftest import SOURCE_DIR


def load_sweep():
    path = os.path.join(SOURCE_DIR, "tools", "sweep")
    loader = importlib.machinery.SourceFileLoader("sweep_tool", path)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader("sweep_tool", loader))
    loader.exec_module(module)
    return module


sweep = load_sweep()
CORES = os.cpu_count() or 1


def test_defaults_one_run_at_a_time_on_every_core():
    a = sweep.parse_args(["case.toml", "--set", "x=1,2"])
    assert a.jobs == 1
    assert a.threads == CORES


def test_threads_share_the_cores_between_jobs():
    assert sweep.parse_args(["c.toml", "--set", "x=1", "--jobs", "2"]).threads == max(1, CORES // 2)
    assert sweep.threads_per_run(4, None, 2) == 1  # never 0
    assert sweep.threads_per_run(2, None, 8) == 4
    a = sweep.parse_args(["c.toml", "--set", "x=1", "--jobs", "2", "--threads", "3"])
    assert (a.jobs, a.threads) == (2, 3)


@pytest.mark.parametrize("bad", [["--jobs", "0"], ["--jobs", "-1"], ["--jobs", "two"], ["--threads", "0"],
                                 ["--threads", "1.5"], []])
def test_bad_options_are_usage_errors(bad, capsys):
    argv = ["c.toml"] + bad + (["--set", "x=1"] if bad else [])
    with pytest.raises(SystemExit) as e:
        sweep.parse_args(argv)
    assert e.value.code == 2
    assert "error" in capsys.readouterr().err


def test_parse_sets():
    assert sweep.parse_sets(["a.b=1, 2", "c=x"]) == (["a.b", "c"], [["1", "2"], ["x"]])
    for bad in (["a"], ["=1"], ["a="], ["a=1", "a=2"]):
        with pytest.raises(SystemExit):
            sweep.parse_sets(bad)


FAKE = r'''#!/usr/bin/python3
# Stand-in for `screwdem run CASE --set k=v ... --out DIR ... --threads M`: notes its threads and
# how many runs were going at once (waiting up to 10 s for a second one), writes summary.json.
import glob, json, os, sys, time
a = sys.argv
out = a[a.index("--out") + 1]
threads = int(a[a.index("--threads") + 1])
os.makedirs(out, exist_ok=True)
marks = os.path.join(os.path.dirname(out), "running_")
open(marks + os.path.basename(out), "w").close()
want = int(os.environ.get("FAKE_EXPECT_TOGETHER", "1"))
end = time.monotonic() + 10
while len(glob.glob(marks + "*")) < want and time.monotonic() < end:
    time.sleep(0.02)
seen = len(glob.glob(marks + "*"))
x = float([s.split("=", 1)[1] for s in a if s.startswith("x=")][0])
json.dump({"status": "finished", "threads": threads, "together": seen, "feed_rate_mean_kg_per_s": 0.01 * x,
           "feed_rate_mean_ci95_low_kg_per_s": None}, open(os.path.join(out, "summary.json"), "w"))
'''


def test_runs_get_the_threads_and_go_side_by_side(tmp_path, monkeypatch):
    fake = tmp_path / "fake_screwdem"
    fake.write_text(FAKE)
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    case = tmp_path / "case.toml"
    case.write_text("")
    out = tmp_path / "sweep"
    monkeypatch.setenv("FAKE_EXPECT_TOGETHER", "2")
    code = sweep.main([str(case), "--set", "x=1,2", "--jobs", "2", "--threads", "3", "--screwdem", str(fake),
                       "--out", str(out)])
    assert code == 0
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert [float(r["threads"]) for r in rows] == [3, 3]
    assert [float(r["together"]) for r in rows] == [2, 2]  # both runs were going at once
    assert [float(r["feed_rate_mean_kg_per_s"]) for r in rows] == [0.01, 0.02]
    assert [r["feed_rate_mean_ci95_low_kg_per_s"] for r in rows] == ["", ""]  # null: empty, never 0
    meta = json.load(open(out / "sweep.json"))
    assert (meta["jobs"], meta["threads_per_run"]) == (2, 3)
