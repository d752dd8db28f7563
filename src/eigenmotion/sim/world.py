"""The world of the task: the ball, the stand that carries it and the commanded squeeze radius.

One owner for what the targets, the plant and the success criteria must agree on: the plant
builds its scene from :attr:`TaskWorld.ball` and :attr:`TaskWorld.scene`, the task evaluates
drops against the same ball, and move targets are rebuilt for :attr:`TaskWorld.squeeze_radius`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from eigenmotion.errors import InputError
from eigenmotion.robot.scene import BallParams, SceneParams, support_height

#: The paper's commanded object radius r_o = 0.05 m on the 0.15 m ball (docs/method.md §8):
#: the hands are commanded 0.10 m inside the ball.
SQUEEZE_RADIUS = 0.05

#: Squeeze radius for the stiff hold gains (``sim.task.stiff_task_params``): r_o = 0.133 m,
#: 17 mm inside the 0.15 m ball.
STIFF_SQUEEZE_RADIUS = 0.133


@dataclass(frozen=True)
class TaskWorld:
    """The task's world.

    Attributes:
        ball: the ball (size, mass, friction, rest position on the stand).
        scene: the stand geometry and the physics options (time step, integrator, floor).
        squeeze_radius: commanded object radius r_o of the held ball, m (> 0).
    """

    ball: BallParams = field(default_factory=BallParams)
    scene: SceneParams = field(default_factory=SceneParams)
    squeeze_radius: float = SQUEEZE_RADIUS

    def __post_init__(self) -> None:
        if not self.squeeze_radius > 0:
            raise InputError(f"squeeze_radius must be > 0 m, got {self.squeeze_radius}")

    def stand_height(self) -> float:
        """z of the stand supports' centres, m (for plots and checks)."""
        return support_height(self.ball, self.scene)
