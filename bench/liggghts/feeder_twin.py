"""The LIGGGHTS twin of a screwdem hopper-feeder case (cases/bench/feeder.toml, cases/lab_feeder.toml).

From one screwdem case file this writes everything both codes need to run the same feeder from the
same developed state:
  * the meshes, written by `screwdem mesh` from the case's generator blocks (ASCII STL, exact digits),
    read by both codes;
  * `feeder_case.in`, the LIGGGHTS variables of the case (box, time step, materials, insertion region
    and rate, sizes, rotation), included by bench/liggghts/feeder.in;
  * a LAMMPS data file (atom style granular) of a screwdem snapshot: positions, velocities, spins,
    diameters and densities of every particle present;
  * `twin.toml`, the screwdem side: the case with its fills replaced by an [[import]] of that data
    file, its generators replaced by the STL files and its rate insertion starting at t = 0.

The twin starts at a snapshot taken at a whole number of screw revolutions, so the screw of both
codes starts in the orientation of the STL file (the generator's). Neither code carries tangential
history across the data file; both rebuild it during the untimed warm-up.

Outlet: LIGGGHTS has no outlet region, so its box ends at the top of the case's outlet box
(`boundary f f f`: a particle whose centre leaves the box is deleted as lost at the next neighbour
rebuild). The case's outlet must therefore be a box whose top face is below every wall and whose
sides enclose the domain, i.e. "everything below z = z_out"; load_feeder_case() checks that.

Standard library only (tomllib: Python >= 3.11) plus h5py for the snapshot.
"""
import math
import os
import subprocess
import tomllib

# LIGGGHTS atom types: 1 = the particle material, 2 = the wall material.
PARTICLE_TYPE, WALL_TYPE = 1, 2


class TwinError(Exception):
    """The case cannot be twinned (the message says which key and why)."""


def load_feeder_case(path):
    """The case as a dict, checked for what the twin supports; adds a '_twin' dict of derived values."""
    with open(path, "rb") as f:
        case = tomllib.load(f)
    mats = {m["name"]: m for m in case["materials"]}
    meshes = case.get("mesh", [])
    wall_mats = {m["material"] for m in meshes}
    if len(wall_mats) != 1:
        raise TwinError("%s: every [[mesh]] must have the same material (LIGGGHTS type 2)" % path)
    rates = [i for i in case.get("insertion", []) if i.get("kind", "fill") == "rate"]
    if len(rates) != 1:
        raise TwinError("%s: exactly one rate [[insertion]] is supported" % path)
    rate = rates[0]
    part_mats = {i["material"] for i in case.get("insertion", [])}
    if len(part_mats) != 1:
        raise TwinError("%s: all insertions must use one material" % path)
    size = rate["size"]
    if size.get("kind") == "monodisperse":
        radii = [(size["radius"], 1.0)]
    elif size.get("kind") == "bidisperse":
        radii = [(size["radius"], 1.0 - size["fraction2"]), (size["radius2"], size["fraction2"])]
    else:
        raise TwinError("%s: rate insertion size must be monodisperse or bidisperse (LIGGGHTS 3.8 templates "
                        "have constant radii)" % path)
    reg = rate["region"]
    if reg.get("kind") != "cylinder" or [abs(c) for c in reg["axis_dir"]] != [0.0, 0.0, 1.0] or reg.get("inner_radius", 0):
        raise TwinError("%s: the rate insertion region must be a full cylinder along z" % path)
    outlets = case.get("outlet", [])
    dom = case["domain"]
    if len(outlets) != 1 or outlets[0]["region"].get("kind", "box") != "box":
        raise TwinError("%s: exactly one box [[outlet]] is supported" % path)
    o = outlets[0]["region"]
    for k in (0, 1):
        if o["lo"][k] > dom["lo"][k] or o["hi"][k] < dom["hi"][k]:
            raise TwinError("%s: the outlet box must span the domain in x and y (it stands for LIGGGHTS' "
                            "box face z = outlet.region.hi[2])" % path)
    rot = [m for m in meshes if m.get("motion", "fixed") == "rotate"]
    if len(rot) != 1 or "rpm" not in rot[0]:
        raise TwinError("%s: exactly one rotating [[mesh]] with rpm is supported" % path)
    if "dt" not in case.get("time", {}):
        raise TwinError("%s: the twin needs an explicit time.dt" % path)
    pm, wm = mats[part_mats.pop()], mats[wall_mats.pop()]
    inter = {}
    for it in case["interactions"]:
        inter[frozenset((it["a"], it["b"]))] = it
    pp = inter[frozenset((pm["name"],))]
    pw = inter[frozenset((pm["name"], wm["name"]))]
    zc = reg["axis_point"][2] if reg["axis_dir"][2] > 0 else reg["axis_point"][2] - reg["length"]
    case["_twin"] = dict(
        particle_material=pm, wall_material=wm, pp=pp, pw=pw, radii=radii, rate=rate,
        rate_region=dict(x=reg["axis_point"][0], y=reg["axis_point"][1], r=reg["radius"], zlo=zc, zhi=zc + reg["length"]),
        box_lo=[dom["lo"][0], dom["lo"][1], o["hi"][2]], box_hi=list(dom["hi"]), rot=rot[0],
        period=60.0 / rot[0]["rpm"], dt=case["time"]["dt"], outlet_z=o["hi"][2])
    return case


def write_meshes(case, outdir, screwdem):
    """Writes <name>.stl for every generator [[mesh]] with `screwdem mesh`; returns {name: path}."""
    os.makedirs(outdir, exist_ok=True)
    paths = {}
    for m in case.get("mesh", []):
        if "generator" not in m:
            raise TwinError("mesh '%s': only generator meshes are twinned" % m.get("name"))
        out = os.path.join(outdir, m["name"] + ".stl")
        cmd = [screwdem, "mesh", m["generator"], "--out", out, "--set", "ascii=true"]
        for k, v in m.get("parameters", {}).items():
            cmd += ["--set", "%s=%s" % (k, fmt_value(v))]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        drop_degenerate_facets(out)
        paths[m["name"]] = out
    return paths


DEGENERATE_AREA_RATIO = 1e-12  # walls::degenerate_area_ratio (include/screwdem/walls/mesh_wall.hpp)


def drop_degenerate_facets(path):
    """Removes from an ASCII STL the facets a generated screwdem wall drops (area below 1e-12 x the
    longest edge squared, or a repeated vertex): a case reading the file refuses them, and a
    generator mesh leaves them out, so the file then holds exactly the triangles the generated wall
    uses. Kept facets are copied verbatim (exact digits). Returns the number dropped."""
    with open(path) as f:
        lines = f.readlines()
    out, facet, dropped = [], [], 0
    for ln in lines:
        w = ln.split()
        if w[:1] == ["facet"]:
            facet = [ln]
            continue
        if facet:
            facet.append(ln)
            if w[:1] == ["endfacet"]:
                v = [[float(x) for x in q.split()[1:4]] for q in facet if q.split()[:1] == ["vertex"]]
                e = [[v[(k + 1) % 3][i] - v[k][i] for i in range(3)] for k in range(3)]
                c = [e[0][1] * e[2][2] - e[0][2] * e[2][1], e[0][2] * e[2][0] - e[0][0] * e[2][2],
                     e[0][0] * e[2][1] - e[0][1] * e[2][0]]
                area = 0.5 * math.sqrt(sum(x * x for x in c))
                longest2 = max(sum(x * x for x in q) for q in e)
                if v[0] == v[1] or v[1] == v[2] or v[0] == v[2] or area < DEGENERATE_AREA_RATIO * longest2:
                    dropped += 1
                else:
                    out.extend(facet)
                facet = []
            continue
        out.append(ln)
    if dropped:
        with open(path, "w") as f:
            f.writelines(out)
    return dropped


def fmt_value(v):
    """A generator parameter as `screwdem mesh --set` text (numbers in shortest exact form)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_liggghts_vars(case, path, mesh_paths):
    """The LIGGGHTS `variable` lines of the case (feeder.in includes this file)."""
    t = case["_twin"]
    pm, wm, pp, pw = t["particle_material"], t["wall_material"], t["pp"], t["pw"]
    rot = t["rot"]
    lines = ["# written by bench/liggghts/feeder_twin.py from %s" % case.get("title", "")]

    def var(name, value):
        lines.append("variable %-10s index %s" % (name, value))

    for k, ax in enumerate("xyz"):
        var(ax + "lo", repr(t["box_lo"][k]))
        var(ax + "hi", repr(t["box_hi"][k]))
    var("dt", repr(t["dt"]))
    var("E1", repr(float(pm["youngs_modulus"])))
    var("E2", repr(float(wm["youngs_modulus"])))
    var("nu1", repr(pm.get("poisson_ratio", 0.3)))
    var("nu2", repr(wm.get("poisson_ratio", 0.3)))
    var("e11", repr(pp.get("restitution", 0.5)))
    var("e12", repr(pw.get("restitution", 0.5)))
    var("mu11", repr(pp.get("friction", 0.5)))
    var("mu12", repr(pw.get("friction", 0.5)))
    var("rho", repr(float(pm["density"])))
    (r1, f1) = t["radii"][0]
    (r2, f2) = t["radii"][-1] if len(t["radii"]) > 1 else t["radii"][0]
    var("r1", repr(r1))
    var("r2", repr(r2))
    var("f1", repr(f1 if len(t["radii"]) > 1 else 0.5))
    var("f2", repr(f2 if len(t["radii"]) > 1 else 0.5))
    g = t["rate_region"]
    for k in ("x", "y", "r", "zlo", "zhi"):
        var("ins_" + k, repr(g[k]))
    var("massrate", repr(float(t["rate"]["mass_rate"])))
    var("gz", repr(-case["domain"].get("gravity", [0, 0, -9.81])[2]))
    var("period", repr(t["period"]))
    ap, ad = rot.get("axis_point", [0, 0, 0]), rot.get("axis_direction", [1, 0, 0])
    var("ox", repr(float(ap[0])))
    var("oy", repr(float(ap[1])))
    var("oz", repr(float(ap[2])))
    var("ax", repr(float(ad[0])))
    var("ay", repr(float(ad[1])))
    var("az", repr(float(ad[2])))
    names = [m["name"] for m in case["mesh"]]
    static = [n for n in names if n != rot["name"]]
    if len(static) != 2:
        raise TwinError("feeder.in expects two fixed meshes (barrel, hopper) and one rotating one")
    var("mesh_a", mesh_paths[static[0]])
    var("mesh_b", mesh_paths[static[1]])
    var("mesh_rot", mesh_paths[rot["name"]])
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_lammps_data(path, snapshot, densities, box_lo, box_hi, title="screwdem snapshot"):
    """LAMMPS data file (atom style granular) of a snapshot: {'id','position','velocity',
    'angular_velocity','radius','material'} arrays. Atoms: id type diameter density x y z; Velocities:
    id vx vy vz wx wy wz. Every particle goes to type 1 (the particle material); two atom types are
    declared because the walls are type 2. Particles outside [box_lo, box_hi) are refused (LIGGGHTS
    would drop them silently)."""
    ids, x, v, w = snapshot["id"], snapshot["position"], snapshot["velocity"], snapshot["angular_velocity"]
    rad, mat = snapshot["radius"], snapshot["material"]
    n = len(ids)
    for i in range(n):
        for k in range(3):
            if not (box_lo[k] <= x[i][k] < box_hi[k]):
                raise TwinError("particle %d at %s is outside the LIGGGHTS box %s..%s" % (ids[i], list(x[i]), box_lo, box_hi))
    with open(path, "w") as f:
        f.write("LAMMPS data file: %s\n\n" % title)
        f.write("%d atoms\n2 atom types\n\n" % n)
        for k, ax in enumerate("xyz"):
            f.write("%.17g %.17g %slo %shi\n" % (box_lo[k], box_hi[k], ax, ax))
        f.write("\nAtoms\n\n")
        for i in range(n):
            f.write("%d %d %.17g %.17g %.17g %.17g %.17g 0 0 0\n"
                    % (ids[i], PARTICLE_TYPE, 2.0 * rad[i], densities[int(mat[i])], x[i][0], x[i][1], x[i][2]))
        f.write("\nVelocities\n\n")
        for i in range(n):
            f.write("%d %.17g %.17g %.17g %.17g %.17g %.17g\n" % (ids[i], v[i][0], v[i][1], v[i][2], w[i][0], w[i][1], w[i][2]))


def read_snapshot(run_dir, time=None):
    """The snapshot of run_dir/run.h5 at `time` (default: the last committed one) as numpy arrays,
    plus its time and the case's material densities (from run_dir/case.toml)."""
    import h5py
    with h5py.File(os.path.join(run_dir, "run.h5"), "r") as f:
        g = f["/snapshots"]
        count = int(g.attrs["count"])
        names = ["%06d" % k for k in range(count)]
        if time is not None:
            names = [min(names, key=lambda s: abs(g[s].attrs["time"] - time))]
        s = g[names[-1]]
        snap = {k: s[k][()] for k in ("id", "position", "velocity", "angular_velocity", "radius", "material")}
        t = float(s.attrs["time"])
    with open(os.path.join(run_dir, "case.toml"), "rb") as f:
        resolved = tomllib.load(f)
    dens = [float(m["density"]) for m in resolved["materials"]]
    return snap, t, dens


def whole_revolutions(t, period, dt):
    """True when t is a whole number of screw periods to within one time step."""
    k = round(t / period)
    return k >= 1 and abs(t - k * period) <= dt


def toml_value(v):
    """A value in TOML syntax (numbers shortest-exact, strings quoted, lists, inline tables)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join("%s = %s" % (k, toml_value(x)) for k, x in v.items()) + " }"
    raise TypeError(v)


def write_twin_toml(case, path, data_file, mesh_paths, end_time, sample_interval):
    """The screwdem side of the twin: the case's physics, meshes from files, an import of data_file
    instead of the fills, the rate insertion from t = 0, the same outlet."""
    out = ['title = %s' % toml_value("twin of: " + case.get("title", ""))]

    def table(name, d, array=False):
        out.append("")
        out.append(("[[%s]]" if array else "[%s]") % name)
        for k, v in d.items():
            out.append("%s = %s" % (k, toml_value(v)))

    table("domain", case["domain"])
    for m in case["materials"]:
        table("materials", m, True)
    for it in case["interactions"]:
        table("interactions", it, True)
    if "contact" in case:
        table("contact", case["contact"])
    for m in case["mesh"]:
        d = {k: v for k, v in m.items() if k not in ("generator", "parameters")}
        d["file"] = mesh_paths[m["name"]]
        table("mesh", d, True)
    table("import", {"file": data_file, "format": "lammps-data", "material": case["_twin"]["particle_material"]["name"]}, True)
    rate = dict(case["_twin"]["rate"])
    rate.pop("start_time", None)
    table("insertion", rate, True)
    for o in case["outlet"]:
        table("outlet", o, True)
    table("time", {"dt": case["time"]["dt"], "end_time": end_time})
    if "neighbour" in case:
        table("neighbour", case["neighbour"])
    table("output", {"timeseries_interval": sample_interval, "snapshot_interval": 0.0})
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def sphere_mass(r, rho):
    return 4.0 / 3.0 * math.pi * r ** 3 * rho


def liggghts_window(text):
    """Equivalence figures of the timed LIGGGHTS run from its thermo table (columns of feeder.in):
    particles at start/end, discharge rate [kg/s] = (inserted mass - change of mass present) / T,
    mean pp contacts per particle and mean translational KE over the rows of the window."""
    lines = text[text.rfind("BENCH_PHASE timed"):].splitlines()
    for i, ln in enumerate(lines):
        if ln.split()[:1] == ["Step"]:
            hdr = ln.split()
            rows = []
            for ln2 in lines[i + 1:]:
                f = ln2.split()
                if len(f) != len(hdr):
                    break
                try:
                    rows.append([float(x) for x in f])
                except ValueError:
                    break
            break
    else:
        raise TwinError("no thermo table after BENCH_PHASE timed")
    if len(rows) < 2:
        raise TwinError("fewer than two thermo rows in the timed window")
    col = {h: k for k, h in enumerate(hdr)}
    a, b = rows[0], rows[-1]
    return dict(steps=int(b[col["Step"]] - a[col["Step"]]), particles_start=a[col["Atoms"]], particles_end=b[col["Atoms"]],
                particles_mean=sum(r[col["Atoms"]] for r in rows) / len(rows),
                discharged_kg=(b[col["mins"]] - a[col["mins"]]) - (b[col["mtot"]] - a[col["mtot"]]),
                inserted_kg=b[col["mins"]] - a[col["mins"]],
                contacts_pp=sum(r[col["cnavg"]] for r in rows) / len(rows),
                ke_J=sum(r[col["KinEng"]] for r in rows) / len(rows), samples=len(rows))


SERIES = ("time", "particles_present", "contact_count", "wall_contacts", "kinetic_energy", "inserted_count",
          "mass_present", "removed_mass")


def read_series(out_dir):
    """The committed rows of the time series screwdem_window needs, as lists."""
    import h5py
    with h5py.File(os.path.join(out_dir, "run.h5"), "r") as f:
        ts = f["/timeseries"]
        n = int(ts.attrs["rows"])
        return {k: [float(x) for x in ts[k][:n]] for k in SERIES}


def screwdem_window(out_dir, t_start, t_end, start_dir=None):
    """The same figures for a screwdem run over [t_start, t_end] from the time series of its run.h5
    (pp contacts = total - wall contacts, two ends each; discharge = change of the cumulative mass
    removed by the outlets, which a restart carries on, between the first and last rows). A run
    restarted at t_start has no row at t_start: its last row is taken from start_dir (the run the
    restart continued), so both codes' windows start at the same sample."""
    eps = 1e-9
    s = read_series(out_dir)
    if start_dir is not None and not any(abs(t - t_start) <= eps for t in s["time"]):
        w = read_series(start_dir)
        k = [i for i, t in enumerate(w["time"]) if abs(t - t_start) <= eps]
        if not k:
            raise TwinError("%s: no time-series row at t = %g" % (start_dir, t_start))
        s = {c: [w[c][k[-1]]] + s[c] for c in SERIES}
    t = s["time"]
    sel = [k for k in range(len(t)) if t_start - eps <= t[k] <= t_end + eps]
    if len(sel) < 2 or abs(t[sel[0]] - t_start) > eps:
        raise TwinError("%s: the time series does not cover [%g, %g] from its start" % (out_dir, t_start, t_end))
    npart, cc, wc, ke = s["particles_present"], s["contact_count"], s["wall_contacts"], s["kinetic_energy"]
    ins, mp, rm = s["inserted_count"], s["mass_present"], s["removed_mass"]
    a, b = sel[0], sel[-1]
    return dict(particles_start=float(npart[a]), particles_end=float(npart[b]),
                particles_mean=sum(float(npart[k]) for k in sel) / len(sel), discharged_kg=float(rm[b] - rm[a]),
                inserted_kg=float(rm[b] - rm[a]) + float(mp[b] - mp[a]), inserted_count=int(ins[b] - ins[a]),
                contacts_pp=sum(2.0 * (cc[k] - wc[k]) / npart[k] for k in sel) / len(sel),
                ke_J=sum(float(ke[k]) for k in sel) / len(sel), samples=len(sel))
