"""The fuzz suite's child process: reads one case per stdin line, answers one JSON line.

Run by :class:`fuzz_tools.Worker`; a crash (signal) or a hang of this process fails the case, not
the test run. Requests (JSON): ``{"kind": "read", "path": P, "format": F, "options": {...}}``,
``{"kind": "model", "path": P}``, ``{"kind": "cli", "argv": [...]}``. Answers:
``{"status": "ok" | "error" | "invalid" | "crash", ...}``:

* ``ok``: a result that a human recording (or a valid model) can give;
* ``error``: the project's :class:`InputError` (message and type returned for the oracle);
* ``invalid``: a result was returned but breaks a limit (NaN-only point, beyond 100 m ...);
* ``crash``: any other exception (type, message and the last traceback lines).
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
import traceback
import warnings

import numpy as np


def check_recording(rec) -> str | None:
    """Why a returned recording is not one a person can give, or None."""
    from eigenmotion.validate import MAX_COORDINATE, MAX_FRAME_RATE

    pos = rec.positions
    if pos.ndim != 3 or pos.shape[2] != 3 or pos.shape[1] != len(rec.point_names):
        return f"positions shape {pos.shape}"
    if pos.shape[0] < 1:
        return "no samples"
    if np.isinf(pos).any():
        return "infinite position"
    finite = pos[np.isfinite(pos)]
    if finite.size and np.abs(finite).max() > MAX_COORDINATE:
        return f"position {np.abs(finite).max():.3g} m"
    if not np.isfinite(pos).all(axis=-1).any(axis=0).all():
        return "a point without any valid sample"
    if not (0 < rec.frame_rate <= MAX_FRAME_RATE):
        return f"frame rate {rec.frame_rate}"
    if rec.labels is not None and rec.labels.shape != (pos.shape[0],):
        return "labels shape"
    for label, target in rec.targets.items():
        if np.asarray(target).shape != (3,) or not np.isfinite(target).all():
            return f"target {label} {target}"
    return None


def check_model(model) -> str | None:
    """Why a loaded model is unusable, or None: it must generate a finite, plausible motion
    between two of its own training boundary values, and a finite positive duration."""
    from eigenmotion.validate import MAX_COORDINATE

    values = np.asarray(model.values)
    start, goal = values[0, 0], values[-1, -1]
    motion = np.asarray(model.generate_parameters(start, goal))
    if motion.shape != (model.n_frames, model.n_parameters):
        return f"generated shape {motion.shape}"
    if not np.isfinite(motion).all() or np.abs(motion).max() > MAX_COORDINATE:
        return "generated motion not finite or beyond 100 m"
    duration = float(np.asarray(model.predict_duration(start, goal)))
    if not (np.isfinite(duration) and 0 < duration < 1e5):
        return f"duration {duration}"
    return None


def handle(request: dict) -> dict:
    from eigenmotion.errors import InputError

    kind = request["kind"]
    out = io.StringIO()
    err = io.StringIO()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if kind == "read":
                from eigenmotion.io import read_recording

                rec = read_recording(request["path"], request["format"], **request["options"])
                why = check_recording(rec)
                return {"status": "invalid", "why": why} if why else {"status": "ok"}
            if kind == "model":
                from eigenmotion.generate import EigenMotion

                model = EigenMotion.load(request["path"])
                why = check_model(model)
                return {"status": "invalid", "why": why} if why else {"status": "ok"}
        if kind == "cli":
            from eigenmotion.cli import main

            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                rc = main(request["argv"])
            return {"status": "cli", "rc": rc, "stderr": err.getvalue()}
        return {"status": "crash", "type": "ValueError", "message": f"unknown kind {kind}"}
    except InputError as exc:
        return {"status": "error", "type": type(exc).__name__, "message": str(exc)}
    except SystemExit as exc:
        return {"status": "cli", "rc": exc.code, "stderr": err.getvalue()}
    except BaseException as exc:  # the oracle's failure case: report everything
        return {
            "status": "crash",
            "type": type(exc).__name__,
            "message": str(exc)[:500],
            "traceback": "".join(traceback.format_exc().splitlines(True)[-6:]),
        }


def main() -> None:
    import eigenmotion.io.bvh
    import eigenmotion.io.c3d
    import eigenmotion.io.csv  # noqa: F401

    print(json.dumps({"status": "ready"}), flush=True)
    for line in sys.stdin:
        if not line.strip():
            continue
        answer = handle(json.loads(line))
        print(json.dumps(answer, default=str), flush=True)


if __name__ == "__main__":
    main()
