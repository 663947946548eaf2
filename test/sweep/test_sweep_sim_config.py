"""`--plant sim` without the simulator: every node reads the file with --set and the camera's rate
applied (the supervisor too), and a run out of wall time counts as a timeout."""

import os

from regrasp_bringup.commands.sweep import typed_overrides, write_effective_config
from regrasp_bringup.sweep.workers import failure_reason
from regrasp_common.config import load_config, read_yaml, with_overrides

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")


def test_effective_config_carries_the_overrides_for_every_node(tmp_path):
    dst = tmp_path / "config.yaml"
    write_effective_config(
        os.path.join(CONFIG_DIR, "manipulator_h_real.yaml"),
        {"camera.rate": 62.5, "supervision.settle_time": 0.25, "camera.latency": 0.02},
        dst,
    )
    cfg = load_config(dst)
    assert cfg.camera.rate == 62.5 and cfg.supervision.settle_time == 0.25
    raw = read_yaml(dst)
    assert raw["camera"]["latency"] == 0.02 and raw["camera"]["rate"] == 62.5
    assert (
        raw["realism"] == read_yaml(os.path.join(CONFIG_DIR, "manipulator_h_real.yaml"))["realism"]
    )


def test_an_integer_for_a_float_key_reaches_the_nodes_as_a_float(tmp_path):
    """`--set loop.control_rate=250` (YAML reads an int): every simulated draw failed with rclpy's
    'expecting type DOUBLE' before the overrides went through the validated config."""
    src = os.path.join(CONFIG_DIR, "manipulator_h_real.yaml")
    raw = {"loop.control_rate": 250, "sim.control_period": 0.004}
    typed = typed_overrides(with_overrides(load_config(src), raw), raw)
    assert typed == {"loop.control_rate": 250.0, "sim.control_period": 0.004}
    assert type(typed["loop.control_rate"]) is float
    write_effective_config(src, typed, tmp_path / "config.yaml")
    assert type(read_yaml(tmp_path / "config.yaml")["loop"]["control_rate"]) is float


def test_a_timeout_is_a_timeout():
    row = {
        "success": False,
        "dropped": False,
        "at_rest": False,
        "outcome": "TIMEOUT",
        "reason": "timeout: no Regrasp result within 180.0 s of wall time",
    }
    assert failure_reason(row) == "sim_timeout"
    crash = dict(row, outcome="ERROR", reason="exception: RuntimeError('boom')")
    assert failure_reason(crash) == "worker_error"


def test_a_simulated_rows_world_is_the_scenes_draw_of_its_seed():
    import math

    from regrasp_bringup.sweep.workers import sim_world_columns
    from regrasp_common.config import Friction, Jaws, Sim
    from regrasp_sim.scene import Scene

    cfg = load_config(os.path.join(CONFIG_DIR, "manipulator_h_real.yaml"))
    row = sim_world_columns(cfg, 7)
    from regrasp_common.imperfections import TOLERANCE_FIELDS

    assert set(row) == {"arm_gain", "tilt_deg", "friction_phase", "tilt_signed_deg"} | set(
        TOLERANCE_FIELDS
    )
    scene = Scene(
        cfg.bar,
        Friction(mu=0.4, nu=0.39, epsilon=0.005),
        Sim(seed=7),
        cfg.camera,
        jaws=Jaws(),
        realism=cfg.realism,
    )
    try:
        assert row["arm_gain"] == scene.world.arm_gain != 1.0
        assert row["tilt_deg"] == scene.world.tilt_deg > 2.9
        assert row["tilt_signed_deg"] == math.degrees(scene.tilt)
        assert abs(row["tilt_signed_deg"]) == row["tilt_deg"]
        for f in TOLERANCE_FIELDS:  # the same tolerances as the 1-D plant's draw of the seed
            assert row[f] == getattr(scene.world, f)
        assert row["arm_delay"] != 1.0
    finally:
        scene.close()
