"""Time stamps to and from seconds and nanoseconds (regrasp_common.stamps)."""

from __future__ import annotations

import pytest

from regrasp_common.stamps import stamp_from_nanoseconds, stamp_from_seconds, stamp_seconds


@pytest.mark.parametrize("t", [0.0, 1e-9, 0.5, 1.999999999, 12.3456789, 1.7e9 + 0.25])
def test_seconds_round_trip_to_the_nanosecond(t):
    s = stamp_from_seconds(t)
    assert 0 <= s.nanosec < 1_000_000_000
    assert stamp_seconds(s) == pytest.approx(t, abs=1e-9 + 1e-15 * t)


def test_a_time_just_below_a_whole_second_stays_in_that_second():
    s = stamp_from_seconds(2.9999999999)  # rounds to 1e9 ns: kept in the second, not 3 s + 1e9 ns
    assert (s.sec, s.nanosec) == (2, 999_999_999)


def test_nanoseconds_split_into_seconds_and_nanoseconds():
    s = stamp_from_nanoseconds(3_000_000_007)
    assert (s.sec, s.nanosec) == (3, 7)
