#!/usr/bin/python3
"""Write the geometry and the initial packing of cases/validation/couette_monolayer.toml.

DEM analogue of the 2-D Couette cell of the seed paper (shared/seeds/001_*, section 2):
r_i = 0.16 m, r_o = 0.27 m, d_p = 0.01 m, bidisperse 0.9 d_p / 1.1 d_p in equal numbers, total
disc area / annulus area = 0.82 by default (--phi; the seed's 0.76 gives an unjammed layer with no
pressure in DEM). Files written next to this script:

  couette_inner.obj   rotating inner cylinder, radius r_i, with N_CAV semicircular cavities of
                      diameter d_p cut into it (as the seed's inner cylinder), z in [0, H]
  couette_outer.obj   fixed smooth outer cylinder, radius r_o (polygon of N_OUT sides), z in [0, H]
  couette_lid.obj     square plane z = LID over the whole box (two triangles)
  couette_packing.csv one layer of spheres resting on the base (z = R), random, no overlaps

The packing: one small sphere at the centre of each cavity (held fixed), the other N - 80 placed
at random in the annulus r_i + R < r < r_o - R, then the in-plane
overlaps are removed by gradient descent on a harmonic overlap energy (a 2-D "push apart"), so
the discs of the equatorial sections overlap by less than 1e-4 d_p. Deterministic (seed 1).
Run: cases/validation/make_couette_monolayer.py [--check] [--phi 0.82] [--packing FILE]
(--check only prints the numbers; about 2-4 min).
"""
import argparse
import math
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

R_I, R_O, D_P = 0.16, 0.27, 0.01
H = 0.015                  # the cylinder meshes span z in [0, H]
LID = 0.0115               # frictionless lid plane (couette_lid.obj) at 1.15 d_p: spheres cannot climb
                           # onto each other (a small one can rise 0.25 d_p, 4 % in-plane overlap)
PHI_BAR = 0.82             # areal fraction of all discs over the annulus r_i < r < r_o (seed: 0.76)
N_CAV = 80                 # cavities in the inner cylinder (pitch 2 pi r_i / 80 = 1.26 d_p)
N_ARC = 12                 # segments per cavity arc
N_OUT = 480                # sides of the outer polygon (sagitta 5.8e-5 m = 0.006 d_p)
RADII = (0.45 * D_P, 0.55 * D_P)
HERE = os.path.dirname(os.path.abspath(__file__))


def inner_profile():
    """Closed polyline (x, y) of the inner cylinder's cross-section, counter-clockwise."""
    pts = []
    half = math.asin(0.5 * D_P / R_I)
    pitch = 2 * math.pi / N_CAV
    for k in range(N_CAV):
        t0 = k * pitch
        # land between cavities: from t0 + half to t0 + pitch - half (a few points)
        for t in np.linspace(t0 + half, t0 + pitch - half, 3)[:-1]:
            pts.append((R_I * math.cos(t), R_I * math.sin(t)))
        # cavity centred on the rim point at t0 + pitch: semicircle of radius d/2 bulging inward
        tc = t0 + pitch
        c = np.array([R_I * math.cos(tc), R_I * math.sin(tc)]) * math.cos(half)
        a = np.array([R_I * math.cos(tc - half), R_I * math.sin(tc - half)])
        b = np.array([R_I * math.cos(tc + half), R_I * math.sin(tc + half)])
        rho = 0.5 * D_P
        ang_a = math.atan2(*(a - c)[::-1])
        ang_b = math.atan2(*(b - c)[::-1])
        # go from a to b the long way round through the inside (towards the axis), i.e. clockwise
        while ang_b > ang_a:
            ang_b -= 2 * math.pi
        for s in np.linspace(ang_a, ang_b, N_ARC + 1)[:-1]:
            pts.append((c[0] + rho * math.cos(s), c[1] + rho * math.sin(s)))
    return np.array(pts)


def extrude_obj(path, prof, comment):
    n = len(prof)
    with open(path, "w") as f:
        f.write(f"# {comment}\n# written by make_couette_monolayer.py; {2 * n} triangles\n")
        for z in (0.0, H):
            for x, y in prof:
                f.write(f"v {x:.10g} {y:.10g} {z:.10g}\n")
        for i in range(n):
            j = (i + 1) % n
            a, b, c, d = i + 1, j + 1, j + 1 + n, i + 1 + n
            f.write(f"f {a} {b} {c}\nf {a} {c} {d}\n")


def cavity_centres():
    half = math.asin(0.5 * D_P / R_I)
    tc = 2 * math.pi / N_CAV * np.arange(1, N_CAV + 1)
    return np.c_[np.cos(tc), np.sin(tc)] * R_I * math.cos(half)


def packing(phi_bar, seed=1):
    """One small sphere at the centre of every cavity (as the seed's discs settle into them), the
    rest at random in the annulus, overlaps removed with the cavity spheres held fixed."""
    rng = np.random.default_rng(seed)
    area = math.pi * (R_O**2 - R_I**2)
    mean_a = math.pi * 0.5 * (RADII[0]**2 + RADII[1]**2)
    n = int(round(phi_bar * area / mean_a))
    n -= n % 2
    rad = np.repeat(RADII, n // 2)
    # the first N_CAV small spheres go into the cavities
    small = np.flatnonzero(rad == RADII[0])
    order = np.r_[small[:N_CAV], np.setdiff1d(np.arange(n), small[:N_CAV])]
    rad = rad[order]
    rest = rad[N_CAV:].copy()
    rng.shuffle(rest)
    rad[N_CAV:] = rest
    r = np.sqrt(rng.uniform((R_I + 1.0 * D_P)**2, (R_O - 0.6 * D_P)**2, n))
    t = rng.uniform(0, 2 * math.pi, n)
    p = np.c_[r * np.cos(t), r * np.sin(t)]
    p[:N_CAV] = cavity_centres()
    free = np.ones(n, bool)
    free[:N_CAV] = False
    gap = 2e-5 * D_P
    for it in range(40000):
        i, j = cKDTree(p).query_pairs(2 * RADII[1] + gap, output_type="ndarray").T
        dx = p[i] - p[j]
        dist = np.sqrt((dx**2).sum(1))
        ov = np.maximum(rad[i] + rad[j] + gap - dist, 0.0)
        f = (0.5 * ov / dist)[:, None] * dx
        step = np.zeros_like(p)
        np.add.at(step, i, f)
        np.add.at(step, j, -f)
        step[~free] = 0.0
        rr = np.linalg.norm(p, axis=1)
        lo = np.where(free, R_I + rad + gap, 0.0)
        hi = R_O - rad - gap
        wall = np.where(rr < lo, lo - rr, np.where(rr > hi, hi - rr, 0.0))
        step += (wall / rr)[:, None] * p
        worst = max(ov.max(), np.abs(wall).max())
        if worst < 1e-4 * D_P:
            break
        p += step
    return p, rad, it, worst, n, area


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="print numbers, write nothing")
    ap.add_argument("--phi", type=float, default=PHI_BAR, help=f"areal fraction of all discs over the annulus (default {PHI_BAR})")
    ap.add_argument("--packing", default="couette_packing.csv", help="packing file name (next to this script)")
    a = ap.parse_args()
    p, rad, it, worst, n, area = packing(a.phi)
    phi = (math.pi * rad**2).sum() / area
    print(f"particles={n} phi_area={phi:.5f} push_apart_iterations={it} worst_overlap_over_d={worst / D_P:.2e}")
    if a.check:
        return 0
    extrude_obj(os.path.join(HERE, "couette_inner.obj"), inner_profile(),
                f"inner cylinder r_i={R_I} m with {N_CAV} semicircular cavities of diameter {D_P} m, z in [0, {H}]")
    t = np.linspace(0, 2 * math.pi, N_OUT, endpoint=False)
    extrude_obj(os.path.join(HERE, "couette_outer.obj"), np.c_[R_O * np.cos(t), R_O * np.sin(t)],
                f"outer cylinder r_o={R_O} m, {N_OUT}-gon, z in [0, {H}]")
    with open(os.path.join(HERE, "couette_lid.obj"), "w") as f:
        f.write(f"# lid plane z = {LID} m; make_couette_monolayer.py\n")
        for x, y in ((-0.3, -0.3), (0.3, -0.3), (0.3, 0.3), (-0.3, 0.3)):
            f.write(f"v {x} {y} {LID}\n")
        f.write("f 1 2 3\nf 1 3 4\n")
    with open(os.path.join(HERE, a.packing), "w") as f:
        f.write(f"# {n} spheres resting on the base (80 in the cavities), disc area / annulus area = {phi:.5f}; make_couette_monolayer.py\n")
        f.write("x,y,z,radius\n")
        for (x, y), R in zip(p, rad):
            f.write(f"{x:.9g},{y:.9g},{R * (1 + 1e-4):.9g},{R:.9g}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
