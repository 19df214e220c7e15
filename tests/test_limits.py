"""The input checks of sandbox/limits.py, by hand at the edges of each range."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandbox.limits import DT, check_bool, check_choice, check_int, check_real, is_int, is_real


def test_dt_is_the_papers_step_and_both_floors_read_it():
    from sandbox.algorithm import f_rnd
    from sandbox.params import LEGACY, ExplorerParams
    from sandbox.world import WorldParams

    assert DT == 0.02
    assert WorldParams().dt is DT and ExplorerParams().step_s == DT and LEGACY["step_s"] == DT
    assert f_rnd.__kwdefaults__["step_s"] == DT


def test_is_int_takes_python_and_numpy_integers_never_bools():
    assert is_int(0) and is_int(-3) and is_int(np.int64(7)) and is_int(np.uint8(1))
    assert not any(is_int(v) for v in (True, False, np.bool_(True), 1.0, "1", None))


def test_is_real_takes_finite_python_and_numpy_numbers_never_bools():
    assert is_real(0) and is_real(-2.5) and is_real(np.float32(0.1)) and is_real(np.int64(3))
    assert not any(is_real(v) for v in (True, np.bool_(False), math.nan, math.inf, -np.inf,
                                        np.float64("nan"), "1", None))


@pytest.mark.parametrize("value", [1, 5, 10, np.int64(10)])
def test_check_int_takes_the_ends_and_returns_a_plain_int(value):
    out = check_int("k", value, 1, 10)
    assert out == value and type(out) is int


@pytest.mark.parametrize("value, shown", [
    (0, "0"), (11, "11"), (True, "True"), (5.0, "5.0"), (np.float64(2.5), "2.5"), ("3", "'3'"),
    (math.nan, "nan"), (None, "None"),
])
def test_check_int_names_the_parameter_and_the_range(value, shown):
    with pytest.raises(ValueError, match=rf"^k must be an integer in \[1, 10\], got {shown}$"):
        check_int("k", value, 1, 10)


def test_check_int_without_an_upper_bound_and_with_thousands():
    assert check_int("n", 10**12, 0) == 10**12
    with pytest.raises(ValueError, match="^n must be an integer >= 0, got -1$"):
        check_int("n", -1, 0)
    with pytest.raises(ValueError, match=r"^seeds must be an integer in \[1, 1,000\], got 1001$"):
        check_int("seeds", 1001, 1, 1000)


def test_check_real_closed_and_open_ends():
    assert check_real("w", 0, 0.0, 1.0) == 0.0 and type(check_real("w", 0, 0.0, 1.0)) is float
    assert check_real("w", 1.0, 0.0, 1.0) == 1.0
    assert check_real("w", np.float32(0.5), 0.0, 1.0) == 0.5
    assert check_real("a", 1.0, 0.0, 1.0, open_low=True) == 1.0
    assert check_real("a", 1e-12, 0.0, 1.0, open_low=True) == 1e-12
    with pytest.raises(ValueError, match=r"^a must be in \(0, 1\], got 0.0$"):
        check_real("a", 0.0, 0.0, 1.0, open_low=True)
    with pytest.raises(ValueError, match=r"^b must be in \[0, 1\), got 1.0$"):
        check_real("b", 1.0, 0.0, 1.0, open_high=True)
    with pytest.raises(ValueError, match=r"^w must be in \[0, 1\], got 1.0000001$"):
        check_real("w", 1.0000001, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"^w must be in \[0, 1\], got -0.1$"):
        check_real("w", -0.1, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"^k must be in \(0, 1,000\], got 1000.5$"):
        check_real("k", 1000.5, 0, 1000.0, open_low=True)


@pytest.mark.parametrize("value, shown", [
    (math.nan, "nan"), (math.inf, "inf"), (-math.inf, "-inf"), (True, "True"), ("1", "'1'"),
    (None, "None"), (np.float64(math.nan), "nan"),
])
def test_check_real_refuses_nan_inf_bools_and_text(value, shown):
    with pytest.raises(ValueError, match=rf"^r must be in \[0, 1\], got {shown}$"):
        check_real("r", value, 0.0, 1.0)


def test_check_real_without_an_upper_bound_is_still_finite():
    assert check_real("t", 1e300, 0.0) == 1e300
    assert check_real("t", 5, 0.0, math.inf) == 5.0  # inf as the high end: no upper bound
    with pytest.raises(ValueError, match="^t must be a finite number >= 0, got inf$"):
        check_real("t", math.inf, 0.0)
    with pytest.raises(ValueError, match="^t must be a finite number > 0, got 0$"):
        check_real("t", 0, 0.0, math.inf, open_low=True)
    with pytest.raises(ValueError, match="^t must be a finite number >= 0, got -1e-09$"):
        check_real("t", -1e-9, 0.0)


def test_check_choice_and_check_bool():
    assert check_choice("mode", "b", ("a", "b")) == "b"
    assert check_choice("task", None, (None, "x")) is None
    with pytest.raises(ValueError, match="^mode must be one of a, b, got 'c'$"):
        check_choice("mode", "c", ("a", "b"))
    with pytest.raises(ValueError, match="^task must be one of None, x, got 3$"):
        check_choice("task", 3, (None, "x"))
    assert check_bool("flag", True) is True and check_bool("flag", np.bool_(False)) is False
    for value, shown in ((1, "1"), (0, "0"), ("yes", "'yes'"), (None, "None"),
                         (np.array([True]), r"array\(\[ True\]\)")):
        with pytest.raises(ValueError, match=f"^flag must be True or False, got {shown}$"):
            check_bool("flag", value)
