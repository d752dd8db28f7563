"""Reading model files safely: ``.npz`` archives of float arrays plus a JSON header.

Everything is checked before use (:func:`read_npz`, :func:`check_eigenmotion`): the archive itself
(an empty file, a plain ``.npy``, truncations and flipped bytes), its uncompressed size (a zip
bomb: at most :func:`~eigenmotion.io._common.max_file_bytes` and at most
:data:`MAX_EXPANSION` times the file plus 64 MB), the header (an object with the right format
name and an integer version), and every array's dtype, shape and finiteness against the header.
Any problem is a :class:`~eigenmotion.errors.DataFormatError` naming the file.
"""

from __future__ import annotations

import json
import math
import numbers
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import DataFormatError
from eigenmotion.validate import MAX_COORDINATE, MAX_DURATION

#: Largest ratio of uncompressed to file size accepted (``np.savez`` files are about 1).
MAX_EXPANSION = 20
_SLACK = 64 << 20


def _limit_bytes() -> int:
    from eigenmotion.io._common import max_file_bytes

    return max_file_bytes()


def read_npz(path: str | Path, expected_format: str, version: int) -> tuple[dict, dict]:
    """The JSON header and the arrays of a model file, checked as an archive.

    Args:
        path: the ``.npz`` file.
        expected_format: the header's ``"format"`` value, e.g. ``"eigenmotion.EigenMotion"``.
        version: the format version this library reads.
    Returns:
        ``(header, arrays)``: the header object and ``name -> ndarray`` (the header excluded).
    Raises:
        DataFormatError: see the module docstring.
    """
    p = Path(path)
    try:
        size = p.stat().st_size
    except OSError:
        raise DataFormatError(p, "no such file") from None
    if not p.is_file():
        raise DataFormatError(p, "not a file")
    if size == 0:
        raise DataFormatError(p, "empty file")
    with p.open("rb") as fh:
        magic = fh.read(6)
    if magic == b"\x93NUMPY":
        raise DataFormatError(p, "a single .npy array, not an .npz model")
    try:
        with zipfile.ZipFile(p) as zf:
            infos = zf.infolist()
            total = sum(i.file_size for i in infos)
            limit = min(_limit_bytes(), MAX_EXPANSION * size + _SLACK)
            if total > limit:
                raise DataFormatError(
                    p, f"unpacks to {total / 1e6:.0f} MB, more than {limit / 1e6:.0f} MB allowed"
                )
            names = [i.filename for i in infos]
            if len(set(names)) != len(names) or not all(n.endswith(".npy") for n in names):
                raise DataFormatError(p, "not an .npz model (unexpected or repeated entries)")
            arrays = {}
            for name in names:
                with zf.open(name) as member:
                    arrays[name[:-4]] = np.lib.format.read_array(member, allow_pickle=False)
    except DataFormatError:
        raise
    except Exception as err:  # BadZipFile, zlib.error, EOFError, ValueError (pickle) ...
        reason = str(err).splitlines()[0][:80] if str(err).strip() else type(err).__name__
        raise DataFormatError(p, f"not a readable .npz model ({reason})") from None
    header = _header(p, arrays.pop("header", None), expected_format, version)
    return header, arrays


def _header(path: Path, raw: np.ndarray | None, expected_format: str, version: int) -> dict:
    if raw is None or raw.dtype.kind != "U" or raw.shape != ():
        raise DataFormatError(path, "no JSON header: not an eigenmotion model")
    try:
        header = json.loads(str(raw))
    except (json.JSONDecodeError, RecursionError):
        raise DataFormatError(path, "the header is not valid JSON") from None
    if not isinstance(header, dict):
        kind = {list: "array", str: "string", bool: "boolean", type(None): "null"}.get(
            type(header), "number"
        )
        raise DataFormatError(path, f"the header is a JSON {kind}, expected an object")
    if header.get("format") != expected_format:
        shown = str(header.get("format"))[:60]
        raise DataFormatError(path, f"not an {expected_format} model (format {shown!r})")
    found = header.get("version")
    if isinstance(found, bool) or not isinstance(found, int):
        raise DataFormatError(
            path,
            f"model format version {str(found)[:20]!r} is a {type(found).__name__}, expected "
            f"the integer {version}",
        )
    if found != version:
        raise DataFormatError(path, f"model format version {found}, this library reads {version}")
    return header


# ---------------------------------------------------------------------------------------------
# Field checks


def _array(
    path: Path,
    arrays: Mapping[str, np.ndarray],
    name: str,
    shape: Sequence[int | None],
    limit: float | None = None,
) -> np.ndarray:
    a = arrays.get(name)
    if a is None:
        raise DataFormatError(path, f"incomplete model: no array {name!r}")
    if a.dtype.kind != "f":
        raise DataFormatError(path, f"array {name!r} has dtype {a.dtype}, expected floats")
    if a.ndim != len(shape) or any(
        w is not None and w != n for w, n in zip(shape, a.shape, strict=True)
    ):
        want = "(" + ", ".join("n" if w is None else str(w) for w in shape) + ")"
        raise DataFormatError(path, f"array {name!r} has shape {a.shape}, expected {want}")
    if not np.isfinite(a).all():
        raise DataFormatError(path, f"array {name!r} has non-finite values")
    if limit is not None and a.size and np.abs(a).max() > limit:
        raise DataFormatError(path, f"array {name!r} has values beyond {limit:g}")
    return a.astype(float, copy=False)


def _real(
    path: Path, value: Any, name: str, low: float, high: float, open_low: bool = False
) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise DataFormatError(path, f"header {name} is {str(value)[:30]!r}, expected a number")
    try:
        x = float(value)
    except OverflowError:
        raise DataFormatError(path, f"header {name} is out of range") from None
    if not math.isfinite(x) or x < low or x > high or (open_low and x == low):
        raise DataFormatError(path, f"header {name} = {x:g} is out of range")
    return x


def _strings(path: Path, value: Any, name: str, n: int | None = None) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise DataFormatError(path, f"header {name} must be a list of strings")
    if n is not None and len(value) != n:
        raise DataFormatError(path, f"header {name} has {len(value)} entries, the arrays {n}")
    return value


def check_eigenmotion(path: str | Path, header: dict, arrays: Mapping[str, np.ndarray]) -> dict:
    """Check an EigenMotion file's header and arrays against each other.

    Returns:
        The checked arrays (float64), ready for the model's constructor.
    Raises:
        DataFormatError: the first inconsistency (names the field).
    """
    p = Path(path)
    options = header.get("options")
    if not isinstance(options, dict):
        raise DataFormatError(p, "header options must be an object")
    npc = options.get("npc")
    if isinstance(npc, bool) or not isinstance(npc, int) or not 1 <= npc <= 10_000:
        raise DataFormatError(p, f"header options.npc is {str(npc)[:20]!r}, expected 1..10000")
    values = arrays.get("values")
    if values is None or values.ndim != 3 or min(values.shape) < 1:
        raise DataFormatError(p, "array 'values' must be (N, f, D) with N, f, D >= 1")
    n, f, d = values.shape
    if f < 4:
        raise DataFormatError(p, f"array 'values' has {f} frames, at least 4 are needed")
    _strings(p, header.get("parameter_names"), "parameter_names", d)
    points = header.get("point_names")
    if points is not None:
        points = _strings(p, points, "point_names", d // 3)
        if 3 * len(points) != d or len(set(points)) != len(points):
            raise DataFormatError(p, "header point_names do not match the parameters")
    _strings(p, header.get("labels"), "labels", n)
    if not isinstance(header.get("dataset", ""), str):
        raise DataFormatError(p, "header dataset must be a string")
    neighbours = options.get("neighbours")
    if neighbours is not None and (
        isinstance(neighbours, bool) or not isinstance(neighbours, int) or not npc < neighbours <= n
    ):
        raise DataFormatError(p, f"header options.neighbours {str(neighbours)[:20]!r} is invalid")
    if n - 1 < npc:
        raise DataFormatError(p, f"{n} trials cannot carry npc={npc} components")
    big = MAX_COORDINATE if points is not None else 1e9
    out = {
        "values": _array(p, arrays, "values", (n, f, d), big),
        "durations": _array(p, arrays, "durations", (n,), MAX_DURATION),
        "pca_mean": _array(p, arrays, "pca_mean", (f, d), 4 * big),
        "pca_components": _array(p, arrays, "pca_components", (d, f, npc), 1.0 + 1e-6),
        "pca_eigenvalues": _array(p, arrays, "pca_eigenvalues", (d, npc), 1e18),
        "pca_scores": _array(p, arrays, "pca_scores", (n, d, npc), 1e9),
        "pca_explained": _array(p, arrays, "pca_explained", (d,), 1.0 + 1e-9),
    }
    if (out["durations"] <= 0).any():
        raise DataFormatError(p, "array 'durations' must be > 0 s")
    if (out["pca_eigenvalues"] < 0).any() or (out["pca_explained"] < 0).any():
        raise DataFormatError(p, "PCA eigenvalues and explained fractions must be >= 0")
    _check_duration_model(p, header.get("duration_model"))
    prior = header.get("prior")
    if prior is not None:
        if not isinstance(prior, dict):
            raise DataFormatError(p, "header prior must be an object or null")
        q = d if options.get("condition_on") == "goal" else 2 * d
        out["prior_inputs"] = _array(p, arrays, "prior_inputs", (n, q), big)
        out["prior_dual"] = _array(p, arrays, "prior_dual", (n, d * npc), 1e12)
        out["prior_output_mean"] = _array(p, arrays, "prior_output_mean", (d * npc,), 1e12)
        _real(p, prior.get("length_scale"), "prior.length_scale", 0.0, 1e6, open_low=True)
        _real(p, prior.get("ridge"), "prior.ridge", 0.0, 1e12)
        _real(p, prior.get("loo_error"), "prior.loo_error", 0.0, math.inf)
        if prior["length_scale"] < 1e-9:
            raise DataFormatError(p, "header prior.length_scale is too small")
    elif options.get("conditioning", "kernel") == "kernel":
        raise DataFormatError(p, "header prior is missing for a kernel-conditioned model")
    coupled = header.get("coupled")
    if coupled is not None:
        out.update(_check_coupled(p, coupled, arrays, n, f, d, big))
    elif options.get("conditioning") == "coupled" and options.get("neighbours") is None:
        raise DataFormatError(p, "header coupled is missing for a coupled-conditioned model")
    unknown = set(arrays) - set(out)
    if unknown:
        raise DataFormatError(p, f"unexpected array(s) {sorted(unknown)[:5]}")
    return out


def _check_coupled(
    p: Path, header: Any, arrays: Mapping[str, np.ndarray], n: int, f: int, d: int, big: float
) -> dict[str, np.ndarray]:
    """The coupled residual model's header and arrays (prefix ``coupled_``) against the model's
    ``n`` trials, ``f`` frames and ``d`` parameters."""
    if not isinstance(header, dict):
        raise DataFormatError(p, "header coupled must be an object or null")
    if header.get("n_frames") != f or header.get("n_parameters") != d:
        raise DataFormatError(p, "header coupled.n_frames / n_parameters do not match 'values'")
    q = {"goal": d, "boundary": 2 * d}.get(header.get("input_set"))
    if q is None:
        raise DataFormatError(p, "header coupled.input_set must be 'goal' or 'boundary'")
    for key in ("length_scale", "broad_length_scale", "noise", "min_distance"):
        _real(p, header.get(key), f"coupled.{key}", 0.0, 1e12)
    for key in ("broad_weight", "shrinkage", "loo_error", "prior_error", "variance_floor"):
        _real(p, header.get(key), f"coupled.{key}", -1.0, math.inf)
    for key in ("variance_slope", "min_variance_factor"):
        _real(p, header.get(key), f"coupled.{key}", 0.0, 1e12)
    for key in ("kernel_weights", "linear_weights"):
        weights = header.get(key, [])
        if not isinstance(weights, list) or len(weights) not in (0, d):
            raise DataFormatError(p, f"header coupled.{key} must be a list of {d} numbers")
        for i, wt in enumerate(weights):
            _real(p, wt, f"coupled.{key}[{i}]", 0.0, 1.0)
    linear = {}
    if header.get("linear_weights"):
        _real(p, header.get("linear_ridge"), "coupled.linear_ridge", 0.0, 1e12)
        centre = arrays.get("coupled_linear_centre")
        q_lin = centre.shape[0] if centre is not None and centre.ndim == 1 else 0
        if q_lin not in (d, 2 * d):
            raise DataFormatError(p, f"array 'coupled_linear_centre' must be ({d},) or ({2 * d},)")
        linear = {
            "coupled_linear_centre": _array(p, arrays, "coupled_linear_centre", (q_lin,), big),
            "coupled_linear_scale": _array(p, arrays, "coupled_linear_scale", (q_lin,), big),
            "coupled_linear_coef": _array(
                p, arrays, "coupled_linear_coef", (q_lin + 1, f * d), 1e12
            ),
        }
        if (linear["coupled_linear_scale"] <= 0).any():
            raise DataFormatError(p, "array 'coupled_linear_scale' must be > 0")
    if "trust_scale" in header:
        _real(p, header["trust_scale"], "coupled.trust_scale", 0.0, 1e12, True)
    if "linear_trust_scale" in header:
        _real(p, header["linear_trust_scale"], "coupled.linear_trust_scale", 0.0, 1e12)
    if "reach_scale" in header:
        _real(p, header["reach_scale"], "coupled.reach_scale", 0.0, 1e12)
    local = _local_arrays(p, header, arrays, n, d, big)
    local.update(_interior_arrays(p, header, arrays, d, big))
    rank = header.get("rank")
    if isinstance(rank, bool) or not isinstance(rank, int) or not 0 <= rank <= f * d:
        raise DataFormatError(p, f"header coupled.rank {str(rank)[:20]!r} is invalid")
    dual = arrays.get("coupled_dual")
    m = dual.shape[-1] if dual is not None and dual.ndim == 2 else f * d
    levels = arrays.get("coupled_levels")
    k = levels.shape[0] if levels is not None and levels.ndim == 1 else 0
    out = {
        "coupled_inputs": _array(p, arrays, "coupled_inputs", (n, q), big),
        "coupled_dual": _array(p, arrays, "coupled_dual", (n, m), 1e12),
        "coupled_precision": _array(p, arrays, "coupled_precision", (n, n), 1e15),
        "coupled_output_scale": _array(p, arrays, "coupled_output_scale", (m,), 1e12),
        "coupled_levels": _array(p, arrays, "coupled_levels", (k,), 1.0),
        "coupled_radii": _array(p, arrays, "coupled_radii", (k,), 1e6),
        "coupled_output_mean": _array(p, arrays, "coupled_output_mean", (m,), 1e12),
    }
    if (out["coupled_output_scale"] < 0).any() or (out["coupled_radii"] < 0).any():
        raise DataFormatError(p, "coupled output scales and band radii must be >= 0")
    out.update(linear)
    out.update(local)
    return out


def _local_arrays(
    p: Path, header: dict[str, Any], arrays: Mapping[str, np.ndarray], n: int, d: int, big: float
) -> dict[str, np.ndarray]:
    """The local blend choice's arrays (prefix ``coupled_local_``), if the header has one."""
    locality = header.get("local_locality")
    if locality is None:
        return {}
    _real(p, locality, "coupled.local_locality", 0.0, 1e12, True)
    group = header.get("local_group_size")
    if isinstance(group, bool) or not isinstance(group, int) or group < 1 or d % group:
        raise DataFormatError(p, f"header coupled.local_group_size must divide {d}")
    g = _dim(arrays, "coupled_local_errors", 3, 1)
    k = _dim(arrays, "coupled_local_grid", 2, 1)
    q = _dim(arrays, "coupled_local_inputs", 2, 1)
    if g == 0 or k == 0 or q not in (d, 2 * d):
        raise DataFormatError(p, "arrays 'coupled_local_*' have the wrong shapes")
    out = {
        "coupled_local_inputs": _array(p, arrays, "coupled_local_inputs", (n, q), big),
        "coupled_local_errors": _array(p, arrays, "coupled_local_errors", (n, g, d // group), 1e12),
        "coupled_local_grid": _array(p, arrays, "coupled_local_grid", (g, k), 1.0),
    }
    if (out["coupled_local_grid"] < 0).any() or (out["coupled_local_errors"] < 0).any():
        raise DataFormatError(
            p, "arrays 'coupled_local_grid' and 'coupled_local_errors' must be >= 0"
        )
    return out


def _dim(arrays: Mapping[str, np.ndarray], name: str, ndim: int, axis: int) -> int:
    """The length of axis ``axis`` of array ``name`` if it has ``ndim`` dimensions, else 0."""
    a = arrays.get(name)
    return int(a.shape[axis]) if a is not None and a.ndim == ndim else 0


def _interior_arrays(
    p: Path, header: dict[str, Any], arrays: Mapping[str, np.ndarray], d: int, big: float
) -> dict[str, np.ndarray]:
    """The interior blend choice's arrays (prefix ``coupled_interior_``), if the header has one."""
    depth = header.get("interior_min_depth")
    if depth is None:
        return {}
    if header.get("local_locality") is not None:
        raise DataFormatError(p, "header coupled has both a local and an interior blend choice")
    _real(p, depth, "coupled.interior_min_depth", 0.0, big)
    k = _dim(arrays, "coupled_interior_choices", 3, 1)
    a = _dim(arrays, "coupled_interior_axes", 2, 0)
    f = _dim(arrays, "coupled_interior_facets", 2, 0)
    if not 1 <= k <= 2 or not 1 <= a <= 3 or f < 2:
        raise DataFormatError(p, "arrays 'coupled_interior_*' have the wrong shapes")
    out = {
        "coupled_interior_choices": _array(p, arrays, "coupled_interior_choices", (2, k, d), 1.0),
        "coupled_interior_centre": _array(p, arrays, "coupled_interior_centre", (d,), big),
        "coupled_interior_axes": _array(p, arrays, "coupled_interior_axes", (a, d), 1.0 + 1e-9),
        "coupled_interior_facets": _array(p, arrays, "coupled_interior_facets", (f, a + 1), big),
    }
    c = out["coupled_interior_choices"]
    if (c < 0).any() or (c.sum(axis=1) > 1.0 + 1e-9).any():
        raise DataFormatError(p, "array 'coupled_interior_choices' must be >= 0, summing to <= 1")
    for i, key in enumerate(("kernel_weights", "linear_weights")):
        marks = np.asarray(header.get(key) or [0.0] * d, dtype=float) > 0  # checked above
        if (i == 1 and marks.any() and k != 2) or (i < k and (c[:, i][:, ~marks] != 0).any()):
            raise DataFormatError(
                p, f"array 'coupled_interior_choices' does not match header coupled.{key}"
            )
    return out


def _check_duration_model(path: Path, model: Any) -> None:
    if not isinstance(model, dict):
        raise DataFormatError(path, "header duration_model must be an object")
    lo = _real(
        path, model.get("min_duration"), "duration_model.min_duration", 0.0, MAX_DURATION, True
    )
    hi = _real(path, model.get("max_duration"), "duration_model.max_duration", lo, MAX_DURATION)
    _real(path, model.get("intercept"), "duration_model.intercept", -MAX_DURATION, MAX_DURATION)
    _real(path, model.get("slope"), "duration_model.slope", -1e9, 1e9)
    if hi < lo:
        raise DataFormatError(path, "duration_model.max_duration < min_duration")


__all__ = ["MAX_EXPANSION", "check_eigenmotion", "read_npz"]
