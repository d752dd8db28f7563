"""Tampered model files: every one loads into a working model or raises one DataFormatError.

Cases: byte-level mutations drawn by hypothesis (truncation, flips, random bytes) and content
tampering (headers that are not objects, versions of the wrong type, wrong or missing fields,
every array with a wrong shape, dtype, NaN / inf / huge values, missing or extra arrays, a plain
``.npy``, an empty file, a zip bomb). Each case runs in the fuzz worker's child process; a loaded
model must generate a finite motion (see ``fuzz_worker.check_model``).
"""

from __future__ import annotations

import io
import itertools
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings

from eigenmotion import synthetic
from eigenmotion.errors import DataFormatError
from eigenmotion.generate import EigenMotion
from fuzz_tools import Mutation, judge, mutations

_counter = itertools.count()


@pytest.fixture(scope="module", params=["coupled", "kernel"])
def model_file(request, tmp_path_factory) -> Path:
    """A saved model of each conditioning that stores extra parts (the coupled GP, the kernel
    ridge prior)."""
    trials = synthetic.reaching_trials(seed=0)
    points = ["l_middle", "l_shoulder", "r_middle", "r_shoulder"]
    model = EigenMotion.fit(trials, points=points, conditioning=request.param)
    return model.save(tmp_path_factory.mktemp("model") / f"reach-{request.param}.npz")


def _parts(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    return json.loads(str(arrays.pop("header"))), arrays


def _write(folder: Path, header, arrays: dict, name: str | None = None) -> Path:
    path = folder / (name or f"tampered{next(_counter)}.npz")
    with path.open("wb") as fh:
        np.savez(fh, header=np.array(json.dumps(header)), **arrays)
    return path


def _part_cases(header: dict, part: str, values: dict[str, tuple]) -> dict[str, object]:
    """Headers whose ``part`` (the kernel prior or the coupled GP, when the model has it) is
    tampered with: each key set to each bad value, the part a list, the part missing."""
    if header.get(part) is None:
        return {}
    cases: dict[str, object] = {
        f"{part}_list": {**header, part: [1]},
        f"{part}_null": {**header, part: None},
    }
    for key, bad in values.items():
        for i, v in enumerate(bad):
            cases[f"{part}_{key}_{i}"] = {**header, part: {**header[part], key: v}}
    return cases


def _tampered(base: Path) -> dict[str, tuple[object, dict]]:
    header, arrays = _parts(base)
    cases: dict[str, tuple[object, dict]] = {}
    for name, h in {
        "header_list": [1, 2],
        "header_null": None,
        "header_number": 3.5,
        "header_string": "eigenmotion",
        "version_string": {**header, "version": "1"},
        "version_2": {**header, "version": 2},
        "version_true": {**header, "version": True},
        "format_other": {**header, "format": "something.else"},
        "npc_2": {**header, "options": {**header["options"], "npc": 2}},
        "npc_0": {**header, "options": {**header["options"], "npc": 0}},
        "npc_string": {**header, "options": {**header["options"], "npc": "4"}},
        "neighbours_huge": {**header, "options": {**header["options"], "neighbours": 10**6}},
        "representation_bad": {**header, "options": {**header["options"], "representation": "x"}},
        "options_extra": {**header, "options": {**header["options"], "colour": "red"}},
        "max_condition_nan": {**header, "options": {**header["options"], "max_condition": None}},
        **_part_cases(header, "prior", {"length_scale": (0, -1.0, "1"), "ridge": (1e400,)}),
        **_part_cases(
            header,
            "coupled",
            {"rank": ("3", -1), "noise": (None, -1.0), "n_frames": (3,), "input_set": ("x",)},
        ),
        "labels_short": {**header, "labels": header["labels"][:-1]},
        "labels_numbers": {**header, "labels": list(range(len(header["labels"])))},
        "names_short": {**header, "parameter_names": header["parameter_names"][:-1]},
        "points_dup": {**header, "point_names": [header["point_names"][0]] * 4},
        "points_short": {**header, "point_names": header["point_names"][:2]},
        "duration_min_0": {
            **header,
            "duration_model": {**header["duration_model"], "min_duration": 0},
        },
        "duration_nan": {**header, "duration_model": {**header["duration_model"], "slope": None}},
        "duration_swapped": {
            **header,
            "duration_model": {
                **header["duration_model"],
                "min_duration": 100.0,
                "max_duration": 1.0,
            },
        },
        "dataset_number": {**header, "dataset": 7},
        "missing_options": {k: v for k, v in header.items() if k != "options"},
        "missing_labels": {k: v for k, v in header.items() if k != "labels"},
        "missing_duration": {k: v for k, v in header.items() if k != "duration_model"},
    }.items():
        cases[name] = (h, arrays)
    for key, a in arrays.items():
        for what, b in {
            "nan": np.where(np.arange(a.size).reshape(a.shape) == 0, np.nan, a),
            "inf": np.where(np.arange(a.size).reshape(a.shape) == a.size - 1, np.inf, a),
            "huge": a * 1e300,
            "int": a.astype(np.int64),
            "str": a.astype(str),
            "complex": a.astype(complex),
            "row_more": np.concatenate([a, a[:1]]) if a.ndim else a,
            "row_less": a[:-1] if a.ndim else a,
            "transposed": a.T,
            "flat": a.reshape(-1),
            "scalar": np.float64(1.0),
            "empty": np.zeros((0,) * max(1, a.ndim)),
        }.items():
            cases[f"{key}_{what}"] = (header, {**arrays, key: b})
        cases[f"{key}_missing"] = (header, {k: v for k, v in arrays.items() if k != key})
    cases["extra_array"] = (header, {**arrays, "payload": np.zeros(3)})
    # Consistent shapes, inconsistent contents: the PCA no longer belongs to the values.
    absolute = {**header, "options": {**header["options"], "representation": "absolute"}}
    cases["representation_swapped"] = (absolute, arrays)
    cases["values_replaced"] = (header, {**arrays, "values": arrays["values"][::-1].copy()})
    cases["eigenvalues_zero"] = (
        header,
        {**arrays, "pca_eigenvalues": 0 * arrays["pca_eigenvalues"]},
    )
    return cases


def test_tampered_contents(worker, model_file, tmp_path):
    failures = []
    for name, (header, arrays) in sorted(_tampered(model_file).items()):
        path = _write(tmp_path, header, arrays, f"{name}.npz")
        problem = judge(worker.run({"kind": "model", "path": str(path)}), path)
        if problem:
            failures.append(f"{name}: {problem}")
    assert not failures, "\n".join(failures[:20])


def test_untampered_model_loads_and_generates(worker, model_file):
    assert worker.run({"kind": "model", "path": str(model_file)})["status"] == "ok"


def test_inconsistent_contents_are_named(model_file, tmp_path):
    for name in ("representation_swapped", "values_replaced", "eigenvalues_zero"):
        header, arrays = _tampered(model_file)[name]
        with pytest.raises(
            DataFormatError,
            match=r"does not match the stored training values|inconsistent eigenmotion",
        ):
            EigenMotion.load(_write(tmp_path, header, arrays, f"{name}.npz"))


def _bomb(path: Path, megabytes: int) -> Path:
    """A valid-looking model whose 'values' entry inflates to ``megabytes`` of zeros."""
    header, arrays = _parts(path)
    out = path.with_name("bomb.npz")
    n = megabytes * (1 << 20) // 8
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("header.npy", _npy(np.array(json.dumps(header))))
        for key, a in arrays.items():
            if key != "values":
                zf.writestr(f"{key}.npy", _npy(a))
        with zf.open("values.npy", "w", force_zip64=True) as member:
            buf = io.BytesIO()
            np.lib.format.write_array_header_1_0(
                buf, {"descr": "<f8", "fortran_order": False, "shape": (n,)}
            )
            member.write(buf.getvalue())
            zeros = bytes(1 << 22)
            for _ in range(n * 8 // len(zeros)):
                member.write(zeros)
    return out


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=False)
    return buf.getvalue()


def test_special_files(worker, model_file, tmp_path):
    plain = tmp_path / "plain.npz"
    np.save(plain.with_suffix(".npy"), np.zeros(3))
    plain.with_suffix(".npy").rename(plain)
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    text = tmp_path / "text.npz"
    text.write_text("not a model\n")
    bomb = _bomb(model_file, 400)
    assert bomb.stat().st_size < 5 << 20
    for path in (plain, empty, text, bomb, tmp_path / "missing.npz", tmp_path):
        answer = worker.run({"kind": "model", "path": str(path)})
        assert answer["status"] == "error", (path, answer)
        assert judge(answer, path) is None, answer
    with pytest.raises(DataFormatError, match=r"bomb\.npz: unpacks to 4[12]\d MB, more than"):
        EigenMotion.load(bomb)
    with pytest.raises(DataFormatError, match="version '1' is a str, expected the integer 1"):
        header, arrays = _parts(model_file)
        EigenMotion.load(_write(tmp_path, {**header, "version": "1"}, arrays))


def _fuzz_bytes(worker, base: Path, folder: Path, n: int) -> list[str]:
    failures: list[str] = []
    data = base.read_bytes()

    @settings(
        max_examples=n,
        derandomize=True,
        deadline=None,
        database=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(m=mutations(("truncate", "flip", "random_bytes", "special_value")))
    def run(m: Mutation) -> None:
        path = folder / f"bytes{next(_counter)}.npz"
        path.write_bytes(m.apply(data))
        problem = judge(worker.run({"kind": "model", "path": str(path)}), path)
        if problem:
            failures.append(f"{m}: {problem}")

    run()
    return failures


def test_byte_mutations(worker, model_file, tmp_path):
    failures = _fuzz_bytes(worker, model_file, tmp_path, 60)
    assert not failures, "\n".join(failures[:20])


@pytest.mark.slow
def test_byte_mutations_long_run(worker, model_file, tmp_path, request):
    if "slow" not in (request.config.option.markexpr or ""):
        pytest.skip("the long fuzz run: select it with -m slow")
    failures = _fuzz_bytes(worker, model_file, tmp_path, 1500)
    assert not failures, "\n".join(failures[:20])
