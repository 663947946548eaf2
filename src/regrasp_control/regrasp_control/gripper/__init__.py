"""Gripper side of the loop, ROS-free: normal force to jaw forces and torques, actuator limits, hold
on silence."""

from regrasp_control.gripper.hold import ForceHold
from regrasp_control.gripper.torque import JawDrive, JawTorques

__all__ = ["JawDrive", "JawTorques", "ForceHold"]
