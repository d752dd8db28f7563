"""The plant's arrays for a compiled control step as one :class:`~eigenmotion.sim.array_table.
ArrayTable`: its kernel inputs (:attr:`Plant.servo_inputs
<eigenmotion.sim.plant.Plant.servo_inputs>`), MuJoCo's sensor data and the physics step's inputs
(:attr:`Plant.physics_inputs <eigenmotion.sim.plant.Plant.physics_inputs>`), viewed again by
:func:`plant_views` (the arrays the plant's kernels take, unchanged).
"""

from __future__ import annotations

from eigenmotion.robot.tree import njit
from eigenmotion.sim.array_table import ArrayTable, f64, i64, ints
from eigenmotion.sim.plant import Plant

#: The rows of :func:`plant_table`: fdata, idata, mdata, qpos, qvel, ctrl, qfrc_applied,
#: sensordata, the three addresses of the physics step, its contact index, qacc, grip window.
LAYOUT = "f1 i1 f1 f1 f1 f1 f1 f1 n i1 f1 f1"


def plant_table(plant: Plant) -> ArrayTable:
    """The table of ``plant``'s arrays (:data:`LAYOUT`)."""
    fdata, idata, mdata, mj = plant.servo_inputs
    function, model, data, index, qacc, sensordata, grip = plant.physics_inputs
    entries = [fdata, idata, mdata, *mj, sensordata, (function, model, data), index, qacc, grip]
    return ArrayTable(entries, LAYOUT)


@njit(cache=True)
def plant_views(table):
    """``(servo inputs, sensordata, physics inputs)`` of a :func:`plant_table` table, as
    :attr:`Plant.servo_inputs <eigenmotion.sim.plant.Plant.servo_inputs>`, :attr:`Plant.sensor_data
    <eigenmotion.sim.plant.Plant.sensor_data>` and :attr:`Plant.physics_inputs
    <eigenmotion.sim.plant.Plant.physics_inputs>`."""
    mj = (f64(table, 3), f64(table, 4), f64(table, 5), f64(table, 6))
    servo = (f64(table, 0), i64(table, 1), f64(table, 2), mj)
    sensordata = f64(table, 7)
    function, model, data = ints(table, 8)
    physics = (function, model, data, i64(table, 9), f64(table, 10), sensordata, f64(table, 11))
    return servo, sensordata, physics
