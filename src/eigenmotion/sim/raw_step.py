"""MuJoCo's ``mj_step`` called from compiled code: the plant's physics step inside the control
step's compiled call (:mod:`eigenmotion.sim.control_step`, :mod:`eigenmotion.sim.closed_loop`).

The physics step needs no Python: :func:`physics_step` calls the C function ``mj_step`` of the
MuJoCo library the ``mujoco`` package has loaded (its address from :func:`mj_step_address`; the
same states bit for bit as ``mujoco.mj_step``) on the model and data addresses, then copies the
measured accelerations and sums the palm forces from the scene's palm contact sensors
(:func:`~eigenmotion.sim.contact_kernel.sensed_after_step`). Where the library is not found or
cannot be loaded (another platform, another packaging of ``mujoco``), the address is 0 and the
caller takes the Python ``mujoco.mj_step``.

Fatal errors: ``mujoco.mj_step`` turns a MuJoCo error (``mju_error``) into a Python
exception; in a raw call it ends the process instead. For the task's scenes the only error
``mj_step`` can raise is its stack running out of the preallocated arena: a non-finite state,
too many contacts or constraints are warnings that MuJoCo handles itself, in the same way on
both paths (a NaN velocity: the same warning and reset). The arena is sized by MuJoCo's
compiler (14.7 MB for the default robot's scene), of which a whole task uses 28 kB
(``MjData.maxuse_arena``; 5 contacts, 20 constraint rows at most).

Caching: the address is an argument of the compiled code, not a global of it, so
``cache=True`` keeps the compiled kernels across processes.
"""

from __future__ import annotations

import ctypes
import functools
import os
from pathlib import Path

import mujoco
import numpy as np

from eigenmotion.robot.scene import PALM_CONTACT_SLOTS, palm_contact_sensor_name
from eigenmotion.robot.tree import njit
from eigenmotion.sim.contact_kernel import sensed_after_step, sensor_index

try:  # pragma: no cover - exercised by the environment, not by a test
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic

    @intrinsic
    def _call(typingctx, function, model, data):
        """``function(model, data)``: a ``void (*)(const mjModel*, mjData*)`` at the address
        ``function`` (all three integers)."""
        if not all(isinstance(a, types.Integer) for a in (function, model, data)):
            return None

        def codegen(context, builder, signature, args):
            pointer = ir.IntType(8).as_pointer()
            kind = ir.FunctionType(ir.VoidType(), [pointer, pointer])
            f, m, d = args
            callee = builder.inttoptr(f, kind.as_pointer())
            builder.call(callee, [builder.inttoptr(m, pointer), builder.inttoptr(d, pointer)])
            return context.get_dummy_value()

        return types.void(function, model, data), codegen

except ImportError:  # pragma: no cover
    _call = None

#: Name patterns of the MuJoCo shared library in the ``mujoco`` package directory.
_LIBRARY_PATTERNS = ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")


def library_path(directory: Path | None = None) -> Path | None:
    """The MuJoCo shared library in ``directory`` (default the ``mujoco`` package's), or
    ``None``."""
    directory = Path(mujoco.__file__).parent if directory is None else directory
    for pattern in _LIBRARY_PATTERNS:
        found = sorted(directory.glob(pattern))
        if found:
            return found[0]
    return None


def _address(path: Path | None) -> int:
    """The address of ``mj_step`` in the library at ``path`` if that library is the one the
    process has loaded and its version is the ``mujoco`` package's; 0 otherwise."""
    if path is None or _call is None:
        return 0
    mode = getattr(os, "RTLD_NOLOAD", 0) | ctypes.RTLD_LOCAL  # only an already loaded library
    try:
        lib = ctypes.CDLL(str(path), mode=mode)
        lib.mj_versionString.restype = ctypes.c_char_p
        if lib.mj_versionString().decode() != mujoco.mj_versionString():
            return 0
        return int(ctypes.cast(lib.mj_step, ctypes.c_void_p).value or 0)
    except (OSError, AttributeError):
        return 0


@functools.cache
def mj_step_address() -> int:
    """The address of MuJoCo's C ``mj_step`` for :func:`physics_step`, or 0 (not found, not
    loadable, or numba missing: take ``mujoco.mj_step``)."""
    return _address(library_path())


@njit(cache=True)
def physics_step(physics, mdata):
    """One ``mj_step`` and the plant's bookkeeping after it (see
    :meth:`eigenmotion.sim.plant.Plant.physics_step`); returns 0, or 1 when the palm contact
    sensors missed contacts (the caller then reads MuJoCo's contact arrays), or 2 when the raw
    step is unavailable (nothing done).

    ``physics = (mj_step address, model address, data address, index, qacc, sensordata,
    grip)`` (:attr:`Plant.physics_inputs <eigenmotion.sim.plant.Plant.physics_inputs>`);
    ``mdata``: the plant kernels' buffer (its measured accelerations are written).
    """
    function, model, data, index, qacc, sensordata, grip = physics
    if function == 0:
        return 2
    _call(function, model, data)
    nv = index[1]
    accel = mdata[2 * nv : 3 * nv]
    return 0 if sensed_after_step(index, qacc, accel, sensordata, grip) else 1


def physics_inputs(
    model: mujoco.MjModel, data: mujoco.MjData, sides, vadr: np.ndarray, grip: np.ndarray
) -> tuple:
    """The ``physics`` tuple :func:`physics_step` takes for the plant's ``model`` and ``data``:
    its hands ``sides`` (their palm contact sensors), the robot's dof addresses ``vadr (nv,)``
    and the grip window ``grip (2K + 1,)`` (address 0, the Python step, when the raw step is
    not available or the scene lacks the sensors)."""
    kind = mujoco.mjtObj.mjOBJ_SENSOR
    ids = [mujoco.mj_name2id(model, kind, palm_contact_sensor_name(s)) for s in sides]
    adr = [int(model.sensor_adr[i]) for i in ids]
    index = sensor_index(len(vadr), PALM_CONTACT_SLOTS, adr, vadr)
    function = mj_step_address() if min(ids, default=0) >= 0 else 0
    return (
        function, int(model._address), int(data._address), index, data.qacc, data.sensordata,
        grip,
    )  # fmt: skip
