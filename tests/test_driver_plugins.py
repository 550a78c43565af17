"""Drivers are plugins: the registry is filled from the ``hlrobot.drivers`` entry points, each
plugin owns its config section, and the core reaches a driver only through the plugin."""

from __future__ import annotations

from pathlib import Path

import pytest

from hlrobot.app.assembly import build_runtime, isolated_config, link_settings, plugin_of, simulated_clock, with_simulator_timing
from hlrobot.config.app import AppConfig, load_app_config
from hlrobot.schema.decode import decode, to_dict
from hlrobot.schema.errors import ConfigError
from hlrobot.driver.mock import MockDriver
from hlrobot.driver.plugin import DriverPlugin
from hlrobot.driver.registry import UnknownDriverError, driver_kinds, driver_plugin

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
BASE = {"controller": {"kind": "joint_hold"}}


def test_the_installed_plugins_are_found_by_kind():
    assert {"fri", "fri_emulator", "mock"} <= set(driver_kinds())
    for kind in driver_kinds():
        plugin = driver_plugin(kind)
        assert isinstance(plugin, DriverPlugin) and plugin.kind == kind and plugin.summary


def test_an_unknown_kind_lists_the_installed_ones():
    with pytest.raises(UnknownDriverError, match="unknown driver kind 'franka'; installed: fri, fri_emulator, mock"):
        driver_plugin("franka")
    with pytest.raises(ConfigError) as e:
        decode(AppConfig, {**BASE, "driver": {"kind": "franka"}})
    assert e.value.key_path == "driver.kind" and "fri, fri_emulator, mock" in e.value.allowed


def test_each_plugin_owns_its_keys_and_names_the_kind_a_foreign_key_belongs_to():
    with pytest.raises(ConfigError) as e:
        decode(AppConfig, {**BASE, "driver": {"kind": "fri", "simulator": {}}})
    assert e.value.key_path == "driver.simulator" and "driver kind fri_emulator" in str(e.value)
    assert "kind, fri" in e.value.allowed
    with pytest.raises(ConfigError) as e:  # the plugin's own validation, at its key
        decode(AppConfig, {**BASE, "driver": {"kind": "mock", "q_initial_rad": [0.0, 1.0]}})
    assert e.value.key_path == "driver.q_initial_rad" and "7 joint angles" in e.value.allowed


def test_a_driver_section_round_trips_through_its_plugin():
    cfg = load_app_config(CONFIGS / "sim.yaml")
    again = decode(AppConfig, {**BASE, "driver": to_dict(cfg.driver)})
    assert again.driver == cfg.driver


def test_the_emulator_plugin_reports_its_clock_and_isolates_a_session():
    cfg = load_app_config(CONFIGS / "sim.yaml")
    assert simulated_clock(cfg).timing == "realtime" and simulated_clock(load_app_config(CONFIGS / "real_lwr.yaml")) is None
    lock = with_simulator_timing(cfg, "lockstep")
    assert simulated_clock(lock).timing == "lockstep"
    own = isolated_config(cfg, scene=[])
    assert own.driver.settings.fri.local_port == 0 and own.driver.settings.simulator.local_port == 0
    assert link_settings(cfg).cycle_s == cfg.driver.settings.simulator.fri_cycle_s
    with pytest.raises(NotImplementedError, match="driver kind 'fri'.*has no simulator"):
        isolated_config(load_app_config(CONFIGS / "real_lwr.yaml"))


def test_an_isolated_session_can_start_the_simulated_arm_elsewhere():
    q = (0.1, 0.4, -0.2, -1.1, 0.3, 0.2, 0.5)
    for name in ("sim.yaml", "sim_panda.yaml"):
        cfg = load_app_config(CONFIGS / name)
        own = isolated_config(cfg, scene=[], q_initial_rad=q)
        assert tuple(plugin_of(own).initial_posture_rad(own.driver.settings)) == q
        assert isolated_config(cfg).driver.settings == isolated_config(cfg, q_initial_rad=None).driver.settings
    with pytest.raises(ValueError, match=r"q_initial_rad\[1\].*A2 within its limits"):  # outside the LWR's range: refused, naming the joint
        isolated_config(load_app_config(CONFIGS / "sim.yaml"), q_initial_rad=(0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0))


def test_lockstep_lets_the_driver_outwait_the_emulators_stall_limit():
    cfg = with_simulator_timing(load_app_config(CONFIGS / "sim.yaml"), "lockstep")
    rt = build_runtime(cfg)
    try:
        stall = cfg.driver.settings.simulator.lockstep_answer_timeout_s
        assert link_settings(rt.config).read_timeout_s == pytest.approx(2 * stall + 0.1)
        assert rt.loop.robot_clock_waits
    finally:
        rt.loop.close()


def test_a_mock_config_runs_the_runtime_without_a_robot():
    q0 = [0.1, 0.2, 0.0, -1.0, 0.0, 0.5, 0.0]
    cfg = decode(AppConfig, {**BASE, "driver": {"kind": "mock", "q_initial_rad": q0}})
    rt = build_runtime(cfg)
    assert isinstance(rt.driver, MockDriver) and list(rt.driver.q) == q0
    rt.start(activate_timeout_s=1.0)
    try:
        for _ in range(5):
            rt.loop.step()
        assert rt.driver.writes == 5
    finally:
        rt.shutdown()
