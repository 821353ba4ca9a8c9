"""critera.intervals.fpstate: one ``errstate`` for a whole solve, and the interval
functions still never warn (nor raise) when called alone, under any numpy state."""

from __future__ import annotations

import threading
import warnings

import numpy as np
import pytest

from critera.intervals import Interval, fpstate
from critera.intervals.arithmetic import add, div, mul
from critera.intervals.rounding import down, nudge_up, up


def _overflowing_calls():
    """Interval operations that overflow, divide by zero and meet 0·inf and nan."""
    big = Interval(np.array([1e308, -np.inf, 0.0]), np.array([1.7e308, np.inf, np.nan]))
    zero = Interval(np.array([0.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    mul(big, big)
    add(big, big)
    div(big, zero)
    down(np.array([np.inf, np.nan, -np.inf]))
    up(np.array([np.inf, 0.0]))
    nudge_up(np.array([np.inf, -np.inf, np.nan, 1e308]))


@pytest.mark.parametrize("state", ["raise", "warn", "ignore"])
def test_the_functions_never_warn_nor_raise_called_alone(state):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(all=state):
            _overflowing_calls()
            with fpstate.quiet_region():
                _overflowing_calls()
                with np.errstate(all=state):  # another errstate inside a region
                    _overflowing_calls()
                    assert fpstate.quiet() is not fpstate._NOTHING or state == "ignore"
            assert np.geterr() == {k: state for k in ("divide", "over", "under", "invalid")}


def test_quiet_enters_nothing_where_every_error_is_ignored_already():
    with np.errstate(all="warn"):
        assert isinstance(fpstate.quiet(), np.errstate)
        with fpstate.quiet_region():
            assert fpstate.quiet() is fpstate._NOTHING
            with fpstate.quiet_region():  # nested regions
                assert fpstate.quiet() is fpstate._NOTHING
            assert fpstate.quiet() is fpstate._NOTHING
            with np.errstate(divide="raise"):
                assert isinstance(fpstate.quiet(), np.errstate)
                with fpstate.quiet():
                    np.float64(1.0) / np.float64(0.0)  # silenced again
            assert fpstate.quiet() is fpstate._NOTHING
        assert isinstance(fpstate.quiet(), np.errstate)
        with np.errstate(all="ignore"):  # anyone's, the command line's say
            assert fpstate.quiet() is fpstate._NOTHING
            assert fpstate.quiet() is fpstate._NOTHING
        with np.errstate(all="ignore", under="warn"):
            assert isinstance(fpstate.quiet(), np.errstate)
    assert fpstate.quiet(xp=object()) is fpstate._NOTHING  # another namespace


def test_a_region_is_its_threads_own():
    """A region in one thread leaves another thread's numpy state alone."""
    inside, seen = threading.Event(), []

    def other():
        inside.wait(10)
        with np.errstate(all="warn"):
            seen.append(isinstance(fpstate.quiet(), np.errstate))

    t = threading.Thread(target=other)
    t.start()
    with fpstate.quiet_region():
        inside.set()
        t.join(10)
        assert fpstate.quiet() is fpstate._NOTHING
    assert seen == [True]


def test_quietly_runs_the_function_in_a_region():
    @fpstate.quietly
    def f(x):
        """doc"""
        assert fpstate.quiet() is fpstate._NOTHING
        return np.float64(x) / np.float64(0.0)

    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        assert f(1.0) == np.inf
        assert np.geterr()["divide"] == "raise"
    assert f.__doc__ == "doc"
