"""The world of the task: the ball, the stand that carries it and the commanded squeeze radius.

One owner for what the targets, the plant and the success criteria must agree on: the plant
builds its scene from :attr:`TaskWorld.ball` and :attr:`TaskWorld.scene`, the task evaluates
drops against the same ball, and move targets are rebuilt for :attr:`TaskWorld.squeeze_radius`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from eigenmotion import validate
from eigenmotion.robot.model import RobotModel
from eigenmotion.robot.scene import BallParams, SceneParams, placed, support_height

#: The paper's commanded object radius r_o = 0.05 m on the 0.15 m ball (docs/method.md §8):
#: the hands are commanded 0.10 m inside the ball.
SQUEEZE_RADIUS = 0.05

#: Commanded penetration R − r_o of the paper's squeeze (0.10 m): the default r_o for another
#: ball size (:func:`squeeze_radius_for`).
SQUEEZE_DEPTH = 0.10


def squeeze_radius_for(ball: BallParams) -> float:
    """The default commanded radius r_o for ``ball``: the paper's penetration
    :data:`SQUEEZE_DEPTH` (r_o = 0.05 m on the 0.15 m ball), but at least a fifth of the radius
    (the object frame needs the two hands apart)."""
    return max(ball.radius - SQUEEZE_DEPTH, 0.2 * ball.radius)


#: Squeeze radius for the stiff hold gains (``sim.task.stiff_task_params``): r_o = 0.133 m,
#: 17 mm inside the 0.15 m ball.
STIFF_SQUEEZE_RADIUS = 0.133


@dataclass(frozen=True)
class TaskWorld:
    """The task's world.

    Attributes:
        ball: the ball (size, mass, friction, rest position on the stand; ``position`` ``None``:
            placed from the robot's reach, see :meth:`for_robot`).
        scene: the stand geometry and the physics options (time step, integrator, floor).
        squeeze_radius: commanded object radius r_o of the held ball, m (> 0); ``None``:
            :func:`squeeze_radius_for` the ball (:data:`SQUEEZE_RADIUS` on the default ball).
    """

    ball: BallParams = field(default_factory=BallParams)
    scene: SceneParams = field(default_factory=SceneParams)
    squeeze_radius: float | None = None

    def __post_init__(self) -> None:
        if self.squeeze_radius is not None:
            validate.positive(self.squeeze_radius, "squeeze_radius (m)", 5.0)

    def for_robot(self, robot: RobotModel) -> TaskWorld:
        """This world with what it leaves open filled in for ``robot``: the ball position (and
        radius) and the floor from the robot config's placement (:func:`robot.scene.placed`), the
        squeeze radius from the ball."""
        ball, scene = placed(robot, self.ball, self.scene)
        r_o = self.squeeze_radius if self.squeeze_radius is not None else squeeze_radius_for(ball)
        return replace(self, ball=ball, scene=scene, squeeze_radius=r_o)

    def stand_height(self) -> float:
        """z of the stand supports' centres, m (for plots and checks)."""
        return support_height(self.ball, self.scene)
