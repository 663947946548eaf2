"""What the regrasp under way knows, as the combined controller reports it: its goal and tosses,
the arm's fitted delay, and the online estimates of nu/m and mu/m (core/online_estimation.py).

A layer of the combined controller (state_machine.RegraspController derives from it): the kernel
of core/kernel.py plus the run of core/phases.py, read only.
"""

from __future__ import annotations

import math

from regrasp_common.variants import ControllerOptions
from regrasp_control.core import tossing
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.kernel import PhaseKernel
from regrasp_control.core.messages import Measurement
from regrasp_control.core.online_estimation import UNKNOWN, Estimate
from regrasp_control.core.phases import Run


class RegraspReadout(PhaseKernel):
    """The kernel with the run of the regrasp started last (None before one)."""

    p: ControllerParams
    options: ControllerOptions
    _run: Run | None
    _last_m: Measurement | None

    @property
    def y_goal(self) -> float:
        return self._run.y_goal if self._run is not None else math.nan

    def final_y(self) -> float:
        return self._last_m.y if self._last_m is not None else math.nan

    @property
    def arm_delay(self) -> float:
        """How late the arm answers, s: the delay fitted on this run's toss once there is one
        (the arm measured beats its datasheet), before that its nominal figure
        (gripper.arm_delay: a downward regrasp slides without a toss to fit on)."""
        run = self._run
        if run is not None and run.arm is not None and run.arm.fitted:
            return run.arm.delay
        return self.p.arm_delay

    # ---- tosses (core/tossing.py) ----------------------------------------------------------------
    @property
    def max_tosses(self) -> int:
        """The tosses of a regrasp: recovery.max_tosses, one for a variant that does not re-toss."""
        return tossing.max_tosses(self)

    def tosses_left(self, run: Run) -> int:
        return tossing.tosses_left(self, run)

    @property
    def tosses(self) -> list[dict[str, int | float | str]]:
        """Each toss of this regrasp so far: start, release, apex, catch (camera y, seconds)."""
        run = self._run
        return [r.as_dict() for r in run.recovery.tosses] if run is not None else []

    @property
    def toss_efficiency(self) -> float:
        run = self._run
        return run.recovery.efficiency.value if run is not None else 1.0

    # ---- online estimates (core/online_estimation.py) --------------------------------------------
    def nu_m_trusted(self) -> float | None:
        """nu/m from the slide once its relative sigma is below recovery.trust_sigma, else None."""
        run = self._run
        if run is None or run.estimates.slide is None or not self.p.use_estimates:
            return None
        if not self.options.use_estimates:
            return None
        e = run.estimates.slide.estimate()
        if not e.known or e.relative_sigma() > self.p.trust_sigma or e.samples < 10:
            return None
        return e.value

    @property
    def nu_over_m(self) -> Estimate:
        """The nu/m estimate of this regrasp (UNKNOWN before any slide), 1/(kg)."""
        run = self._run
        return (
            run.estimates.slide.estimate() if run is not None and run.estimates.slide else UNKNOWN
        )

    @property
    def first_slide_nu_over_m(self) -> Estimate:
        run = self._run
        return run.estimates.first_slide if run is not None else UNKNOWN

    @property
    def mu_over_m(self) -> Estimate:
        run = self._run
        return run.estimates.slip.estimate() if run is not None and run.estimates.slip else UNKNOWN
