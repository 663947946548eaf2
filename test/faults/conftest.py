"""The fault tests' graph: one FaultRig per test module (`rig`), and `fresh`, the rig whole and
idle before and after each test. A module picks the executor with RIG_EXECUTOR (default events)."""

from __future__ import annotations

import pytest
from regrasp_testing.faults import FaultRig


@pytest.fixture(scope="module")
def rig(request):
    r = FaultRig(executor=getattr(request.module, "RIG_EXECUTOR", "events"))
    try:
        yield r
    finally:
        r.s.close()


@pytest.fixture
def fresh(rig):
    """The rig with a whole graph and an idle supervisor (a killed node rebuilt); whatever a test
    broke is mended after it."""
    rig.settle_idle()
    yield rig
    rig.settle_idle()
