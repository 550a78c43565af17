"""The CLI commands users type: help, config check/show, model info/export (run, so they cannot rot)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pinocchio as pin
import yaml

from hlrobot.cli.main import main

REPO = Path(__file__).resolve().parents[2]


def test_help_lists_the_subcommands(capsys):
    code = None
    try:
        main(["--help"])
    except SystemExit as e:
        code = e.code
    out = capsys.readouterr().out
    assert code == 0
    assert "config" in out and "model" in out


def test_console_script_runs_as_a_module():
    r = subprocess.run([sys.executable, "-m", "hlrobot", "--version"], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0 and "hlrobot" in r.stdout


def test_config_check_accepts_the_shipped_sim_config(capsys):
    assert main(["config", "check", str(REPO / "configs" / "sim.yaml")]) == 0
    assert "ok" in capsys.readouterr().out


def test_config_check_reports_a_bad_file_with_exit_code_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("controller: {kind: joint_hold}\ndriver: {kind: fri, fri: {local_port: 0.5}}\n")
    assert main(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "driver.fri.local_port" in err and "an integer" in err


def test_config_show_prints_the_effective_config_as_yaml(capsys):
    assert main(["config", "show", str(REPO / "configs" / "sim.yaml")]) == 0
    data = yaml.safe_load(capsys.readouterr().out)
    assert data["robot"]["mount"]["preset"] == "anthropomorphic"
    assert len(data["safety"]["tau_max_nm"]) == 7


def test_model_info_prints_limits_and_frames(capsys):
    assert main(["model", "info", "--mount", "industrial"]) == 0
    out = capsys.readouterr().out
    assert "A1" in out and "flange" in out and "+1.9785" in out  # 0.80 m table + 1.1785 m candle


def test_model_export_writes_a_urdf_that_pinocchio_parses(tmp_path, capsys):
    out = tmp_path / "lwr.urdf"
    assert main(["model", "export", "--format", "urdf", "--out", str(out)]) == 0
    model = pin.buildModelFromUrdf(str(out))
    assert model.nq == 7


def test_model_export_writes_an_mjcf_that_mujoco_compiles(tmp_path):
    import mujoco

    out = tmp_path / "lwr.xml"
    assert main(["model", "export", "--format", "mjcf", "--mount", "anthropomorphic", "--out", str(out)]) == 0
    assert mujoco.MjModel.from_xml_path(str(out)).nq == 7


def test_a_link_failure_is_reported_without_a_traceback_and_a_bug_keeps_it(monkeypatch, capsys, tmp_path) -> None:
    import pytest

    import hlrobot.cli.config_cmd as config_cmd
    from hlrobot.cli.main import main
    from hlrobot.driver.errors import ActivationError

    def link_lost(args):
        raise ActivationError("the KRC did not enter CMD: link quality BAD")

    monkeypatch.setattr(config_cmd, "_check", link_lost)
    assert main(["config", "check", str(tmp_path / "x.yaml")]) == 1
    err = capsys.readouterr().err
    assert "hlrobot config: the KRC did not enter CMD" in err and "--timing lockstep" in err and "Traceback" not in err

    def bug(args):
        raise RuntimeError("internal")

    monkeypatch.setattr(config_cmd, "_check", bug)
    with pytest.raises(RuntimeError, match="internal"):
        main(["config", "check", str(tmp_path / "x.yaml")])
