"""The simulator's real parts (config `realism`, docs/hardware_models.md) act on the plant: the arm
answers its joint velocity commands late and with the run's gain, the jaws realise the clamp in
current steps behind the bus and through gearbox friction, the pads' friction varies along the
bar, and each switch off gives the ideal part back."""

from __future__ import annotations

import dataclasses
import math
import random

import numpy as np
import pybullet as pb
import pytest

from regrasp_common.arm_profiles import profile
from regrasp_common.config import Bar, Camera, Friction, Jaws, Sim
from regrasp_common.imperfections import camera_spec, draw_world
from regrasp_common.sections.realism import Realism
from regrasp_sim.camera_faults import CameraImperfections
from regrasp_sim.scene import Scene

BAR = Bar(length=0.35, mass=0.058, radius=0.006)
FRICTION = Friction(mu=0.404, nu=0.39, epsilon=0.005)
ALL = Realism(arm_profile="manipulator_h").only(
    "arm", "jaw_quantization", "jaw_friction", "jaw_lag", "jaw_bus", "bar_friction_profile"
)


def _scene(realism, seed=4):
    return Scene(BAR, FRICTION, Sim(seed=seed), Camera(enabled=False), jaws=Jaws(), realism=realism)


def _arm_velocities(scene, cmd, periods):
    out = []
    for _ in range(periods):
        scene.set_arm_command(cmd)
        scene.set_jaw_torques([0.3, 0.3])
        scene.step_period()
        out.append(np.array(scene.joint_state().velocity[:3]))
    return np.array(out)


def test_the_arm_answers_its_profiles_delay_late_and_ends_at_its_gain():
    cmd = [0.2, -0.2, 0.0]
    ideal, real = _scene(None), _scene(ALL.only("arm"))
    try:
        ideal.reset(0.1)
        real.reset(0.1)
        v_ideal = _arm_velocities(ideal, cmd, 300)
        v_real = _arm_velocities(real, cmd, 300)
        delay = int(profile("manipulator_h").delay / ideal.sim.control_period)
        assert abs(v_ideal[delay - 2, 0]) > 0.9 * cmd[0]  # the ideal drive is there at once
        assert abs(v_real[delay - 2, 0]) < 0.01 * cmd[0]  # the real one has not moved yet
        gain = real.world.arm_gain
        assert gain != 1.0
        np.testing.assert_allclose(v_real[-1, :2], gain * np.array(cmd[:2]), rtol=5e-3)
    finally:
        ideal.close()
        real.close()


def test_the_runs_world_is_the_1d_plants_draw_for_the_same_seed():
    scene = _scene(ALL, seed=1234)
    try:
        assert scene.world == draw_world(ALL, random.Random("world-1234"))
        assert scene.surface.phase == scene.world.friction_phase != 0.0
    finally:
        scene.close()


def test_the_jaws_realise_the_clamp_late_in_current_steps_and_report_what_they_realise():
    jaws = Jaws()
    scene = _scene(ALL.only("jaw_quantization", "jaw_friction", "jaw_lag", "jaw_bus"))
    try:
        scene.reset(0.1)
        tau = 0.1234  # N m per jaw: 2.468 N at the pad, between two current steps
        efforts = []
        for _ in range(60):
            scene.set_arm_command([0.0, 0.0, 0.0])
            scene.set_jaw_torques([tau, tau])
            scene.step_period()
            efforts.append(scene.joint_state().effort[-1])
        pad = tau / jaws.lever_arm
        step, h = ALL.jaw_force_step, ALL.jaw_hysteresis
        # from the reset's clamp (above), the force comes down through the bus and the lag ...
        assert efforts[2] > pad + 1.0
        # ... to the current step next to the command, held up by the gearbox's play
        expected = round(pad / step) * step + h
        assert efforts[-1] == pytest.approx(expected, abs=1e-6)
        assert abs(efforts[-1] - pad) > 1e-3  # not the command itself
    finally:
        scene.close()


def test_ideal_jaws_report_the_command():
    scene = _scene(None)
    try:
        scene.reset(0.1)
        scene.set_jaw_torques([0.1234, 0.1234])
        scene.step_period()
        assert scene.joint_state().effort[-1] == pytest.approx(0.1234 / Jaws().lever_arm)
    finally:
        scene.close()


def test_the_pads_friction_follows_the_bar_where_they_touch_it():
    real = ALL.only("bar_friction_profile")
    scene = _scene(real)
    try:
        scene.reset(0.12)
        scene.set_arm_command([0.0, 0.0, 0.0])
        scene.set_jaw_torques([1.0, 1.0])
        scene.step_period()
        pad = pb.getDynamicsInfo(scene.h.arm, scene.h.jaw_idx[0], physicsClientId=scene._cid)[1]
        y = scene.ground_truth().y
        factor = scene.surface.friction_factor(y)
        assert abs(factor - 1.0) > 1e-3  # the draw moves it off the nominal here
        assert pad == pytest.approx(FRICTION.mu * factor, rel=1e-6)  # y of one step before
    finally:
        scene.close()


def test_a_real_arm_needs_the_velocity_interface():
    with pytest.raises(ValueError, match="arm_command_interface"):
        Scene(
            BAR, FRICTION, Sim(arm_command_interface="effort"), Camera(enabled=False), realism=ALL
        )


def test_the_cameras_drops_and_jitter_come_from_their_switches():
    on = dataclasses.replace(Realism(), camera_drops=True, camera_jitter=True, camera_drop_rate=0.3)
    cam = CameraImperfections(camera_spec(on, 62.5, 0.03, 2.0), seed=2)
    lost = sum(cam.lost() for _ in range(2000))
    assert 450 < lost < 750  # 30 % of 2000
    jitter = [cam.extra_latency() for _ in range(2000)]
    assert min(jitter) >= 0.0
    assert np.mean(jitter) == pytest.approx(on.camera_jitter_std * math.sqrt(2 / math.pi), rel=0.1)
    off = CameraImperfections(camera_spec(Realism(), 62.5, 0.03, 2.0), seed=2)
    assert not off.active and not any(off.lost() for _ in range(100))


def test_a_blurred_frame_shows_the_bar_half_an_exposure_after_its_stamp():
    """camera_blur: the frame keeps its exposure's stamp and shows the state at the exposure's
    middle, where a blurred marker's centroid is for a steady motion (the 1-D camera: the mean y
    over the exposure)."""
    real = dataclasses.replace(ALL.only("camera_blur"), camera_exposure=0.008)
    cam = Camera(rate=62.5, width=160, height=120)
    scenes = {}
    for blur, r in (("blur", real), ("sharp", None)):
        scene = Scene(BAR, FRICTION, Sim(seed=4), cam, expose=True, jaws=Jaws(), realism=r)
        scene.reset(0.1)
        truth, frames = {}, []
        for _ in range(120):
            scene.set_arm_command([0.0, 0.0, 0.0])
            scene.set_jaw_torques([0.005, 0.005])  # a weak clamp: the bar slides down
            scene.step_period()
            truth[round(scene.time, 6)] = scene.ground_truth().y
            frames += scene.take_frames()
        scene.close()
        scenes[blur] = (truth, frames)
    truth, blurred = scenes["blur"]
    _, sharp = scenes["sharp"]
    assert [f.stamp for f in blurred][1:] == pytest.approx(
        [f.stamp for f in sharp][1 : len(blurred)]
    )
    moving = [f for f in blurred if f.stamp > 0.02]
    assert len(moving) >= 4
    for f in moving:
        assert f.y == pytest.approx(truth[round(f.stamp + 0.004, 6)], abs=1e-9)
        assert abs(f.y - truth[round(f.stamp, 6)]) > 1e-5  # not the state at the stamp


def test_the_bar_tilts_by_the_runs_draw_in_the_pads_plane_and_slides_along_its_axis():
    sides = set()
    for seed in (5, 7, 11):
        scene = _scene(Realism(arm_profile="manipulator_h").only("bar_tilt"), seed=seed)
        try:
            assert abs(math.degrees(scene.tilt)) == pytest.approx(scene.world.tilt_deg)
            assert scene.world.tilt_deg > 0.5
            sides.add(math.copysign(1.0, scene.tilt))
            scene.reset(0.12)
            for _ in range(50):  # open jaws: the bar slides down its own axis
                scene.set_arm_command([0.0, 0.0, 0.0])
                scene.set_jaw_torques([0.0, 0.0])
                scene.step_period()
            gt = scene.ground_truth()
            _, orn = scene._contact_pose()
            grip = np.reshape(pb.getMatrixFromQuaternion(orn), (3, 3))
            axis = np.reshape(pb.getMatrixFromQuaternion(gt.bar_orientation), (3, 3))[:, 2]
            local = grip.T @ axis
            # turned about the jaws' closing axis (gripper y) only: x towards the camera
            assert local[1] == pytest.approx(0.0, abs=1e-4)
            assert math.atan2(local[0], local[2]) == pytest.approx(scene.tilt, abs=1e-3)
            assert gt.y < 0.12 - 0.005  # it slid: y is the top end's distance along the bar
            # along its own axis, which still passes through the contact point (a slide along the
            # gripper's axis would leave the pads holding it (y - L/2) sin(tilt) off its axis)
            pc, _ = scene._contact_pose()
            pos, _ = pb.getBasePositionAndOrientation(scene.h.bar, physicsClientId=scene._cid)
            centre = grip.T @ (np.asarray(pos) - np.asarray(pc))
            off_axis = centre - (centre @ local) * local
            assert np.linalg.norm(off_axis) < 1e-4
        finally:
            scene.close()
    assert sides == {-1.0, 1.0}  # towards the camera and away from it


def test_without_the_tilt_switch_the_bar_stands_on_the_grippers_axis():
    scene = _scene(Realism(arm_profile="manipulator_h").only("arm"), seed=5)
    try:
        assert scene.tilt == 0.0
    finally:
        scene.close()


def test_a_false_detection_paints_a_reflection_the_tracker_takes_for_a_marker():
    from regrasp_common.config import Tracker
    from regrasp_perception.tracker_node import build_tracker
    from regrasp_sim.scene import render_bar_frame

    frame = render_bar_frame(BAR, Camera(), 0.11)
    spec = camera_spec(ALL.only("camera_false_detections"), 60.0, 0.0, 0.0)
    assert spec.false_rate == 0.005 and spec.false_spread == 0.02
    sure = CameraImperfections(dataclasses.replace(spec, false_rate=0.999999), seed=3)
    tracker = Tracker(marker_length=0.012, scale_filter_window=1)
    clean = build_tracker(BAR, tracker).process(0.0, frame.image).measurement
    moved = []
    for _ in range(12):
        bad = sure.falsified(frame, BAR.length, BAR.radius)
        assert bad.image is not frame.image and bad.stamp == frame.stamp
        assert np.count_nonzero(np.any(bad.image != frame.image, axis=2)) > 0
        m = build_tracker(BAR, tracker).process(0.0, bad.image).measurement
        moved.append(abs(m.y - clean.y) if m.valid else math.inf)
    assert sure.false_detections == 12
    assert max(moved) > 2e-3  # some reflections move the reading by millimetres (or spoil it)
    # the configured rate, on its own stream: the drops and jitter draw as without it
    rare = CameraImperfections(spec, seed=3)
    n = sum(rare.falsified(frame, BAR.length, BAR.radius) is not frame for _ in range(20000))
    assert 60 <= n <= 140  # 0.5 % of 20000 frames
    plain = CameraImperfections(camera_spec(ALL.only("camera_drops"), 60.0, 0.0, 0.0), seed=3)
    both = CameraImperfections(
        camera_spec(ALL.only("camera_drops", "camera_false_detections"), 60.0, 0.0, 0.0), seed=3
    )
    for _ in range(500):
        both.falsified(frame, BAR.length, BAR.radius)
        assert plain.lost() == both.lost()


def test_in_lockstep_each_frame_waits_for_the_tracker_behind_the_frame_before():
    spec = camera_spec(ALL.only("tracker_time"), 62.5, 0.03, 0.0)
    assert spec.tracker_time == 0.003
    lockstep = CameraImperfections(spec, seed=4, tracker_time=True)
    free = CameraImperfections(spec, seed=4)  # in real time the tracker's own time is real
    assert lockstep.active and not free.active
    assert free.tracked(1.0) == 1.0
    waits = [lockstep.tracked(0.016 * k) - 0.016 * k for k in range(200)]
    assert min(waits) >= 0.5 * spec.tracker_time and max(waits) <= 1.5 * spec.tracker_time
    assert np.std(waits) > 0.2 * spec.tracker_time  # 0.5-1.5 of the mean, not a constant
    # two frames at once: the second waits for the first
    first = lockstep.tracked(10.0)
    assert lockstep.tracked(10.0) >= first + 0.5 * spec.tracker_time
