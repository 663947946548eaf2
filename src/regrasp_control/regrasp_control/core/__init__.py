"""The ROS-free control core of the regrasp (no rclpy here): one module per concept of the paper.

friction: eq. (7) with the Karnopp band, the no-slip normal force (9), the dissipative constraint
(8). energy: energy (10), goal energy with the offset lambda, impulse (18), law (14), toss-loss
compensation. clqr: LQR gains on (20)-(21) (continuous and discrete time), f* (26), region (27),
clipped law (28). messages: Measurement in, Command out, Phase, Transition, Outcome.
controller_params: the controller's model and settings from the config. phases: one controller
per phase of Section 4.3. state_machine: the combined controller that switches between them, with
its fault handling (the variants' switches: regrasp_common.variants). The 1-D hybrid plant the
controller is tried on is the world's, not the controller's: regrasp_sim.hybrid_plant, and one
regrasp on it regrasp_bringup.model_runner.
"""

from regrasp_common.variants import PRESETS, ControllerOptions, controller_options
from regrasp_control.core.clqr import (
    ClippedLqr,
    closed_loop_eigenvalues,
    closed_loop_matrix,
    discrete_lqr_gains,
    lqr_gains,
)
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.messages import Command, Measurement, Outcome, Phase
from regrasp_control.core.state_machine import RegraspController

__all__ = [
    "ClippedLqr",
    "closed_loop_eigenvalues",
    "closed_loop_matrix",
    "discrete_lqr_gains",
    "lqr_gains",
    "PRESETS",
    "Command",
    "ControllerOptions",
    "ControllerParams",
    "Measurement",
    "Outcome",
    "Phase",
    "RegraspController",
    "controller_options",
]
