"""regrasp_common.ros_env on plain mappings: no rclpy, no DDS is started (discovery traffic must
never leave this host)."""

from __future__ import annotations

import sys

from regrasp_common import ros_env


def test_an_unset_discovery_range_becomes_localhost_and_nothing_widens_it():
    env = {"ROS_LOCALHOST_ONLY": "0", "ROS_STATIC_PEERS": "192.0.2.7"}
    ros_env.apply_ros_environment(env)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert "ROS_STATIC_PEERS" not in env and "ROS_LOCALHOST_ONLY" not in env
    assert env["AMENT_PREFIX_PATH"] == sys.prefix


def test_an_empty_discovery_range_counts_as_unset():
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": ""}
    ros_env.apply_ros_environment(env)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_a_users_own_discovery_range_and_peers_are_kept():
    for value in ("SUBNET", "OFF", "LOCALHOST", "SYSTEM_DEFAULT"):
        env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": value, "ROS_STATIC_PEERS": "192.0.2.7"}
        ros_env.apply_ros_environment(env, domain_id=42)
        assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == value
        assert env["ROS_STATIC_PEERS"] == "192.0.2.7"
        assert env["ROS_DOMAIN_ID"] == "42"


def test_a_users_ament_prefix_and_profile_are_kept():
    env = {"AMENT_PREFIX_PATH": "/opt/ros/jazzy", "FASTRTPS_DEFAULT_PROFILES_FILE": "mine.xml"}
    ros_env.apply_ros_environment(env)
    assert env["AMENT_PREFIX_PATH"] == "/opt/ros/jazzy"
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == "mine.xml"


def test_the_tests_themselves_run_on_localhost():
    # conftest (and make, and .ci) set LOCALHOST explicitly: this process never widened it.
    import os

    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_localhost_gets_the_loopback_profile_and_a_users_range_the_plain_one():
    env = {}
    ros_env.apply_ros_environment(env)
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(ros_env.LOOPBACK_PROFILE)
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    ros_env.apply_ros_environment(env)
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"].endswith("fastdds_profile.xml")


def test_a_users_fastdds_profile_is_the_only_one():
    env = {"FASTDDS_DEFAULT_PROFILES_FILE": "mine.xml"}
    ros_env.apply_ros_environment(env)
    assert "FASTRTPS_DEFAULT_PROFILES_FILE" not in env
    assert env["FASTDDS_DEFAULT_PROFILES_FILE"] == "mine.xml"


def test_the_loopback_profile_whitelists_127_0_0_1_and_shm_only():
    import xml.etree.ElementTree as ET

    ns = {"p": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    root = ET.parse(ros_env.LOOPBACK_PROFILE).getroot()
    kinds = {
        d.find("p:transport_id", ns).text: d.find("p:type", ns).text
        for d in root.iterfind(".//p:transport_descriptor", ns)
    }
    assert sorted(kinds.values()) == ["SHM", "UDPv4"]
    white = [a.text for a in root.iterfind(".//p:interfaceWhiteList/p:address", ns)]
    assert white == ["127.0.0.1"]
    used = [t.text for t in root.iterfind(".//p:userTransports/p:transport_id", ns)]
    assert sorted(used) == sorted(kinds)
    assert root.find(".//p:useBuiltinTransports", ns).text == "false"
