#!/usr/bin/env python3
"""`mpirun -np 2 screwdem run CASE` end to end: a box case filled at set-up runs on two ranks and
writes summary.json (rank 0) with the particle count conserved; a case with a feature the
decomposed run does not support is refused once, with exit code 2, naming the key and the fix."""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

CASE = """
title = "box on two ranks"
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.06, 0.03, 0.03]
boundary = ["periodic", "walls", "walls"]
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
[[materials]]
name = "glass"
youngs_modulus = 5e6
density = 2500.0
[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
[[insertion]]
kind = "fill"
method = "lattice"
material = "glass"
size = { kind = "monodisperse", radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.06, 0.03, 0.03] }
count = 300
seed = 3
[time]
dt = 4e-5
end_time = 0.04
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--mpiexec", required=True)
    a = ap.parse_args()
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        case = tmp / "box.toml"
        case.write_text(CASE)
        out = tmp / "run"
        r = subprocess.run([a.mpiexec, "-np", "2", a.binary, "run", str(case), "--out", str(out), "--threads", "1"],
                           capture_output=True, text=True, timeout=240)
        print(r.stdout)
        print(r.stderr, file=sys.stderr)
        if r.returncode != 0:
            failures.append(f"np 2 run exited {r.returncode}")
        else:
            s = json.loads((out / "summary.json").read_text())
            if s["parallel"]["ranks"] != 2:
                failures.append(f"summary.json says {s['parallel']['ranks']} ranks")
            if s["start"]["particles"] != 300 or s["end"]["particles"] != 300:
                failures.append(f"particles {s['start']['particles']} -> {s['end']['particles']}, expected 300 -> 300")
            if s["steps"] != 1000:
                failures.append(f"steps {s['steps']}, expected 1000")
            if r.stdout.count("done:") != 1:
                failures.append("the final line was not printed once (rank 0 only)")
        # Unsupported: the demo case asks for snapshots.
        demo = pathlib.Path(__file__).resolve().parents[2] / "cases" / "demo_settle.toml"
        r = subprocess.run([a.mpiexec, "-np", "2", a.binary, "run", str(demo), "--out", str(tmp / "demo")],
                           capture_output=True, text=True, timeout=120)
        if r.returncode != 2:
            failures.append(f"unsupported feature: exit code {r.returncode}, expected 2")
        if r.stderr.count("output.snapshot_interval") != 1 or "run with 1 rank" not in r.stderr:
            failures.append("unsupported feature: message should name output.snapshot_interval once and the fix: " + r.stderr)
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
