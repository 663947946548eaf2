"""The inputs a control step refuses (core/input_faults.py), the one check the state machine and
the supervisor both use."""

from __future__ import annotations

import math

import pytest

from regrasp_control.core.input_faults import (
    CLOCK_SKEW_S,
    FUTURE,
    PAIRING_SLACK_S,
    gripper_input_fault,
    object_input_fault,
)


@pytest.mark.parametrize(
    "t, h, v, last, needle",
    [
        (1.0, 0.2, 0.0, 0.5, ""),
        (math.nan, 0.2, 0.0, 0.5, "non-finite gripper input"),
        (1.0, math.inf, 0.0, 0.5, "non-finite gripper input"),
        (1.0, 0.2, math.nan, 0.5, "non-finite gripper input"),
        (0.4, 0.2, 0.0, 0.5, "time went backwards"),
    ],
)
def test_gripper_input(t, h, v, last, needle):
    why = gripper_input_fault(t, h, v, last)
    assert (needle in why) if needle else why == ""


def test_object_input_in_order_of_the_checks():
    ok = dict(valid=True, y=0.1, y_dot=0.0, stamp=1.0, last_stamp=0.9, now=1.0)
    assert object_input_fault(**ok) == ""
    assert object_input_fault(**{**ok, "valid": False, "y": math.nan}) == ""  # lost: not a fault
    assert "non-finite" in object_input_fault(**{**ok, "y_dot": math.nan})
    assert "non-finite" in object_input_fault(**{**ok, "stamp": math.inf})
    assert "out of order" in object_input_fault(**{**ok, "last_stamp": 1.1})
    late = {**ok, "stamp": 1.0 + 2 * PAIRING_SLACK_S}
    assert object_input_fault(**late).startswith(FUTURE)
    assert object_input_fault(**{**ok, "stamp": 1.0 + 0.5 * PAIRING_SLACK_S}) == ""


def test_against_the_nodes_clock_the_skew_is_allowed_and_named():
    ahead = dict(valid=True, y=0.1, y_dot=0.0, stamp=1.005, last_stamp=0.9, now=1.0)
    assert object_input_fault(**ahead, slack=CLOCK_SKEW_S) == ""
    why = object_input_fault(
        **{**ahead, "stamp": 1.0 + 2 * CLOCK_SKEW_S}, slack=CLOCK_SKEW_S, now_is="the clock"
    )
    assert why.startswith(FUTURE) and "ahead of the clock" in why
