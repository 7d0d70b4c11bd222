"""VTK output of the ballast for ParaView: particles (LIGGGHTS' own writer) and the contact network (ours)."""

import h5py
import numpy as np
import pytest

from cosim.models.dem.micro import write_contacts_vtk
from cosim.run import run
from cosim.scene.load import load_scene
from helpers import SOFT_SMOKE, liggghts_available


def _read_polydata(path):
    """Minimal legacy-VTK reader for the files we write: points, lines, named cell arrays."""
    tok = open(path).read().split()
    out, k = {}, tok.index("POINTS")
    n = int(tok[k + 1])
    out["points"] = np.array(tok[k + 3:k + 3 + 3 * n], float).reshape(n, 3)
    k = tok.index("LINES")
    m = int(tok[k + 1])
    out["lines"] = np.array(tok[k + 3:k + 3 + 3 * m], int).reshape(m, 3)
    for name in ("force_normal_N", "force_tangential_N"):
        k = tok.index(name)
        out[name] = np.array(tok[k + 5:k + 5 + m], float)
    return out


def test_contacts_vtk_roundtrip(tmp_path):
    # three particles, two contacts and one periodic-image pair (left out); IDs are 1-based rows of x
    x = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    pairs = np.array([[1, 2, 0, 0, 0, -3.0, 0.4, 0, 0],
                      [2, 3, 0, 0, 4.0, 0, 0, 0, 0.3],
                      [1, 3, 1, 1.0, 0, 0, 0, 0, 0]])
    n = write_contacts_vtk(tmp_path / "c.vtk", x, pairs)
    d = _read_polydata(tmp_path / "c.vtk")
    assert n == 2
    np.testing.assert_array_equal(d["lines"], [[2, 0, 1], [2, 1, 2]])
    np.testing.assert_allclose(d["points"], x)
    np.testing.assert_allclose(d["force_normal_N"], [3.0, 4.0])
    np.testing.assert_allclose(d["force_tangential_N"], [0.4, 0.3])


@pytest.mark.liggghts
@pytest.mark.skipif(not liggghts_available(), reason="LIGGGHTS missing: apt-get install -y liggghts")
def test_smoke_scene_writes_particle_and_contact_vtk(tmp_path):
    # dem.vtk: at each micro step a particle file (LIGGGHTS write_dump custom/vtk) and a contact-network file;
    # the contact file has one line per non-periodic pair contact, its points are the particles, and the
    # network carries the bed's weight (positive normal forces)
    out = tmp_path / "v.h5"
    run(load_scene("configs/smoke.yaml", ["duration_s=0.003", "dem.micro_every_steps=15", "dem.vtk=true",
                                          *SOFT_SMOKE]), out,
        progress=False)
    vtk = sorted((tmp_path / "v.h5.dem" / "vtk").glob("*.vtk"))
    particles = [p for p in vtk if p.name.startswith("ballast_") and "boundingBox" not in p.name]
    contacts = [p for p in vtk if p.name.startswith("contacts_")]
    assert len(particles) == len(contacts) == 2
    d = _read_polydata(contacts[-1])
    with h5py.File(out) as f:
        n_contacts = int(f["micro/n_contacts"][-1])
    assert 0.9 * n_contacts <= len(d["lines"]) <= n_contacts  # periodic pairs are few and left out
    assert d["points"].shape[0] > 1000 and d["force_normal_N"].mean() > 0
    assert "POINTS" in particles[-1].read_text(errors="replace")[:2000]
