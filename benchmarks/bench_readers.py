"""Throughput and peak memory of the five readers on large generated files.

Writes one file per format of about ``--mb`` MB (realistic rows: a moving arm, six decimals),
then reads each in a fresh Python process and prints ``format: MB, s, MB/s, peak MB, peak / size``.
Peak memory is the reading process's maximum resident set minus its resident set just before the
read (for C3D, the larger of it and the parsing child's, which starts as a copy of the reader). Targets: at least 20 MB/s, peak at most 4x the
file size.

    .venv/bin/python benchmarks/bench_readers.py [--mb 100] [--formats bvh,roag,csv,openpose,c3d]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROAG_HEADER = (
    "h_Elbow_x,h_Elbow_y,h_Elbow_z,h_Sh_x,h_Sh_y,h_Sh_z,h_Wrist_x,h_Wrist_y,h_Wrist_z,"
    "h_Elbow_Angle_x,h_Shoulder_Angle_x,h_Shoulder_Angle_y,h_Shoulder_Angle_z,h_Wrist_Angle_x,"
    "h_Wrist_Angle_y,h_Wrist_Angle_z,h_Wrist_Mid_x,h_Wrist_Mid_y,h_Wrist_Mid_z,interval_label,"
    "goal_x,goal_y,goal_z"
)
BVH_HIERARCHY = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine
  {
    OFFSET 0 20 0
    CHANNELS 3 Zrotation Yrotation Xrotation
"""
BVH_ARM = """    JOINT {S}Shoulder
    {{
      OFFSET {x3} 20 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT {S}Arm
      {{
        OFFSET {x14} 0 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        JOINT {S}ForeArm
        {{
          OFFSET {x28} 0 0
          CHANNELS 3 Zrotation Yrotation Xrotation
          JOINT {S}Hand
          {{
            OFFSET {x25} 0 0
            CHANNELS 3 Zrotation Yrotation Xrotation
            End Site
            {{
              OFFSET {x8} 0 0
            }}
          }}
        }}
      }}
    }}
"""


def _rows(n: int, width: int, seed: int, scale: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 20.0 * np.pi, n)[:, None]
    phase = rng.uniform(0, 2 * np.pi, width)
    return scale * (0.5 + 0.3 * np.sin(t + phase))


def _write_lines(path: Path, header: str | None, rows_per_mb: int, mb: float, fmt, width, scale):
    n_total = int(rows_per_mb * mb)
    with path.open("w") as f:
        if header:
            f.write(header)
        block = 20000
        for start in range(0, n_total, block):
            rows = _rows(min(block, n_total - start), width, start, scale)
            f.write("".join(fmt(r) for r in rows))


def make_files(folder: Path, mb: float, formats: list[str]) -> dict[str, Path]:
    out: dict[str, Path] = {}
    if "openpose" in formats:
        p = folder / "trial1.txt"
        _write_lines(p, None, 6000, mb, lambda r: " ".join(f"{v:.6f}" for v in r) + "\n", 18, 1.0)
        out["openpose"] = p
    if "roag" in formats:
        p = folder / "p01_h_complete_data.csv"

        def roag(r: np.ndarray) -> str:
            label = int(1 + (r[0] * 1000) % 49)
            return (
                ",".join(f"{v:.3f}" for v in r[:19])
                + f",{label},"
                + ",".join(f"{v:.3f}" for v in r[19:22])
                + "\n"
            )

        _write_lines(p, ROAG_HEADER + "\n", 5500, mb, roag, 22, 600.0)
        out["roag"] = p
    if "csv" in formats:
        p = folder / "take.csv"
        header = ",".join(f"{c}{a}" for c in ("s", "e", "w") for a in "xyz") + "\n"
        _write_lines(p, header, 12000, mb, lambda r: ",".join(f"{v:.5f}" for v in r) + "\n", 9, 1.0)
        out["csv"] = p
    if "bvh" in formats:
        p = folder / "take.bvh"
        arms = "".join(
            BVH_ARM.format(S=s, x3=k * 3, x14=k * 14, x28=k * 28, x25=k * 25, x8=k * 8)
            for s, k in (("Left", 1), ("Right", -1))
        )
        n_channels = 6 + 3 + 2 * 12
        rows_per_mb = int(1e6 / (n_channels * 9))
        text = BVH_HIERARCHY + arms + "  }\n}\nMOTION\n"
        text += f"Frames: {int(rows_per_mb * mb)}\nFrame Time: 0.008333\n"
        _write_lines(
            p,
            text,
            rows_per_mb,
            mb,
            lambda r: " ".join(f"{v:.4f}" for v in r) + "\n",
            n_channels,
            40.0,
        )
        out["bvh"] = p
    if "c3d" in formats:
        import ezc3d

        p = folder / "take.c3d"
        labels = ["LSHO", "LELB", "LWRA", "LWRB", "LFIN", "RSHO", "RELB", "RWRA", "RWRB", "RFIN"]
        # 60 markers (a full-body marker set), so the frame count stays below the header's 65535
        labels = [f"{m}{k}" if k else m for k in range(6) for m in labels]  # 60 markers
        n = int(mb * 1e6 / (16 * len(labels)))
        c = ezc3d.c3d()
        c["parameters"]["POINT"]["RATE"]["value"] = [120.0]
        c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
        c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
        points = np.ones((4, len(labels), n))
        points[:3] = (
            _rows(n, 3 * len(labels), 0, 1000.0).T.reshape(len(labels), 3, n).transpose(1, 0, 2)
        )
        c["data"]["points"] = points
        c.write(str(p))
        out["c3d"] = p
    return out


_CHILD = """
import json, resource, sys, time
from eigenmotion.io import read_recording
import eigenmotion.io.bvh, eigenmotion.io.c3d, eigenmotion.io.csv, eigenmotion.io.roag
import eigenmotion.io.openpose
fmt, path = sys.argv[1], sys.argv[2]
opts = {"csv": {"columns": {"r_shoulder": ("sx", "sy", "sz"), "r_elbow": ("ex", "ey", "ez"),
        "r_wrist": ("wx", "wy", "wz")}, "frame_rate": 120.0}}.get(fmt, {})
def status_kb(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1])
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
before = status_kb("VmRSS")
t0 = time.perf_counter()
rec = read_recording(path, fmt, **opts)
seconds = time.perf_counter() - t0
after = status_kb("VmHWM")  # this process's peak resident set (reset by exec, unlike ru_maxrss)
child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
print(json.dumps({"seconds": seconds, "peak_kb": max(after, child) - before,
                  "samples": rec.n_samples}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mb", type=float, default=100.0, help="size of each file, MB")
    parser.add_argument("--formats", default="bvh,roag,csv,openpose,c3d")
    args = parser.parse_args()
    formats = [f.strip() for f in args.formats.split(",") if f.strip()]
    with tempfile.TemporaryDirectory(prefix="bench-readers-") as tmp:
        files = make_files(Path(tmp), args.mb, formats)
        print(f"files of about {args.mb:g} MB; targets: >= 20 MB/s, peak <= 4x the file size")
        for fmt in formats:
            path = files[fmt]
            size = path.stat().st_size / 1e6
            run = subprocess.run(
                [sys.executable, "-c", _CHILD, fmt, str(path)],
                capture_output=True,
                text=True,
                check=False,
            )
            if run.returncode != 0:
                print(f"{fmt}: FAILED ({run.stderr.strip().splitlines()[-1:]})")
                continue
            r = json.loads(run.stdout.strip().splitlines()[-1])
            peak = r["peak_kb"] / 1024
            print(
                f"{fmt}: {size:.0f} MB, {r['samples']} samples, {r['seconds']:.2f} s, "
                f"{size / r['seconds']:.0f} MB/s, peak {peak:.0f} MB ({peak / size:.1f}x the file)"
            )


if __name__ == "__main__":
    main()
