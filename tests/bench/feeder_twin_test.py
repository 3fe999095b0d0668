#!/usr/bin/python3
"""Tests of bench/liggghts/feeder_twin.py (the LIGGGHTS twin of the feeder cases) and of the two feeder
cases themselves. Run by ctest (feeder_twin_test):

    /usr/bin/python3 tests/bench/feeder_twin_test.py --binary build/screwdem

* The LAMMPS data file written from a snapshot is read back by screwdem's own importer (a one-step
  run of a twin case importing it, with gravity and every wall out of reach): the first snapshot of
  that run must hold the written positions, velocities, spins and radii to the last bit (%.17g
  round-trips a double), and the importer must see the density that was written.
* drop_degenerate_facets removes exactly the facets a generated wall drops (repeated vertex, or area
  below 1e-12 x longest edge^2) and copies the others verbatim.
* liggghts_window: the discharge is the inserted mass minus the change of the mass present,
  computed here by hand from a thermo table.
* cases/bench/feeder.toml and cases/lab_feeder.toml load and pass `screwdem check`.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench", "liggghts"))
import feeder_twin as ft  # noqa: E402

BINARY = os.environ.get("SCREWDEM_BINARY", os.path.join(ROOT, "build", "screwdem"))


class LammpsDataRoundTrip(unittest.TestCase):
    def test_screwdem_reads_back_what_was_written(self):
        import h5py
        # Awkward doubles (not short decimals), two radii, spins on every axis.
        snap = {
            "id": [7, 3, 1000001],
            "position": [[0.1 / 3, -0.2 / 7, 0.3 / 11], [0.04 + 1e-17, 0.01 * math.pi, -0.01 * math.e], [-0.04, 0.04, 0.0]],
            "velocity": [[0.1, -0.2, 0.3 / 7], [0.0, 0.0, -1.0 / 3], [1e-9, -2e-9, 3e-9]],
            "angular_velocity": [[1.0 / 3, 2.0, -3.0], [0.0, 10.0 / 7, 0.0], [-5.5, 0.25, 1e-3]],
            "radius": [0.0009, 0.0011, 0.001 / 3 * 2],
            "material": [0, 0, 0],
        }
        with tempfile.TemporaryDirectory() as d:
            data = os.path.join(d, "state.data")
            ft.write_lammps_data(data, snap, [2500.0], [-0.05, -0.05, -0.05], [0.05, 0.05, 0.05])
            case = os.path.join(d, "c.toml")
            with open(case, "w") as f:
                f.write('[domain]\nlo = [-0.05, -0.05, -0.05]\nhi = [0.05, 0.05, 0.05]\nboundary = "open"\n'
                        'gravity = [0.0, 0.0, 0.0]\n[[materials]]\nname = "glass"\nyoungs_modulus = 5e6\n'
                        'density = 1000.0\n[[interactions]]\na = "glass"\nb = "glass"\n'
                        '[[import]]\nfile = "state.data"\nformat = "lammps-data"\nmaterial = "glass"\n'
                        '[time]\ndt = 1e-12\nend_time = 1e-12\n[output]\nsnapshot_interval = 0.0\n')
            p = subprocess.run([BINARY, "run", case, "--quiet", "--out", os.path.join(d, "out")],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
            self.assertEqual(p.returncode, 0, p.stdout)
            with h5py.File(os.path.join(d, "out", "run.h5"), "r") as f:
                s = f["/snapshots/000000"]
                x, v, w, r = s["position"][()], s["velocity"][()], s["angular_velocity"][()], s["radius"][()]
            # screwdem gives the particles its own ids and order: match them by their exact position
            self.assertEqual(len(x), 3)
            row = {tuple(snap["position"][i]): i for i in range(3)}
            for k in range(3):
                i = row.get(tuple(float(c) for c in x[k]))
                self.assertIsNotNone(i, "position %s was not written" % list(x[k]))
                self.assertEqual(list(v[k]), snap["velocity"][i])
                self.assertEqual(list(w[k]), snap["angular_velocity"][i])
                self.assertEqual(r[k], snap["radius"][i])
            # the density column (2500) wins over the material's (1000): the KE at t = 0 says which
            with h5py.File(os.path.join(d, "out", "run.h5"), "r") as f:
                ke0 = float(f["/timeseries/kinetic_energy"][0])
            ke = sum(0.5 * 4.0 / 3.0 * math.pi * snap["radius"][i] ** 3 * 2500.0 * sum(c * c for c in snap["velocity"][i])
                     for i in range(3))
            self.assertAlmostEqual(ke0 / ke, 1.0, places=12)

    def test_particle_outside_the_box_is_refused(self):
        snap = {"id": [1], "position": [[0.0, 0.0, -0.03]], "velocity": [[0, 0, 0]], "angular_velocity": [[0, 0, 0]],
                "radius": [0.001], "material": [0]}
        with tempfile.TemporaryDirectory() as d, self.assertRaises(ft.TwinError):
            ft.write_lammps_data(os.path.join(d, "s.data"), snap, [2500.0], [-0.05, -0.05, -0.018], [0.05, 0.05, 0.05])


FACET = """  facet normal 0 0 1
    outer loop
      vertex %s
      vertex %s
      vertex %s
    endloop
  endfacet
"""


class DegenerateFacets(unittest.TestCase):
    def test_drops_exactly_the_degenerate_ones(self):
        good1 = FACET % ("0 0 0", "0.001 0 0", "0 0.001 0")
        good2 = FACET % ("0.001 0 0", "0.001 0.001 0", "0 0.001 0")
        # a sliver that is thin but not degenerate: area / longest^2 = 5e-7 >> 1e-12
        thin = FACET % ("0 0 0", "0.001 0 0", "0.0005 0.000000001 0")
        repeated = FACET % ("0 0 0", "0 0 0", "0 0.001 0")
        collinear = FACET % ("0 0 0", "0.001 0 0", "0.002 0 0")  # area 0
        tiny = FACET % ("0 0 0", "0.001 0 0", "0.0005 1e-19 0")  # area / longest^2 = 5e-17
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "m.stl")
            with open(p, "w") as f:
                f.write("solid m\n" + good1 + repeated + thin + collinear + good2 + tiny + "endsolid m\n")
            self.assertEqual(ft.drop_degenerate_facets(p), 3)
            with open(p) as f:
                self.assertEqual(f.read(), "solid m\n" + good1 + thin + good2 + "endsolid m\n")


class LiggghtsWindow(unittest.TestCase):
    def test_discharge_is_inserted_minus_change_of_mass_present(self):
        log = """BENCH_PHASE warmup
    Step    Atoms         KinEng          cnavg           mtot           nins           mins
       0     100   1.0   2.0   0.5   0   0
BENCH_PHASE timed
    Step    Atoms         KinEng          cnavg           mtot           nins           mins
     500     100   1.0   2.0   0.50   10   0.010
     750     105   2.0   3.0   0.52   20   0.030
    1000      98   3.0   4.0   0.49   30   0.050
Loop time of 1.0 on 1 procs for 500 steps with 98 atoms
"""
        w = ft.liggghts_window(log)
        self.assertEqual(w["steps"], 500)
        # inserted 0.040 kg while the mass present fell by 0.010 kg: 0.050 kg left through the slot
        self.assertAlmostEqual(w["discharged_kg"], 0.050, places=15)
        self.assertAlmostEqual(w["inserted_kg"], 0.040, places=15)
        self.assertAlmostEqual(w["contacts_pp"], 3.0, places=15)
        self.assertAlmostEqual(w["ke_J"], 2.0, places=15)
        self.assertEqual((w["particles_start"], w["particles_end"]), (100, 98))


class FeederCasesCheck(unittest.TestCase):
    def check(self, rel):
        p = subprocess.run([BINARY, "check", os.path.join(ROOT, rel), "--no-estimate"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, universal_newlines=True)
        self.assertEqual(p.returncode, 0, p.stdout)
        self.assertIn("check: OK", p.stdout)
        return p.stdout

    def test_bench_feeder(self):
        self.check("cases/bench/feeder.toml")

    def test_lab_feeder(self):
        out = self.check("cases/lab_feeder.toml")
        n = int(out.split("particles", 1)[1].split()[0])
        self.assertGreater(n, 50000)  # ~1e5 beads: the fills alone hold more than half of them

    def test_twin_accepts_both_cases(self):
        for rel in ("cases/bench/feeder.toml", "cases/lab_feeder.toml"):
            c = ft.load_feeder_case(os.path.join(ROOT, rel))
            self.assertLess(c["_twin"]["outlet_z"], -c["mesh"][1]["parameters"]["radius"])  # below the barrel


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default=BINARY)
    a, rest = ap.parse_known_args()
    BINARY = os.path.abspath(a.binary)
    unittest.main(argv=[sys.argv[0]] + rest)
