"""``eigenmotion view``: reading trajectories, the robot's geometry and pose, the viewer's scene
and controls, the command line's errors, and the page in a real headless browser."""

from __future__ import annotations

import itertools
import socket
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from eigenmotion.cli import main
from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.robot.mjspec import robot_mujoco_model
from eigenmotion.robot.model import point_positions
from eigenmotion.robot.scene import build_scene
from eigenmotion.viewer.content import load_content
from eigenmotion.viewer.robot_geometry import body_poses, robot_geometry
from eigenmotion.viewer.scene_nodes import sample
from eigenmotion.viewer.trajectory_file import read_trajectory

POINTS = ("l_middle", "r_middle", "l_elbow", "r_elbow")
CHROMIUM = Path("/usr/bin/chromium")


def _motion_q(robot, n: int = 50) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 2.0, n)
    swing = np.sin(0.25 * np.pi * t)[:, None] * np.linspace(-0.6, 0.9, robot.nq)
    return t, np.clip(robot.q_rest + swing, robot.q_min, robot.q_max)


def write_trajectory(robot, path: Path, joint_names=None, ball: bool = True, **extra) -> Path:
    """A ``trajectory.npz`` in the contract of ``eigenmotion generate``: targets are the
    robot's own points lifted 2 cm (so the springs have a length)."""
    t, q = _motion_q(robot)
    data = robot.create_data()
    points = np.array([point_positions(robot, data, qk, POINTS) for qk in q])
    arrays = {
        "t": t,
        "q": q,
        "qd": np.gradient(q, t, axis=0),
        "joint_names": np.array(joint_names or robot.joint_names),
        "fps": np.array(1 / (t[1] - t[0])),
        "points": points + [0.0, 0.0, 0.02],
        "point_names": np.array(POINTS),
    }
    if ball:
        arrays |= {"ball_position": np.array([0.4, 0.0, 0.2]), "ball_radius": np.array(0.15)}
    np.savez(path, **(arrays | extra))
    return path


@pytest.fixture()
def trajectory(robot, tmp_path: Path) -> Path:
    return write_trajectory(robot, tmp_path / "trajectory.npz")


# --- reading -----------------------------------------------------------------------------------


def test_trajectory_round_trip_and_joint_order(robot, trajectory: Path, tmp_path: Path) -> None:
    t, q = _motion_q(robot)
    m = read_trajectory(trajectory).for_robot(robot)
    np.testing.assert_array_equal(m.q, q)
    assert m.target_names == POINTS and m.targets.shape == (len(t), 4, 3)
    assert m.ball_position.shape == (len(t), 3) and m.ball_radius == 0.15
    # columns in another order are put back in the robot's order by name
    perm = np.random.default_rng(0).permutation(robot.nq)
    names = [robot.joint_names[i] for i in perm]
    path = write_trajectory(robot, tmp_path / "shuffled.npz", names, q=q[:, perm])
    np.testing.assert_array_equal(read_trajectory(path).for_robot(robot).q, q)


def test_trajectory_that_does_not_fit_the_robot(robot, tmp_path: Path) -> None:
    names = list(robot.joint_names)
    names[3] = "knee"
    path = write_trajectory(robot, tmp_path / "t.npz", names)
    with pytest.raises(InputError, match=r"file joints not in the robot: knee.*--robot"):
        load_content(path, robot)
    bad = write_trajectory(robot, tmp_path / "b.npz", q=np.zeros((50, 3)))
    with pytest.raises(DataFormatError, match=r"q must be finite \(50, 15\)"):
        read_trajectory(bad)
    t_back = write_trajectory(robot, tmp_path / "c.npz", t=np.zeros(50))
    with pytest.raises(DataFormatError, match="t must increase"):
        read_trajectory(t_back)
    pts = write_trajectory(robot, tmp_path / "d.npz", points=np.zeros((50, 3, 3)))
    with pytest.raises(DataFormatError, match=r"points must be \(50, 4, 3\)"):
        read_trajectory(pts)


def test_paths_that_are_none_of_the_three_kinds(robot, tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"not a trajectory\.npz, a demo result folder"):
        load_content(tmp_path, robot)
    (tmp_path / "notes.txt").write_text("hi")
    with pytest.raises(InputError, match=r"expected a trajectory \.npz or a result folder"):
        load_content(tmp_path / "notes.txt", robot)
    with pytest.raises(InputError, match="no such file"):
        load_content(tmp_path / "missing", robot)


def test_sample_is_exact_at_the_samples_and_linear_between() -> None:
    times = np.array([0.0, 1.0, 3.0])
    values = np.array([[0.0], [2.0], [6.0]])
    assert sample(times, values, -1.0)[0] == 0.0 and sample(times, values, 9.0)[0] == 6.0
    for k in range(3):
        assert sample(times, values, times[k])[0] == values[k, 0]
    assert sample(times, values, 2.0)[0] == pytest.approx(4.0)


# --- the robot's geometry ----------------------------------------------------------------------


def test_body_poses_match_mujoco(robot) -> None:
    """Pinocchio's body frames posed the shapes; MuJoCo's own kinematics is the reference."""
    import mujoco

    geo = robot_geometry(robot)
    assert len(geo.shapes) == 9 and {s.kind for s in geo.shapes} == {"box", "sphere", "capsule"}
    mj = robot_mujoco_model(robot)
    mjd = mujoco.MjData(mj)
    rng = np.random.default_rng(2)
    data = robot.pin_model.createData()
    for _ in range(3):
        q = rng.uniform(robot.q_min, robot.q_max)
        mjd.qpos[:] = q
        mujoco.mj_kinematics(mj, mjd)
        wxyz, pos = body_poses(robot, geo, data, q)
        for b, name in enumerate(geo.bodies):
            k = mj.body(name).id
            np.testing.assert_allclose(pos[b], mjd.xpos[k], atol=1e-12)
            same = np.allclose(wxyz[b], mjd.xquat[k], atol=1e-9)
            assert same or np.allclose(wxyz[b], -mjd.xquat[k], atol=1e-9)
        # every shape's vertices, posed with its body, lie on MuJoCo's geom in the world
        for s in geo.shapes:
            g = mj.geom(s.name).id
            rot = pin.Quaternion(*wxyz[s.body]).matrix()  # (w, x, y, z)
            world = s.vertices @ rot.T + pos[s.body]
            local = (world - mjd.geom_xpos[g]) @ mjd.geom_xmat[g].reshape(3, 3)
            size = mj.geom_size[g]
            if s.kind == "box":
                assert np.abs(local).max(axis=0) == pytest.approx(size, abs=1e-9)
            elif s.kind == "sphere":
                np.testing.assert_allclose(np.linalg.norm(local, axis=1), size[0], rtol=1e-6)
            else:  # capsule along its local z: radius from the axis, half-length + radius
                assert np.hypot(local[:, 0], local[:, 1]).max() == pytest.approx(size[0], 1e-6)
                assert np.abs(local[:, 2]).max() == pytest.approx(size[1] + size[0], 1e-6)


# --- the command line --------------------------------------------------------------------------


def _one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("eigenmotion: error:"), err
    return err[0]


def test_cli_bad_inputs_are_one_line_and_exit_2(
    robot, trajectory: Path, tmp_path: Path, capsys, monkeypatch
) -> None:
    assert main(["view", str(tmp_path / "nowhere")]) == 2
    assert "no such file" in _one_error_line(capsys)
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["view", str(empty)]) == 2
    assert "not a trajectory.npz" in _one_error_line(capsys)
    names = list(robot.joint_names)
    names[0] = "hip"
    other = write_trajectory(robot, tmp_path / "other.npz", names)
    assert main(["view", str(other), "--no-browser"]) == 2
    assert "do not match the robot" in _one_error_line(capsys)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", str(trajectory), "--mujoco"]) == 2
    assert "--mujoco: no display" in _one_error_line(capsys)


def test_cli_port_in_use(trajectory: Path, capsys) -> None:
    pytest.importorskip("viser")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["view", str(trajectory), "--port", str(port), "--no-browser"]) == 2
    assert f"--port {port} on 127.0.0.1: cannot listen (in use)" in _one_error_line(capsys)


# --- the viewer (server side) ------------------------------------------------------------------


@pytest.fixture()
def viewer(robot, trajectory: Path):
    pytest.importorskip("viser")
    from eigenmotion.viewer.app import Viewer, ViewerOptions

    v = Viewer(load_content(trajectory, robot), robot, ViewerOptions(port=0))
    yield v
    v.close()


def test_time_slider_poses_the_robot_by_forward_kinematics(robot, viewer) -> None:
    assert viewer.options.host == "127.0.0.1" and viewer.url.startswith("http://localhost:")
    nodes = viewer.motion_nodes
    t, q = _motion_q(robot)
    data = robot.create_data()
    hand = robot.pin_model.getFrameId("l_hand_link")
    for k in (0, 17, len(t) - 1):
        viewer.controls.time.value = float(t[k])  # what the browser's slider does
        pin.framesForwardKinematics(robot.pin_model, data.pin_data, q[k])
        np.testing.assert_allclose(
            nodes.robot.frames["l_hand_link"].position,
            data.pin_data.oMf[hand].translation,
            atol=1e-9,
        )
        # springs run from the robot's points to their targets (2 cm above them here)
        springs = np.asarray(nodes.springs.points)
        np.testing.assert_allclose(springs[:, 1] - springs[:, 0], [[0, 0, 0.02]] * 4, atol=1e-6)
    viewer.controls.parts["robot"].value = False
    assert not any(h.visible for h in nodes.robot.shapes)
    viewer.controls.parts["frames"].value = True
    assert all(h.show_axes for h in nodes.robot.frames.values())
    viewer.controls.parts["springs"].value = False
    assert not nodes.springs.visible


def test_play_advances_time_and_loops(viewer) -> None:
    viewer.controls.speed.value = 4.0
    viewer.controls.toggle()
    assert viewer.controls.playing and viewer.controls.play.label == "Pause"
    seen = []
    deadline = time.time() + 3.0
    while time.time() < deadline:
        seen.append(viewer.time)
        time.sleep(0.05)
    viewer.controls.toggle()
    assert max(seen) > 1.0 and viewer.controls.play.label == "Play"
    assert any(b < a for a, b in itertools.pairwise(seen)), "it loops back to 0"


def test_benchmark_folder_picks_participant_and_test(robot, tmp_path: Path) -> None:
    pytest.importorskip("viser")
    from eigenmotion.viewer.app import Viewer, ViewerOptions
    from eigenmotion.viz.scene_data import save_benchmark_paths
    from test_scene_data import _curves, _result

    rng = np.random.default_rng(4)
    results = [_result(p, lab, _curves(rng, ("EM", "MJ"))) for p in ("p1", "p2") for lab in "12"]
    save_benchmark_paths(tmp_path / "paths.npz", results, shown=("EM",))
    v = Viewer(load_content(tmp_path, robot), robot, ViewerOptions(port=0))
    try:
        c = v.controls
        assert v.motion_nodes is None and c.selected_test() == ("p1/r", "loto 1")
        assert c.time.max == pytest.approx(results[0].duration_s, abs=1e-3)
        assert c.methods["EM"].value and not c.methods["MJ"].value
        assert not any(h.visible for h in v.path_nodes.handles["MJ"])
        c.group.value = "p2/r"
        c.test.value = "loto 2"
        assert v.path_nodes.paths.title == "p2/r loto 2"
        c.time.value = 0.0
        human = results[3].curves.truth
        wrist = v.path_nodes.markers["human"][2][1]
        np.testing.assert_allclose(wrist.position, human["wrist"][0], atol=1e-6)
    finally:
        v.close()


# --- the page in a real browser ----------------------------------------------------------------

BROWSER_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def _wait(condition, timeout: float = 30.0, what: str = "") -> None:
    deadline = time.time() + timeout
    while not condition():
        if time.time() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


@pytest.mark.slow
def test_page_in_a_headless_browser(robot, viewer, tmp_path: Path) -> None:
    """The page loads, the browser holds the robot (its rendering changes when the robot is
    hidden), the time slider moved from the page poses the robot, and a screenshot is saved."""
    if not CHROMIUM.exists():
        pytest.skip(f"no browser at {CHROMIUM} (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    nodes = viewer.motion_nodes
    assert set(nodes.robot.frames) >= {"torso", "l_hand_link", "r_hand_link"}
    assert len(nodes.robot.shapes) == 9
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch_persistent_context(
            str(tmp_path / "profile"),  # a fresh --user-data-dir
            executable_path=str(CHROMIUM),
            args=BROWSER_FLAGS,
            headless=True,
            viewport={"width": 1100, "height": 700},
        )
        try:
            page = browser.new_page()
            page.goto(viewer.url)
            _wait(lambda: viewer.server.get_clients(), what="the page to connect")
            (client,) = viewer.server.get_clients().values()
            page.get_by_role("slider").first.wait_for(timeout=30_000)
            shown = client.get_render(240, 320, transport_format="png", timeout=30.0)
            viewer.controls.parts["robot"].value = False
            time.sleep(0.5)
            hidden = client.get_render(240, 320, transport_format="png", timeout=30.0)
            viewer.controls.parts["robot"].value = True
            diff = np.abs(shown[..., :3].astype(int) - hidden[..., :3].astype(int)).sum(axis=2)
            assert (diff > 30).sum() > 500, "the browser's scene shows the robot's shapes"
            start = np.array(nodes.robot.frames["l_hand_link"].position)
            slider = page.get_by_role("slider").first  # time (s)
            slider.focus()
            page.keyboard.press("End")
            _wait(lambda: viewer.time == pytest.approx(2.0, abs=1e-6), 10, "the slider's update")
            moved = np.array(nodes.robot.frames["l_hand_link"].position)
            assert np.linalg.norm(moved - start) > 0.05
            for button in page.locator("button.mantine-Notification-closeButton").all():
                button.click()
            time.sleep(1.0)
            shot = tmp_path / "viewer.png"
            page.screenshot(path=str(shot))
            assert shot.stat().st_size > 10_000
        finally:
            browser.close()


def test_mujoco_viewer_plays_q_in_the_task_scene(robot, trajectory: Path, monkeypatch) -> None:
    """With a display, ``--mujoco`` poses the task scene at q(t); the window is faked here."""
    import mujoco
    import mujoco.viewer

    from eigenmotion.viewer import mujoco_view

    frames: list[np.ndarray] = []

    class Window:
        def __init__(self, model, data) -> None:
            self.model, self.data = model, data

        def __enter__(self):
            return self

        def __exit__(self, *exc) -> None:
            pass

        def is_running(self) -> bool:
            return len(frames) < 5

        def sync(self) -> None:
            frames.append(self.data.qpos.copy())

    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(mujoco.viewer, "launch_passive", lambda m, d: Window(m, d))
    content = load_content(trajectory, robot)
    assert mujoco_view.view_in_mujoco(content, robot) == 0
    assert len(frames) == 5
    model = build_scene(robot)  # the same joints and ball as the viewer's scene
    adr = [model.jnt_qposadr[model.joint(j).id] for j in robot.joint_names]
    _, q = _motion_q(robot)
    lo, hi = q.min(axis=0) - 1e-9, q.max(axis=0) + 1e-9
    for qpos in frames:  # every frame is a pose of the motion (between its extremes)
        assert np.all((qpos[adr] >= lo) & (qpos[adr] <= hi))
    ball = model.jnt_qposadr[model.body("ball").jntadr[0]]
    np.testing.assert_allclose(frames[-1][ball : ball + 3], [0.4, 0.0, 0.2])
