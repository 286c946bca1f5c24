"""Nastran bulk-data reader and writer.

Fixtures in tests/data/ are written by hand. Golden values come from closed
forms or from the same model built with the Python API, never from the
reader's own output.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.structure import Material, Model, NastranWarning, Section, read_bdf, write_bdf

DATA = Path(__file__).resolve().parents[1] / "data"
BETA1 = 1.875104


def api_cantilever(lumped=False) -> Model:
    """The cantilever of cantilever_free.bdf / cantilever_small.bdf, by the API."""
    m = Model(lumped_mass=lumped)
    for i in range(11):
        m.add_node(100 + i, 0.1 * i, 0.0, 0.0)
    sec = Section(1e-4, 1e-9, 1e-9, 2e-9)
    mat = Material(2.1e11, 7850.0, nu=0.3)
    for i in range(10):
        m.add_beam(1000 + i, 100 + i, 101 + i, section=sec, material=mat, orientation=(0, 0, 1))
    m.fix(100)
    return m


def test_nastran_reals():
    from packfatigue.structure.bulk import nastran_real as _real

    assert _real("1.-3") == 1e-3
    assert _real("7.85-9") == 7.85e-9
    assert _real("2.1+5") == 2.1e5
    assert _real("-.5+2") == -50.0
    assert _real("1.5D3") == 1500.0
    assert _real("3.E-2") == 0.03
    assert _real("abc") is None


@pytest.mark.parametrize("name", ["cantilever_free.bdf", "cantilever_small.bdf"])
def test_cantilever_matches_api_and_closed_form(name):
    m = read_bdf(DATA / name)
    assert not m.lumped_mass  # PARAM,COUPMASS,1
    f = pf.modes(m, n_modes=4).frequencies_hz
    ref = pf.modes(api_cantilever(), n_modes=4).frequencies_hz
    np.testing.assert_allclose(f, ref, rtol=1e-12)
    ei, rho_a, length = 2.1e11 * 1e-9, 7850.0 * 1e-4, 1.0
    f1 = BETA1**2 / (2 * math.pi * length**2) * math.sqrt(ei / rho_a)
    assert abs(f[0] / f1 - 1) < 0.005
    assert abs(f[1] / f1 - 1) < 0.005  # the same bending mode in the other plane
    np.testing.assert_array_equal(m.node_ids, np.arange(100, 111))
    np.testing.assert_array_equal(m.elements["id"].to_numpy(), np.arange(1000, 1010))
    assert m.total_mass() == pytest.approx(0.785)


def test_free_and_small_field_agree():
    a, b = read_bdf(DATA / "cantilever_free.bdf"), read_bdf(DATA / "cantilever_small.bdf")
    np.testing.assert_array_equal(a.coordinates(), b.coordinates())
    assert a._beams == b._beams


def test_lumped_mass_unless_coupmass(tmp_path):
    text = (DATA / "cantilever_free.bdf").read_text().replace("PARAM,COUPMASS,1\n", "")
    p = tmp_path / "lumped.bdf"
    p.write_text(text)
    assert read_bdf(p).lumped_mass  # Nastran's default
    assert not read_bdf(p, lumped_mass=False).lumped_mass
    f = pf.modes(read_bdf(p), n_modes=1).frequencies_hz
    g = pf.modes(api_cantilever(lumped=True), n_modes=1).frequencies_hz
    np.testing.assert_allclose(f, g, rtol=1e-12)


def _read_all():
    with pytest.warns(NastranWarning) as rec:
        m = read_bdf(DATA / "all_cards.bdf", skip_solids=True)
    return m, rec


def test_every_card_type():
    m, rec = _read_all()
    assert len(rec) == 1
    msg = str(rec[0].message)
    for part in ("CQUAD4 x2", "EIGRL x1", "PARAM,GRDPNT x1"):
        assert part in msg
    assert issubclass(NastranWarning, UserWarning)
    # GRID (large field, free, small, CP = 0 written out), and the two points
    # of the separated CBUSH 303 (below)
    np.testing.assert_array_equal(m.node_ids, [1, 2, 3, 4, 5, 6, 7, 8])
    np.testing.assert_allclose(m.coordinates([1, 3, 6]), [[0, 0, 0], [1, 1, 0], [1, 1, 0.5]])
    # PBAR with K1, K2 on its third line; MAT1 with G given
    b = m._beams[101]
    assert b.section == Section(2e-4, 4e-9, 3e-9, 5e-9, 0.85 * 2e-4, 0.75 * 2e-4, 0.5)
    assert b.material == Material(2.1e11, 7850.0, g=8.1e10)
    # CBAR with G0: v = x(G0) - x(GA)
    np.testing.assert_allclose(m._beams[102].orientation, (-1.0, 1.0, 0.0))
    # PBEAM with an end-B station equal to end A and K1 = K2 = 0 (rigid in shear)
    c = m._beams[104]
    assert c.section == Section(1.5e-4, 2.5e-9, 2e-9, 3e-9)
    assert c.material == Material(7e10, 2700.0, nu=0.33)
    # CONM2: offset and inertia with Nastran's signs (-I21, -I31, -I32 off the diagonal)
    (node, mass, j, off), = m._masses
    assert (node, mass, off) == (3, 12.5, (0.0, 0.0, 0.1))
    np.testing.assert_allclose(np.reshape(j, (3, 3)),
                               [[0.2, -0.01, -0.02], [-0.01, 0.3, -0.03], [-0.02, -0.03, 0.4]])
    # PBUSH / CBUSH, to ground and node to node (from the INCLUDE)
    assert m._springs[302] == (1, None, (1e6, 2e6, 3e6, 4e3, 5e3, 6e3))
    # GA = 2 and GB = 5 are 1.5 m apart: the spring sits half way, on rigid
    # arms from each grid (Nastran's CBUSH with S = 0.5)
    assert m._springs[303][:2] == (7, 8)
    np.testing.assert_allclose(m.coordinates([7, 8]), [[0.5, 0.5, 0.25]] * 2)
    arms = {(r.independent, tuple(r.dependents), r.dofs) for r in m._rigids.values()}
    assert {(2, (7,), (1,) * 6), (5, (8,), (1,) * 6)} <= arms
    # RBE2 (trailing comma), SPC1 with THRU, GRID PS
    r = m._rigids[401]
    assert (r.independent, r.dependents, r.dofs) == (4, [5, 6], (1,) * 6)
    assert sorted(m._spcs) == [(2, (1, 1, 1, 0, 0, 0)), (3, (0, 0, 0, 0, 0, 1)), (3, (1, 1, 1, 0, 0, 0))]
    # the beams' length: 4 x 1 m; mass: beams + nsm + CONM2
    beams = 2 * (7850 * 2e-4 + 0.5) + 2 * 2700 * 1.5e-4
    assert m.total_mass() == pytest.approx(beams + 12.5)


def test_pbeam_default_shear_factor_is_one(tmp_path):
    p = tmp_path / "pbeam.bdf"
    p.write_text("BEGIN BULK\nMAT1,1,2.+11,,.3,7800.\nPBEAM,2,1,1.-4,1.-9,2.-9,,3.-9\n"
                 "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nCBEAM,5,2,1,2,0.,1.,0.\nENDDATA\n")
    s = read_bdf(p)._beams[5].section
    assert (s.shear_area_y, s.shear_area_z) == (1e-4, 1e-4)
    assert (s.iz, s.iy) == (1e-9, 2e-9)  # I1 bends in the x-y plane


def test_units_mm_tonne(tmp_path):
    """The cantilever in mm, tonne, s, N, MPa gives the same frequencies."""
    text = (
        "BEGIN BULK\nPARAM,COUPMASS,1\nMAT1,7,2.1+5,,0.3,7.85-9\nPBAR,3,7,100.,1000.,1000.,2000.\n"
        + "".join(f"GRID,{100 + i},,{100.0 * i},0.,0.\n" for i in range(11))
        + "".join(f"CBAR,{1000 + i},3,{100 + i},{101 + i},0.,0.,1.\n" for i in range(10))
        + "SPC1,1,123456,100\nENDDATA\n"
    )
    p = tmp_path / "mm.bdf"
    p.write_text(text)
    f = pf.modes(read_bdf(p, units="mm-t-s"), n_modes=3).frequencies_hz
    ref = pf.modes(api_cantilever(), n_modes=3).frequencies_hz
    np.testing.assert_allclose(f, ref, rtol=1e-9)
    g = pf.modes(read_bdf(p, units=(1e-3, 1e3, 1.0)), n_modes=3).frequencies_hz
    np.testing.assert_allclose(g, ref, rtol=1e-9)
    with pytest.raises(ValueError, match="units="):
        read_bdf(p, units="imperial")


def test_wtmass_scales_masses(tmp_path):
    text = (DATA / "cantilever_free.bdf").read_text().replace("BEGIN BULK\n", "BEGIN BULK\nPARAM,WTMASS,4.\n")
    p = tmp_path / "wt.bdf"
    p.write_text(text)
    f = pf.modes(read_bdf(p), n_modes=1).frequencies_hz[0]
    ref = pf.modes(api_cantilever(), n_modes=1).frequencies_hz[0]
    assert f == pytest.approx(ref / 2, rel=1e-12)  # four times the mass: half the frequency


def test_roundtrip(tmp_path):
    m, _ = _read_all()
    p = write_bdf(m, tmp_path / "out.bdf")
    back = read_bdf(p)
    np.testing.assert_array_equal(back.node_ids, m.node_ids)
    np.testing.assert_allclose(back.coordinates(), m.coordinates(), rtol=1e-10)
    assert back.elements.equals(m.elements)
    assert back.lumped_mass == m.lumped_mass
    for eid, b in m._beams.items():
        c = back._beams[eid]
        assert (c.a, c.b) == (b.a, b.b)
        np.testing.assert_allclose(c.orientation, b.orientation, rtol=1e-10)
        for f in ("area", "iy", "iz", "j", "nsm"):
            assert getattr(c.section, f) == pytest.approx(getattr(b.section, f), rel=1e-10)
        assert c.material.shear_modulus == pytest.approx(b.material.shear_modulus, rel=1e-10)
    assert back._springs.keys() == m._springs.keys()
    assert [(r.independent, r.dependents, r.dofs) for r in back._rigids.values()] == [
        (r.independent, r.dependents, r.dofs) for r in m._rigids.values()]
    assert sorted(back._spcs) == sorted(m._spcs)
    np.testing.assert_allclose(back.masses.to_numpy(), m.masses.to_numpy(), rtol=1e-10)
    np.testing.assert_allclose(pf.modes(back).frequencies_hz, pf.modes(m).frequencies_hz, rtol=1e-8)


def test_roundtrip_example_battery(tmp_path):
    m = pf.structure.example_battery()
    back = read_bdf(write_bdf(m, tmp_path / "battery.bdf"))
    assert back.total_mass() == pytest.approx(m.total_mass(), rel=1e-9)
    np.testing.assert_allclose(back.rigid_body_mass(), m.rigid_body_mass(), rtol=1e-8, atol=1e-9)
    f = pf.modes(back, n_modes=12).frequencies_hz[6:]
    g = pf.modes(m, n_modes=12).frequencies_hz[6:]
    np.testing.assert_allclose(f, g, rtol=1e-7)


# --- errors -------------------------------------------------------------------


def _write(tmp_path, body: str, name="bad.bdf") -> Path:
    p = tmp_path / name
    p.write_text("BEGIN BULK\n" + body + "ENDDATA\n")
    return p


@pytest.mark.parametrize(
    "body, match",
    [
        ("GRID,1,,0.,0.,0.\nGRID,2,,1.,x,0.\n", r"GRID 2 \(.*bad\.bdf, line 3\): field 4 \(X2\) must be a number"),
        ("GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n", r"GRID 1 \(.*line 3\): duplicate node ID 1"),
        ("GRID,1,5,0.,0.,0.\n", r"GRID 1 .*line 2.*refers to a coordinate system or grid that is not"),
        ("GRID,1,,0.,0.,0.,2\n", r"CD = 2: coordinate system 2 is not in the file"),
        ("MAT1,1,2.+11,,,7800.\n", r"MAT1 1 .*give G or NU"),
        ("GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nCBAR,9,4,1,2,0.,0.,1.\n", r"CBAR 9 .*line 4.*property 4"),
        ("MAT1,1,2.+11,,.3,7800.\nPBAR,4,1,1.-4,1.-9,1.-9,1.-9\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\n"
         "CBAR,9,4,1,2\n", r"CBAR 9 .*orientation"),
        ("MAT1,1,2.+11,,.3,7800.\nPBAR,4,1,1.-4,1.-9,1.-9,1.-9\nGRID,1,,0.,0.,0.\nGRID,2,,1.,1.,0.\n"
         "CBAR,9,4,1,2,0.,0.,1.\n,4\n", r"CBAR 9 .*pin flags 4 release some of components 456 of an element not aligned"),
        ("MAT1,1,2.+11,,.3,7800.\nPBAR,4,1,-1.-4,1.-9,1.-9,1.-9\nGRID,1,,0.,0.,0.\n",
         r"PBAR 4 .*line 3.*area must be > 0"),
        ("MAT1,1,2.+11,,.3,7800.\nPBAR,4,1,1.-4,1.-9,1.-9,1.-9,,,+C\n+C,,,,,,,,,+D\n+D,,,1.-10\n",
         r"PBAR 4 .*I12"),
        ("GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nRBE2,5,1,123456,1\n", r"RBE2 5 .*line 4.*both its independent"),
        ("GRID,1,,0.,0.,0.\nSPC1,1,1237,1\n", r"SPC1 1 .*C\) must be DOF components"),
        ("GRID,1,,0.,0.,0.\nSPC,1,1,3,0.01\n", r"SPC 1 .*enforced displacements"),
        ("GRID,1,,0.,0.,0.\nCONM2,7,1,3,1.\n", r"CONM2 7 .*coordinate system 3 is not in the file"),
        ("GRID,1,,0.,0.,0.\nPBUSH,3,K,1.,1.\nCBUSH,4,3,1,,,,,5\n", r"CBUSH 4 .*coordinate system 5 is not in the file"),
        ("GRID,1,,0.,0.,0.\nPBUSH,3,B,1.\n", r"PBUSH 3 .*no K line"),
        ("+A,1.,2.\n", r"line 2: a continuation line with no card"),
    ],
)
def test_malformed_card_names_card_file_and_line(tmp_path, body, match):
    p = _write(tmp_path, body)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NastranWarning)
        with pytest.raises(ValueError, match=match):
            read_bdf(p)


def test_file_level_errors(tmp_path):
    with pytest.raises(ValueError, match="cannot read the bulk-data file"):
        read_bdf(tmp_path / "missing.bdf")
    p = tmp_path / "nobulk.bdf"
    p.write_text("SOL 103\nCEND\nGRID,1,,0.,0.,0.\n")
    with pytest.raises(ValueError, match="no BEGIN BULK"):
        read_bdf(p)
    p = tmp_path / "loop.bdf"
    p.write_text("BEGIN BULK\nINCLUDE 'loop.bdf'\nENDDATA\n")
    with pytest.raises(ValueError, match="includes itself"):
        read_bdf(p)
    p = tmp_path / "sets.bdf"
    p.write_text("BEGIN BULK\nGRID,1,,0.,0.,0.\nSPC1,1,1,1\nSPC1,2,2,1\nENDDATA\n")
    with pytest.raises(ValueError, match=r"SPC sets \[1, 2\]; choose one with spc_set="):
        read_bdf(p)
    assert read_bdf(p, spc_set=2)._spcs == [(1, (0, 1, 0, 0, 0, 0))]


def test_bulk_only_file_without_begin_bulk(tmp_path):
    p = tmp_path / "bulk_only.bdf"
    p.write_text("GRID,1,,0.,0.,0.\nGRID,2,,0.,0.,1.\n")
    assert read_bdf(p).n_nodes == 2
