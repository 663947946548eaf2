"""Shared settings of the property-based tests: derandomized (the same examples on every run and
every machine, so CI is repeatable), no example database, no deadline (a loaded 2-core machine
must not turn slowness into a failure), and few enough examples that the whole directory runs
within a minute."""

from __future__ import annotations

import math
import os

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, "config", "sim_paper.yaml")

PROPS = settings(
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

# Every float a wire can carry: NaN, infinities, huge and tiny values, negative zero.
any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
# Stamps: seconds as int32, nanoseconds as uint32 (both as builtin_interfaces/Time allows).
sec = st.integers(min_value=-(2**31), max_value=2**31 - 1)
nanosec = st.integers(min_value=0, max_value=2**32 - 1)


def finite(*values) -> bool:
    return all(math.isfinite(v) for v in values)


class Capture:
    """A stand-in publisher that keeps what it was given."""

    def __init__(self):
        self.msgs = []

    def publish(self, msg) -> None:
        self.msgs.append(msg)

    def get_subscription_count(self) -> int:
        return 0
