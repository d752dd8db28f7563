"""Plant options: the joint servos' gains, physics substeps, wrist F/T compensation, bias and
noise, MuJoCo's friction cone (:class:`eigenmotion.sim.plant.Plant` uses them; docs/method.md
§7.6)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from eigenmotion.errors import InputError

#: Torque-noise lever of a scalar ``PlantParams.ft_noise``: σ_τ = σ_F × 0.04 m (the ratio of the
#: torque to force resolution of a small six-axis wrist sensor).
FT_NOISE_LEVER = 0.04


@dataclass(frozen=True)
class ServoGains:
    """Independent joint servo gains (docs/method.md §7 step 6).

    Attributes:
        k_p: position gain of every joint, N·m/rad; k_d: velocity gain, N·m·s/rad; ``None``
            (default): the robot config's per-joint gains.
        gravity_feedforward: add g(q) of the robot model.
        velocity_feedforward: add k_d q̇_d (track the set-point velocity, not only damp).
    """

    k_p: float | None = None
    k_d: float | None = None
    gravity_feedforward: bool = True
    velocity_feedforward: bool = True


@dataclass(frozen=True)
class PlantParams:
    """Plant options.

    Attributes:
        servo: joint servo gains.
        substeps: physics steps per control step, the servo command renewed before each; the
            scene's timestep times ``substeps`` is the control period (default 2 × 0.5 ms: the
            physics at 2 kHz under the 1 kHz controller, docs/method.md §7.6).
        ft_compensation: ``"dynamic"`` (hand weight + inertial wrench), ``"static"`` (weight
            only) or ``"none"``.
        sensor_bias: simulated constant offset ``(K, 6)`` added to the raw F/T readings (site
            frame), to exercise :meth:`Plant.tare`; zeros by default.
        ft_noise: standard deviation of the white noise on the raw F/T readings: one number σ
            (N on the three force axes, σ · :data:`FT_NOISE_LEVER` N·m on the torques) or six
            per-axis values (fx, fy, fz N, tx, ty, tz N·m); a fresh draw every physics step.
        ft_seed: seed of that noise.
        friction_cone, impratio: MuJoCo's friction cone (``"elliptic"`` or ``"pyramidal"``) and
            the ratio of frictional to normal constraint impedance. MuJoCo's defaults
            (pyramidal, 1) let a squeezed object creep down between the palms at a fraction
            of the friction limit; elliptic cones with impratio 10 (MuJoCo's advice for
            grasping) hold it until the friction limit.
        noslip_iterations: MuJoCo's no-slip solver iterations (0: off).
    """

    servo: ServoGains = field(default_factory=ServoGains)
    substeps: int = 2
    ft_compensation: str = "dynamic"
    sensor_bias: tuple[tuple[float, ...], ...] = ()
    ft_noise: float | tuple[float, ...] = 0.0
    ft_seed: int = 0
    friction_cone: str = "elliptic"
    impratio: float = 10.0
    noslip_iterations: int = 0

    def noise_sigma(self) -> np.ndarray:
        """Per-axis F/T noise σ ``(6,)`` (N, N·m)."""
        sigma = np.atleast_1d(np.asarray(self.ft_noise, dtype=float))
        if sigma.size == 1:
            sigma = np.concatenate([np.full(3, sigma[0]), np.full(3, sigma[0] * FT_NOISE_LEVER)])
        return sigma

    def __post_init__(self) -> None:
        if self.ft_compensation not in ("dynamic", "static", "none"):
            raise InputError(
                f"ft_compensation must be 'dynamic', 'static' or 'none', got "
                f"{self.ft_compensation!r}"
            )
        if self.substeps < 1:
            raise InputError("substeps must be >= 1")
        sigma = np.atleast_1d(np.asarray(self.ft_noise, dtype=float))
        if sigma.size not in (1, 6) or not np.all(np.isfinite(sigma)) or np.any(sigma < 0):
            raise InputError(f"ft_noise must be one σ >= 0 or six, got {self.ft_noise!r}")
