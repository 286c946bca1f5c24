"""The tyre in a study: the tandem elliptical cam on the pothole and block
roads by default, point contact on the others, a road's ``tyre`` key, the
cam's parameters in ``[vehicle]``, and the caveats that say which."""

import numpy as np
import pytest

from packfatigue.simulate.enveloping import TandemCam
from packfatigue.study import Study, StudyConfigError
from packfatigue.study.prepare import prepare
from packfatigue.study.stages import road_tyre
from packfatigue.study.verdict import caveats

BASE = """\
seed = 2
[modes]
f_max_hz = 60.0
[simulation]
fs_hz = 800.0
[[shakers]]
name = "iso"
profile = "iso12405-1-like"
duration_per_axis_h = 21.0
simulated_s = 1.0
"""

POTHOLE = """
[[roads]]
name = "pothole"
type = "pothole"
first_m = 2.0
spacing_m = 2.0
speed_kmh = 30.0
length_m = 12.5
proving_ground_km = 0.16
"""


def test_the_default_study_envelops_on_potholes_and_blocks_only():
    s = Study.default()
    cfg = s.config
    kinds = {r["type"]: road_tyre(cfg, r) for r in cfg["roads"]}
    assert kinds["pothole"] == TandemCam() and kinds["belgian_block"] == TandemCam()
    assert kinds["iso8608"] is None and kinds["washboard"] is None
    text = " ".join(caveats(s, prepare(s)))
    assert "tandem elliptical cam on pothole, cobblestone" in text
    assert "point contact on iso8608_class_d, washboard_in_phase, washboard_out_of_phase" in text


def _pothole_load(extra_road="", extra_vehicle=""):
    text = BASE + ("[vehicle]\n" + extra_vehicle if extra_vehicle else "") + POTHOLE + extra_road
    res = Study.from_text(text).run()
    return next(ld for ld in res.loads if ld.kind == "road")


def test_the_cam_softens_the_pothole_and_its_parameters_count():
    default = _pothole_load()
    cam = _pothole_load('tyre = "tandem-cam"\n')
    point = _pothole_load('tyre = "point"\n')
    np.testing.assert_array_equal(default.acceleration_m_per_s2, cam.acceleration_m_per_s2)
    # the tyre bridges the hole's edges: the body is shaken less than by a
    # point that drops to the bottom of every depression
    peak_cam = np.abs(cam.acceleration_m_per_s2).max(axis=1)
    peak_point = np.abs(point.acceleration_m_per_s2).max(axis=1)
    assert np.all(peak_cam < peak_point), (peak_cam, peak_point)
    assert cam.corners["peak_tyre_force_n"].max() < point.corners["peak_tyre_force_n"].max()
    # a longer cam (a bigger tyre) envelops more
    long_cam = _pothole_load(extra_vehicle="cam_length_ratio = 2.0\n")
    assert np.abs(long_cam.acceleration_m_per_s2).max() < np.abs(cam.acceleration_m_per_s2).max()


@pytest.mark.parametrize("extra, message", [
    (POTHOLE + 'tyre = "flat"\n', "must be one of 'point', 'tandem-cam'"),
    ("[vehicle]\ncam_order = 0.0\n" + POTHOLE, "cam_order.*must be > 0"),
    ("[vehicle]\ntyre_radius_m = -0.3\n" + POTHOLE, "tyre_radius_m.*must be > 0"),
])
def test_bad_tyre_keys(extra, message):
    with pytest.raises(StudyConfigError, match=message):
        Study.from_text(BASE + extra)
