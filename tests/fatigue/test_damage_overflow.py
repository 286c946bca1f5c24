"""A pseudo-damage that does not fit a float64 is an error that says so and
what to change, never a NaN or inf result (issue 15: beta = 400 gave NaN
everywhere, values of 1e200 printed nan)."""

from __future__ import annotations

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.fatigue.rainflow import DamageOverflowError, check_damage


def test_beta_400_is_an_overflow_error_naming_what_to_change():
    x = np.array([0.0, 10.0, 0.0])  # two half cycles of range 10: 10**400 > 1.8e308
    with pytest.raises(DamageOverflowError) as e:
        pf.pseudo_damage(x, beta=400)
    msg = str(e.value)
    assert "overflows" in msg and "1e+400" in msg and "smaller beta" in msg
    assert isinstance(e.value, ValueError) and e.value.channel is None


def test_huge_values_overflow_at_beta_5_and_name_the_channel():
    x = np.vstack([np.sin(np.arange(100.0)), 1e200 * np.sin(np.arange(100.0))])
    with pytest.raises(DamageOverflowError, match="of channel 1 overflows") as e:
        pf.pseudo_damage(x, beta=5)
    assert e.value.channel == 1 and e.value.max_s == pytest.approx(2e200, rel=0.01)


def test_an_overflow_by_the_repeats_alone_is_refused():
    x = np.array([0.0, 1e61, 0.0])  # (1e61)**5 = 1e305 fits, 1e6 times it does not
    assert np.isfinite(pf.pseudo_damage(x, beta=5))
    with pytest.raises(DamageOverflowError, match="repeated 1000000 times"):
        pf.pseudo_damage(x, beta=5, repeats=1_000_000)


def test_amplitude_that_fits_where_the_range_does_not_is_computed():
    # S = range / 2 = 1: d = 2 half cycles * 1**1100 = 1, though 2**1100 overflows
    # and 2**-1100 underflows; the product of the two would be NaN or 0
    assert pf.pseudo_damage([0.0, 2.0, 0.0], beta=1100, measure="amplitude") == 1.0
    two = np.array([[0.0, 2.0, 0.0], [0.0, 4.0, 0.0]])
    assert pf.pseudo_damage(two[:1], beta=1100, measure="amplitude").tolist() == [1.0]
    with pytest.raises(DamageOverflowError, match="channel 1"):  # 2**1100 again
        pf.pseudo_damage(two, beta=1100, measure="amplitude")


def test_check_damage_underflow_only_when_asked():
    assert check_damage(0.0, 1e-5, 100.0) == 0.0  # the function's result: 0 is allowed
    with pytest.raises(DamageOverflowError, match="underflows to 0") as e:
        check_damage(0.0, 1e-5, 100.0, underflow=True)
    assert not e.value.overflow
    assert check_damage(0.0, 0.0, 100.0, underflow=True) == 0.0  # a constant load: 0 is right
