"""Compiled per-step arithmetic of the closed-loop task (:mod:`eigenmotion.sim.closed_loop`): the
commanded points of one step and the wrench fed back to the VDM while holding.

Both do on a handful of 3-vectors what NumPy does with a dozen small-array calls per step; the
operations (and their order) are those the closed-loop module documents.
"""

from __future__ import annotations

from eigenmotion.robot.tree import njit


@njit(cache=True)
def held_targets(base, follow, offset, hands, on_surface, u, shift, surface, out):
    """The commanded points ``out (P, 3)`` m of one step: the planned ``base (P, 3)``, the
    points ``follow`` moved by ``offset[:3]``, then the hand points ``hands (2, H)`` (left, right)
    moved along ±``u (3,)`` by ``surface`` m where ``on_surface (H,)`` and ``shift`` m elsewhere."""
    for j in range(base.shape[0]):
        for r in range(3):
            out[j, r] = base[j, r]
    for j in follow:
        for r in range(3):
            out[j, r] += offset[r]
    for h in range(hands.shape[1]):
        d = surface if on_surface[h] else shift
        left, right = hands[0, h], hands[1, h]
        for r in range(3):
            du = d * u[r]
            out[left, r] += du
            out[right, r] -= du


@njit(cache=True)
def fed_wrench(wrench, along, u, levers, share, tangential, out):
    """The wrench ``out (2, 6)`` fed back while holding (see
    :func:`eigenmotion.sim.closed_loop._fed_wrench`): each hand's normal force along ±``u``
    plus ``tangential`` × (the rest of its force + ``share`` N upward), the moment changed by
    lever × (the force added or removed). ``along (2,)``: each hand's force · ``u``, given as
    NumPy's ``wrench[:, :3] @ u`` (a loop would not reproduce its summation order)."""
    added = [0.0, 0.0, 0.0]
    for k in range(wrench.shape[0]):
        for r in range(3):
            force = (1.0 - tangential) * along[k] * u[r] + tangential * wrench[k, r]
            if r == 2:
                force += tangential * share
            added[r] = force - wrench[k, r]
            out[k, r] = force
        lx, ly, lz = levers[k, 0], levers[k, 1], levers[k, 2]
        out[k, 3] = wrench[k, 3] + (ly * added[2] - lz * added[1])
        out[k, 4] = wrench[k, 4] + (lz * added[0] - lx * added[2])
        out[k, 5] = wrench[k, 5] + (lx * added[1] - ly * added[0])
