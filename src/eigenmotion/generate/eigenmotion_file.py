"""The eigenmotion model file: save, load and the stored-model consistency check.

A model is one ``.npz`` (no pickle) with a JSON header; :func:`load_eigenmotion` checks the
arrays against the header (:mod:`eigenmotion.generate.model_file`) and then that the stored PCA
and regression inputs are those of the stored training values (:func:`check_saved`).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.generate.coupled import CoupledResidualModel, motion_inputs
from eigenmotion.generate.duration import DurationModel
from eigenmotion.generate.eigenmotion_options import (
    EigenMotionOptions,
    boundary_blend,
    boundary_features,
)
from eigenmotion.generate.model_file import check_eigenmotion, read_npz
from eigenmotion.generate.pca import ParameterPCA, fit_pca
from eigenmotion.generate.regression import KernelRidge

FORMAT_VERSION = 1
#: Options a file written before they existed was fitted with (their defaults then).
_BEFORE_OPTIONS = {"gp_shrinkage": "mean"}

#: The model class (:class:`~eigenmotion.generate.eigenmotion.EigenMotion`), passed in by it.
M = TypeVar("M")


def save_eigenmotion(model: Any, path: str | Path) -> Path:
    """Write the EigenMotion ``model`` to ``path`` (``.npz``, no pickle, JSON header).

    Returns the path.
    """
    path = Path(path)
    header = {
        "format": "eigenmotion.EigenMotion",
        "version": FORMAT_VERSION,
        "options": asdict(model.options),
        "parameter_names": list(model.parameter_names),
        "point_names": None if model.point_names is None else list(model.point_names),
        "labels": list(model.labels),
        "dataset": model.dataset,
        "duration_model": asdict(model.duration_model),
        "prior": None
        if model.prior is None
        else {
            "length_scale": model.prior.length_scale,
            "ridge": model.prior.ridge,
            "loo_error": model.prior.loo_error,
        },
        "coupled": None if model.coupled is None else model.coupled.header(),
    }
    arrays = {
        "header": np.array(json.dumps(header)),
        "values": model.values,
        "durations": model.durations,
        "pca_mean": model.pca.mean,
        "pca_components": model.pca.components,
        "pca_eigenvalues": model.pca.eigenvalues,
        "pca_scores": model.pca.scores,
        "pca_explained": model.pca.explained,
    }
    if model.prior is not None:
        arrays.update(
            prior_inputs=model.prior.inputs,
            prior_dual=model.prior.dual,
            prior_output_mean=model.prior.output_mean,
        )
    if model.coupled is not None:
        arrays.update(model.coupled.arrays("coupled_"))
    with path.open("wb") as fh:
        np.savez(fh, **arrays)
    return path


def load_eigenmotion(cls: type[M], path: str | Path) -> M:
    """Read a model of class ``cls`` (EigenMotion) written by :func:`save_eigenmotion`.

    Raises:
        DataFormatError: missing file, not an eigenmotion model, an unknown version, or
            arrays that do not match the header (see :mod:`eigenmotion.generate.model_file`).
    """
    path = Path(path)
    header, raw = read_npz(path, "eigenmotion.EigenMotion", FORMAT_VERSION)
    data = check_eigenmotion(path, header, raw)
    try:
        prior = None
        if header["prior"] is not None:
            prior = KernelRidge(
                inputs=data["prior_inputs"],
                dual=data["prior_dual"],
                output_mean=data["prior_output_mean"],
                **header["prior"],
            )
        pca = ParameterPCA(
            mean=data["pca_mean"],
            components=data["pca_components"],
            eigenvalues=data["pca_eigenvalues"],
            scores=data["pca_scores"],
            explained=data["pca_explained"],
        )
        points = header["point_names"]
        coupled = None
        if header.get("coupled") is not None:
            coupled = CoupledResidualModel.from_saved(header["coupled"], data, "coupled_")
        model = cls(  # type: ignore[call-arg]  (cls is EigenMotion)
            options=EigenMotionOptions(**{**_BEFORE_OPTIONS, **header["options"]}),
            parameter_names=tuple(header["parameter_names"]),
            point_names=None if points is None else tuple(points),
            values=data["values"],
            durations=data["durations"],
            labels=tuple(header["labels"]),
            pca=pca,
            prior=prior,
            duration_model=DurationModel(**header["duration_model"]),
            dataset=header["dataset"],
            coupled=coupled,
        )
    except (KeyError, TypeError, ValueError, InputError) as exc:
        raise DataFormatError(path, f"inconsistent eigenmotion model ({exc})") from None
    check_saved(model, path)
    return model


def check_saved(model: Any, path: Path) -> None:
    """The stored PCA and regression inputs of ``model`` must be those of its training values.

    Raises:
        DataFormatError: they are not (``path`` names the file).
    """
    v, opt = model.values, model.options
    data = (
        v - boundary_blend(v[:, 0], v[:, -1], v.shape[1]) if opt.representation == "residual" else v
    )
    fresh = fit_pca(data, opt.npc)
    scale = max(1.0, float(np.abs(data).max()))
    same = np.allclose(fresh.mean, model.pca.mean, rtol=1e-6, atol=1e-9 * scale) and np.allclose(
        fresh.eigenvalues, model.pca.eigenvalues, rtol=1e-5, atol=1e-12 * scale**2
    )
    if model.prior is not None:
        inputs = boundary_features(v[:, 0], v[:, -1], opt.condition_on)
        same = same and np.allclose(inputs, model.prior.inputs, rtol=1e-9, atol=1e-12 * scale)
    if model.coupled is not None:
        flat = v.reshape(v.shape[0], v.shape[1], -1)
        inputs = motion_inputs(flat[:, 0], flat[:, -1], model.coupled.gp.input_set)
        same = same and np.allclose(inputs, model.coupled.gp.inputs, rtol=1e-9, atol=1e-12 * scale)
    if not same:
        raise DataFormatError(
            path, "the stored PCA or regression does not match the stored training values"
        )
