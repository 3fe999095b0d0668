"""Forces, torques and contact lists in snapshots (docs/output.md), read back with the module's
readers, h5py and an XML parse of run.xmf (and ParaView's own reader when pvpython is installed)."""
import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import screwdem

CASE = """
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.03, 0.03, 0.05]
boundary = "walls"
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.0015, max_radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.03, 0.03, 0.02] }
count = 120
seed = 5
[time]
dt = 2e-5
end_time = 0.12
[output]
snapshot_times = [0.08, 0.1]
snapshot_fields = ["force", "torque"]
snapshot_contacts = true
"""


@pytest.fixture(scope="module")
def bed_run(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("contacts"))
    scene = screwdem.load_case_from_string(CASE, os.path.join(out, "bed.toml"), [])
    screwdem.run_case(scene, out, threads=1)
    return screwdem.RunFile(out)


def test_snapshot_steps_are_first_listed_and_last(bed_run):
    # 0.08 s and 0.1 s at dt = 2e-5 s are steps 4000 and 5000; the run ends at step 6000.
    assert bed_run.snapshot_steps().tolist() == [0, 4000, 5000, 6000]


def test_readers_return_forces_torques_and_contacts_with_units(bed_run):
    s = bed_run.snapshot(1)
    c = bed_run.contacts(1)
    assert c is not None and c.step == s.step == 4000 and c.time == pytest.approx(0.08)
    assert s["force"].shape == s["torque"].shape == s["position"].shape
    assert s.units["force"] == "N" and s.units["torque"] == "N m"
    assert c.units == {"id_i": "1", "id_j": "1", "wall": "1", "point": "m", "force": "N", "branch": "m",
                       "branch_j": "m", "overlap": "m"}
    assert c.wall_names[:6] == ["box_x_lo", "box_x_hi", "box_y_lo", "box_y_hi", "box_z_lo", "box_z_hi"]
    assert c.count > 100 and c["force"].shape == (c.count, 3) and np.all(c["overlap"] > 0)
    assert np.all(c["wall"][c.pair_contacts()] == -1) and np.all(c["wall"][c.wall_contacts()] >= 0)


def test_contact_forces_sum_to_particle_forces(bed_run):
    for k in range(bed_run.snapshot_count()):
        s, c = bed_run.snapshot(k), bed_run.contacts(k)
        assert c is not None
        summed = c.force_on_particles(s["id"])
        scale = np.abs(c["force"]).sum() / max(c.count, 1) + 1e-300
        assert np.abs(summed - s["force"]).max() <= 1e-10 * scale
        # Newton's third law: the pair forces cancel, what the particles feel in total is the walls'.
        walls = c["force"][c.wall_contacts()].sum(axis=0)
        assert np.abs(s["force"].sum(axis=0) - walls).max() <= 1e-10 * scale * max(c.count, 1)


def test_torque_is_branch_cross_force(bed_run):
    # No rolling resistance: each contact's torque on i is branch x force, on j branch_j x (-force).
    s, c = bed_run.snapshot(2), bed_run.contacts(2)
    row = {int(i): k for k, i in enumerate(s["id"].tolist())}
    torque = np.zeros_like(s["torque"])
    for q in range(c.count):
        i = row[int(c["id_i"][q])]
        torque[i] += np.cross(c["branch"][q], c["force"][q])
        if c["id_j"][q] >= 0:
            j = row[int(c["id_j"][q])]
            torque[j] += np.cross(c["branch_j"][q], -c["force"][q])
    assert np.abs(s["torque"]).max() > 0
    assert np.abs(torque - s["torque"]).max() <= 1e-10 * np.abs(s["torque"]).max()


def _data_items(xmf):
    root = ET.parse(xmf).getroot()
    assert root.tag == "Xdmf"
    return root


def test_xdmf_names_every_array_with_its_shape(bed_run):
    import h5py

    xmf = os.path.join(bed_run.directory, "run.xmf")
    root = _data_items(xmf)
    levels = root.findall("./Domain/Grid/Grid")
    assert len(levels) == 4  # one per snapshot (no meshes)
    with h5py.File(bed_run.h5_path, "r") as f:
        for item in root.iter("DataItem"):
            h5_file, path = item.text.strip().split(":", 1)
            assert h5_file == "run.h5"
            dims = tuple(int(d) for d in item.attrib["Dimensions"].split())
            assert path in f, path
            assert f[path].shape == dims, path
        for k, level in enumerate(levels):
            grids = {g.attrib["Name"]: g for g in level.findall("Grid")}
            contacts = bed_run.contacts(k).count
            assert set(grids) == ({"particles", "contacts"} if contacts > 0 else {"particles"})  # empty grids left out
            if contacts == 0:
                continue
            names = {a.attrib["Name"] for a in grids["particles"].findall("Attribute")}
            assert {"force", "torque", "velocity", "radius"} <= names
            contact_names = {a.attrib["Name"]: a.attrib["AttributeType"] for a in grids["contacts"].findall("Attribute")}
            assert contact_names == {"force": "Vector", "branch": "Vector", "branch_j": "Vector", "overlap": "Scalar",
                                     "id_i": "Scalar", "id_j": "Scalar", "wall": "Scalar"}
            geometry = grids["contacts"].find("Geometry/DataItem").text.strip().split(":", 1)[1]
            assert geometry.endswith("/contacts/point")
            topology = grids["contacts"].find("Topology")
            assert int(topology.attrib["NumberOfElements"]) == f[geometry].shape[0]


PARAVIEW_SCRIPT = r"""
import json, sys
from paraview.simple import XDMFReader, UpdatePipeline, servermanager
r = XDMFReader(FileNames=[sys.argv[1]])
r.UpdatePipelineInformation()
times = list(r.TimestepValues)
UpdatePipeline(time=times[-1], proxy=r)
d = servermanager.Fetch(r)
blocks = {}
for k in range(d.GetNumberOfBlocks()):
    b = d.GetBlock(k)
    name = d.GetMetaData(k).Get(d.NAME()).split("[")[0]
    pd = b.GetPointData()
    arrays = {pd.GetArrayName(i): pd.GetArray(i).GetNumberOfComponents() for i in range(pd.GetNumberOfArrays())}
    blocks[name] = {"points": b.GetNumberOfPoints(), "arrays": arrays}
print(json.dumps({"times": times, "blocks": blocks}))
"""


@pytest.mark.skipif(shutil.which("pvpython") is None, reason="ParaView (pvpython) is not installed")
def test_paraview_reads_particles_and_contacts(bed_run, tmp_path):
    script = tmp_path / "read.py"
    script.write_text(PARAVIEW_SCRIPT)
    xmf = os.path.join(bed_run.directory, "run.xmf")
    done = subprocess.run(["pvpython", "--force-offscreen-rendering", str(script), xmf], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["times"] == pytest.approx([0.0, 0.08, 0.1, 0.12])
    s, c = bed_run.snapshot(-1), bed_run.contacts(-1)
    blocks = result["blocks"]
    assert blocks["particles"]["points"] == len(s["id"])
    assert blocks["particles"]["arrays"]["force"] == 3 and blocks["particles"]["arrays"]["torque"] == 3
    assert blocks["contacts"]["points"] == c.count
    assert blocks["contacts"]["arrays"]["force"] == 3 and blocks["contacts"]["arrays"]["overlap"] == 1
