"""Goal-relevant training: generate from the ``k`` demonstrations nearest the goal (docs/method.md §4).

With ``EigenMotionOptions.neighbours = k`` each motion comes from a model fitted on the ``k``
training trials whose goals are nearest the requested goal (the paper's protocol uses 8). The
sub-models are fitted on demand and cached on the parent model.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from eigenmotion.generate.constraints import ConstraintSpec

#: Largest number of cached neighbour sub-models before the cache is cleared.
NEIGHBOUR_CACHE = 256


def neighbour_indices(train_goals: np.ndarray, g: np.ndarray, k: int) -> np.ndarray:
    """Indices ``(B, k)``, sorted, of the ``k`` rows of ``train_goals`` ``(N, D)`` nearest ``g`` ``(B, D)``."""
    d2 = ((g[:, None, :] - train_goals[None]) ** 2).sum(axis=-1)
    idx = np.argsort(d2, axis=1, kind="stable")[:, :k]
    return np.sort(idx, axis=1)


def neighbour_model(model: Any, idx: tuple[int, ...]) -> Any:
    """The model of ``model``'s class fitted on the training trials ``idx`` (cached on ``model``)."""
    key = ("neighbours", idx)
    sub_model = model._cache.get(key)
    if sub_model is None:
        sub = np.asarray(idx)
        sub_model = type(model)._fit_values(
            model.values[sub],
            model.durations[sub],
            model.parameter_names,
            model.point_names,
            tuple(model.labels[i] for i in sub),
            model.dataset,
            replace(model.options, neighbours=None),
        )
        if sum(1 for k in model._cache if k[0] == "neighbours") >= NEIGHBOUR_CACHE:
            for k in [k for k in model._cache if k[0] == "neighbours"]:
                del model._cache[k]
        model._cache[key] = sub_model
    return sub_model


def generate_neighbours(
    model: Any,
    s: np.ndarray,
    g: np.ndarray,
    weighting: str,
    spec: ConstraintSpec,
    via: np.ndarray | None,
) -> np.ndarray:
    """Motions ``(B, f, D)`` for flat ``(B, D)`` boundaries, each from its neighbours' model."""
    idx = neighbour_indices(model.values[:, -1], g, int(model.options.neighbours or 0))
    out = np.empty((s.shape[0], model.n_frames, model.n_parameters))
    groups, inverse = np.unique(idx, axis=0, return_inverse=True)
    for j, row in enumerate(groups):
        rows = np.flatnonzero(inverse.reshape(-1) == j)
        sub_model = neighbour_model(model, tuple(int(i) for i in row))
        out[rows] = sub_model._generate_flat(
            s[rows], g[rows], weighting, spec, None if via is None else via[rows]
        )
    return out
