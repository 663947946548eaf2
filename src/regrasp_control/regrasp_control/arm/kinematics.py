"""Kinematics of the gripper's contact frame, from the same URDF the simulator loads (pinocchio).

Only the arm joints move in this model: every other joint of the URDF (the jaws, a bar slider) is
locked at its neutral position, since the contact frame `gripper_contact` hangs off the gripper's
palm and not off a jaw. Jacobians are in LOCAL_WORLD_ALIGNED: the velocity of the frame's origin and
its angular velocity, both in world axes, which is what "vertical" and "horizontal" refer to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Self, Sequence

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    import numpy.typing as npt

# The URDF frame whose z is the paper's y_w (docs/architecture.md, Conventions).
GRIPPER_FRAME = "gripper_contact"
# Index of the world z (vertical) row in a 6-row LOCAL_WORLD_ALIGNED Jacobian.
VERTICAL_ROW = 2


def pitch_of(rotation: np.ndarray) -> float:
    """The gripper's pitch: angle of its x axis about the world y axis (REP 103: the arm's plane is
    x-z).

    atan2 keeps the full circle (the paper holds the gripper at 90 degrees, where roll-pitch-yaw
    angles are singular); for a rotation Ry(theta) it returns theta exactly.
    """
    x_axis = rotation[:, 0]
    return math.atan2(-float(x_axis[2]), float(x_axis[0]))


@dataclass(frozen=True)
class GripperKinematicState:
    """Where the contact frame is and how it moves, in the world frame."""

    position: np.ndarray  # (3,) m
    rotation: np.ndarray  # (3, 3)
    twist: np.ndarray  # (6,) linear m/s then angular rad/s, world axes

    @property
    def height(self) -> float:
        return float(self.position[2])

    @property
    def vertical_velocity(self) -> float:
        return float(self.twist[VERTICAL_ROW])

    @property
    def pitch(self) -> float:
        return pitch_of(self.rotation)


class ArmKinematics:
    """Forward kinematics and Jacobian of `frame` over the arm joints `arm_joints` (in that
    order)."""

    def __init__(self, urdf_xml: str, arm_joints: Sequence[str], frame: str = GRIPPER_FRAME):
        full = pin.buildModelFromXML(urdf_xml)
        names = list(full.names)
        missing = [j for j in arm_joints if j not in names]
        if missing:
            raise ValueError(f"arm joints {missing} are not in the URDF (its joints: {names[1:]})")
        if not full.existFrame(frame):
            raise ValueError(f"frame '{frame}' is not in the URDF")
        lock = [full.getJointId(n) for n in names[1:] if n not in arm_joints]
        model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        self.joint_names: tuple[str, ...] = tuple(arm_joints)
        self.n = len(arm_joints)
        if model.nq != self.n or model.nv != self.n:
            raise ValueError(
                f"arm joints must be 1-DOF revolute or prismatic joints; the reduced model has "
                f"nq={model.nq}, nv={model.nv} for {self.n} joints"
            )
        # The reduced model keeps the URDF's joint order (tree order); map ours onto it.
        self._q_index = np.array([model.joints[model.getJointId(j)].idx_q for j in arm_joints])
        self._model = model
        self._data = model.createData()
        self._frame_id = model.getFrameId(frame)
        self.frame = frame
        v_lim = np.asarray(model.velocityLimit, dtype=float)
        self.velocity_limits = np.empty(self.n)
        self.velocity_limits[:] = v_lim[self._q_index]  # URDF <limit velocity>, 0 where not given
        self.lower_limits = np.asarray(model.lowerPositionLimit, dtype=float)[self._q_index]
        self.upper_limits = np.asarray(model.upperPositionLimit, dtype=float)[self._q_index]

    @classmethod
    def from_file(
        cls, path: str | Path, arm_joints: Sequence[str], frame: str = GRIPPER_FRAME
    ) -> Self:
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"URDF '{p}' does not exist")
        return cls(p.read_text(), arm_joints, frame)

    def _to_model(self, values: npt.ArrayLike) -> np.ndarray:
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.shape[0] != self.n:
            raise ValueError(
                f"expected {self.n} values for joints {self.joint_names}, got {v.shape[0]}"
            )
        out = np.empty(self.n)
        out[self._q_index] = v
        return out

    def jacobian(self, q: npt.ArrayLike) -> np.ndarray:
        """6 x n Jacobian of the frame (LOCAL_WORLD_ALIGNED), columns in `joint_names` order."""
        qm = self._to_model(q)
        J = pin.computeFrameJacobian(
            self._model, self._data, qm, self._frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.asarray(J)[:, self._q_index]

    def state(self, q: npt.ArrayLike, dq: npt.ArrayLike | None = None) -> GripperKinematicState:
        """Pose and twist of the frame; `dq` defaults to rest."""
        qm = self._to_model(q)
        pin.framesForwardKinematics(self._model, self._data, qm)
        placement = self._data.oMf[self._frame_id]
        position = np.array(placement.translation, dtype=float)
        rotation = np.array(placement.rotation, dtype=float)
        if dq is None:
            twist = np.zeros(6)
        else:
            twist = self.jacobian(q) @ np.asarray(dq, dtype=float).reshape(-1)
        return GripperKinematicState(position, rotation, twist)
