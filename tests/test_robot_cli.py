"""``eigenmotion robot check`` and ``eigenmotion generate``: output, exit status, bad input."""

from __future__ import annotations

import pytest

from eigenmotion.cli import main
from eigenmotion.robot.model import ASSETS


def _config(tmp_path, edit=lambda t: t):
    text = (ASSETS / "upper_body.toml").read_text()
    text = text.replace(
        'description = "upper_body.xml"', f'description = "{ASSETS / "upper_body.xml"}"'
    )
    path = tmp_path / "robot.toml"
    path.write_text(edit(text))
    return path


def test_robot_check_of_the_builtin_config(capsys):
    assert main(["robot", "check", str(ASSETS / "upper_body.toml")]) == 0
    out = capsys.readouterr().out
    assert out.strip().endswith("ok") and "workspace" in out and "problem" not in out


def test_robot_check_reports_one_line_per_problem(tmp_path, capsys):
    path = _config(
        tmp_path,
        lambda t: t.replace('"*_elbow_pitch" = 0.3491', '"*_elbow_pitch" = 0.02').replace(
            '"*" = 0.01', '"*" = 0.0'
        ),
    )
    assert main(["robot", "check", str(path)]) == 1
    problems = [
        line for line in capsys.readouterr().out.splitlines() if line.startswith("problem:")
    ]
    assert any("'l_elbow_pitch'" in p and "rest angle" in p for p in problems)
    assert any("'r_wrist_roll'" in p and "armature" in p for p in problems)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ('l_elbow = "l_elbow"', 'l_elbow = "l_elbo"'),
            "points.l_elbow: frame 'l_elbo' is not in the description",
        ),
        (('"l_wrist_roll"]', '"l_wrist_rol"]'), "joints.left_arm: unknown joint 'l_wrist_rol'"),
        (
            ('l_pinky = "l_pinky"', 'l_pinky = "r_pinky"'),
            "points.l_pinky: frame 'r_pinky' is on the right arm",
        ),
    ],
)
def test_bad_configs_exit_2_with_one_line(tmp_path, capsys, edit, message):
    path = _config(tmp_path, lambda t: t.replace(*edit, 1))
    assert main(["robot", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and str(path) in err


def test_missing_config_file(tmp_path, capsys):
    assert main(["robot", "check", str(tmp_path / "none.toml")]) == 2
    assert "none.toml: cannot read robot config" in capsys.readouterr().err


def test_generate_bad_arguments(tmp_path, capsys):
    assert main(["generate", "--start", "a.json", "--out", str(tmp_path / "x")]) == 2
    assert "--start needs --goal" in capsys.readouterr().err
    (tmp_path / "goal.json").write_text('{"l_thumb": [1, 2]}')
    assert (
        main(["generate", "--goal", str(tmp_path / "goal.json"), "--out", str(tmp_path / "x")]) == 2
    )
    assert "point 'l_thumb' must be three numbers" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["generate", "--ball", "1,2", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2
    assert not (tmp_path / "x").exists()


def test_generate_without_the_ros_packages_says_so(tmp_path, capsys, monkeypatch):
    import eigenmotion.robot_cli as robot_cli

    monkeypatch.setattr(robot_cli, "_mcap_available", lambda: False)
    assert main(["generate", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        len(err.splitlines()) == 1
        and "pip install 'eigenmotion[ros]'" in err
        and "--no-mcap" in err
    )
