"""The viewer's controls (viser GUI): playback, what to show, and which test.

Playback: play / pause, a time slider (s), a speed factor and looping. Show: the robot's shapes,
its link frames, its points, their targets, the springs between them and the ball; one checkbox
per method of the paths (those not in the file's ``shown`` start hidden). Test (benchmark folders): a participant/arm and one of its tests.
"""

from __future__ import annotations

from typing import Any, Protocol

from eigenmotion.viewer.content import ViewContent
from eigenmotion.viewer.scene_nodes import MotionNodes, PathNodes


class Viewed(Protocol):
    """What the controls drive (:class:`~eigenmotion.viewer.app.Viewer`)."""

    server: Any
    content: ViewContent
    motion_nodes: MotionNodes | None
    path_nodes: PathNodes | None

    def duration(self) -> float: ...

    def set_time(self, t: float) -> None: ...

    def select_test(self, group: str | None, test: str | None) -> None: ...


TIME_STEP = 0.001
MOTION_PARTS = (
    ("robot", "robot", True),
    ("frames", "link frames", False),
    ("points", "robot points", True),
    ("targets", "targets", True),
    ("springs", "springs", True),
    ("ball", "ball", True),
)


class Controls:
    """GUI handles of one viewer.

    Attributes:
        time: the time slider, s. play: the play / pause button. speed: the speed slider.
        loop_box: the loop checkbox. parts: part -> checkbox. methods: method -> checkbox.
        group, test: the test dropdowns (``None`` without path sets).
        playing: whether playback runs.
    """

    def __init__(self, viewer: Viewed) -> None:
        self.viewer = viewer
        gui, content = viewer.server.gui, viewer.content
        self.playing = False
        gui.add_markdown(f"**eigenmotion** · {content.kind}  \n`{content.source.name}`")
        self.group = self.test = None
        if content.path_sets:
            self._add_test_pickers(content.kind == "benchmark")
        with gui.add_folder("Playback"):
            self.play = gui.add_button("Play", icon=_icon("PLAYER_PLAY"))
            self.time = gui.add_slider(
                "time (s)", 0.0, max(viewer.duration(), TIME_STEP), TIME_STEP, 0.0
            )
            self.speed = gui.add_slider("speed", 0.1, 4.0, 0.1, 1.0)
            self.loop_box = gui.add_checkbox("loop", True)
        self.play.on_click(lambda _e: self.toggle())
        self.time.on_update(lambda _e: viewer.set_time(self.time.value))
        self.parts = {}
        self.methods = {}
        if content.motion is not None:
            with gui.add_folder("Show"):
                for part, label, on in MOTION_PARTS:
                    if part == "ball" and content.motion.ball_position is None:
                        continue
                    box = gui.add_checkbox(label, on)
                    box.on_update(lambda _e, p=part, b=box: self._show_part(p, b.value))
                    self.parts[part] = box
        methods = _all_methods(content)
        shown = {m for g in content.path_sets.values() for ps in g.values() for m in ps.shown}
        with gui.add_folder(
            "Paths" if content.kind == "benchmark" else "Reaching test paths", visible=bool(methods)
        ):
            for method in methods:
                box = gui.add_checkbox(method, method in shown)
                box.on_update(lambda _e, m=method, b=box: self._show_method(m, b.value))
                self.methods[method] = box
        for part, box in self.parts.items():
            self._show_part(part, box.value)

    def _add_test_pickers(self, visible: bool) -> None:
        gui, sets = self.viewer.server.gui, self.viewer.content.path_sets
        groups = list(sets)
        with gui.add_folder("Test", visible=visible):
            self.group = gui.add_dropdown("participant", groups, initial_value=groups[0])
            tests = list(sets[groups[0]])
            self.test = gui.add_dropdown("test", tests, initial_value=tests[0])

        def on_group(_e: object) -> None:
            assert self.test is not None and self.group is not None
            tests = list(sets[self.group.value])
            self.test.options = tests
            if self.test.value not in tests:
                self.test.value = tests[0]  # its callback selects the test
            else:
                self.viewer.select_test(*self.selected_test())

        self.group.on_update(on_group)
        self.test.on_update(lambda _e: self.viewer.select_test(*self.selected_test()))

    def selected_test(self) -> tuple[str | None, str | None]:
        """The selected (group, test), or (None, None) without path sets."""
        if self.group is None or self.test is None:
            return None, None
        return self.group.value, self.test.value

    @property
    def speed_factor(self) -> float:
        return float(self.speed.value)

    @property
    def loop(self) -> bool:
        return bool(self.loop_box.value)

    def toggle(self) -> None:
        """Play or pause (from the start when paused at the end)."""
        self.playing = not self.playing
        if self.playing and self.time.value >= self.viewer.duration() - TIME_STEP:
            self.show_time(0.0)
        self.play.label = "Pause" if self.playing else "Play"
        self.play.icon = _icon("PLAYER_PAUSE" if self.playing else "PLAYER_PLAY")

    def show_time(self, t: float) -> None:
        """Move the time slider to ``t`` s (which poses the scene)."""
        self.time.value = min(max(round(t / TIME_STEP) * TIME_STEP, 0.0), self.time.max)

    def set_duration(self, duration: float) -> None:
        self.time.max = max(duration, TIME_STEP)
        if self.time.value > self.time.max:
            self.time.value = self.time.max

    def method_shown(self, method: str) -> bool:
        box = self.methods.get(method)
        return True if box is None else bool(box.value)

    def _show_part(self, part: str, visible: bool) -> None:
        if self.viewer.motion_nodes is not None:
            self.viewer.motion_nodes.show(part, visible)

    def _show_method(self, method: str, visible: bool) -> None:
        if self.viewer.path_nodes is not None:
            self.viewer.path_nodes.show(method, visible)


def _all_methods(content: ViewContent) -> list[str]:
    seen: dict[str, None] = {}
    for group in content.path_sets.values():
        for ps in group.values():
            seen.update(dict.fromkeys(ps.paths))
    return list(seen)


def _icon(name: str) -> object:
    import viser

    return getattr(viser.Icon, name)
