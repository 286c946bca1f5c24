"""The unit of a profile CSV: g^2/Hz unless a '# unit:' line says otherwise;
(m/s^2)^2/Hz in its usual spellings; any other unit refused with the file and
line (standards.load, PsdProfile.from_csv)."""

from __future__ import annotations

import pytest

from packfatigue import standards
from packfatigue.units import G


def _profile(tmp_path, head):
    p = tmp_path / "p.csv"
    p.write_text(head + "freq_hz,psd\n10,0.04\n100,0.04\n")
    return p


def test_without_a_unit_line_the_psd_is_in_g2_per_hz(tmp_path):
    p = standards.load(_profile(tmp_path, "# name: flat\n"))
    assert p.unit == "g^2/Hz"
    assert p.rms() == pytest.approx((0.04 * 90) ** 0.5, rel=1e-12)  # flat: sqrt(psd * band) [g]


@pytest.mark.parametrize("text", ["(m/s^2)^2/Hz", "m^2/s^4/Hz", "(m/s2)^2/Hz", "m2/s4/Hz",
                                  "(m/s²)²/Hz", "m^2/s^3"])
def test_si_psd_units_in_their_spellings(tmp_path, text):
    p = standards.load(_profile(tmp_path, f"# unit: {text}\n"))
    assert p.unit == "(m/s^2)^2/Hz"
    assert p.to_unit("g^2/Hz").psd[0] == pytest.approx(0.04 / G**2, rel=1e-12)


@pytest.mark.parametrize("text", ["g^2/Hz", "G^2/Hz", "g2/Hz", "g²/Hz", " g^2 / Hz "])
def test_g_psd_units_in_their_spellings(tmp_path, text):
    assert standards.load(_profile(tmp_path, f"# unit: {text}\n")).unit == "g^2/Hz"


@pytest.mark.parametrize("text", ["mm^2/s^4/Hz", "g^2", "grms", "dB"])
def test_an_unknown_unit_is_refused_with_the_file_and_line(tmp_path, text):
    path = _profile(tmp_path, f"# name: x\n# unit: {text}\n")
    with pytest.raises(ValueError) as e:
        standards.load(path)
    msg = str(e.value)
    assert f"{path}:2: unknown PSD unit {text!r}" in msg
    assert "g^2/Hz" in msg and "(m/s^2)^2/Hz" in msg


def test_a_units_line_is_not_taken_for_g2_per_hz_silently(tmp_path):
    path = _profile(tmp_path, "# units: (m/s^2)^2/Hz\n")
    with pytest.raises(ValueError, match=r":1: '# units:' is not read; write the line "
                                         r"'# unit: \(m/s\^2\)\^2/Hz'"):
        standards.load(path)


def test_the_unit_argument_overrides_and_is_checked(tmp_path):
    path = _profile(tmp_path, "# unit: g^2/Hz\n")
    assert standards.load(path, unit="m2/s4/Hz").unit == "(m/s^2)^2/Hz"
    with pytest.raises(ValueError, match="unknown PSD unit 'furlongs'"):
        standards.load(path, unit="furlongs")
