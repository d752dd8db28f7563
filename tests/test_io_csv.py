"""Generic CSV reader and the command-line column map."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io import read_recording
from eigenmotion.io.csv import parse_column_map, read_csv

COLUMNS = {"r_shoulder": ("sx", "sy", "sz"), "r_elbow": ("ex", "ey", "ez")}


def write_table(path: Path, header: list[str], rows: list[list], delimiter: str = ",") -> Path:
    with path.open("w", newline="") as f:
        writer = csv.writer(f, delimiter=delimiter)
        writer.writerow(header)
        writer.writerows(rows)
    return path


def table(n: int, seed: int) -> tuple[list[str], np.ndarray]:
    """Header with a shuffled column order and an extra column; values (n, 7)."""
    header = ["ex", "sy", "label", "sx", "ez", "ey", "sz"]
    rng = np.random.default_rng(seed)
    return header, rng.uniform(-90, 90, (n, len(header)))


def col(header: list[str], values: np.ndarray, name: str) -> np.ndarray:
    return values[:, header.index(name)]


def test_round_trip_order_and_metadata(tmp_path):
    header, values = table(12, 0)
    path = write_table(
        tmp_path / "trial.csv", header, [[repr(float(v)) for v in r] for r in values]
    )
    rec = read_csv(path, COLUMNS, frame_rate=100.0)
    assert rec.point_names == ("r_shoulder", "r_elbow")
    expected = np.stack(
        [np.stack([col(header, values, c) for c in cols], axis=-1) for cols in COLUMNS.values()],
        axis=1,
    )
    np.testing.assert_array_equal(rec.positions, expected)  # exact: repr round trip, m
    assert rec.frame_rate == 100.0
    assert rec.labels is None
    assert rec.source == str(path)
    assert rec.dataset == "csv:trial"
    assert rec.duration == pytest.approx(0.11)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(-100, 100, allow_nan=False), min_size=3, max_size=3),
        min_size=1,
        max_size=20,
    )
)
def test_round_trip_property(tmp_path_factory, rows):
    path = write_table(tmp_path_factory.mktemp("p") / "p.csv", ["a", "b", "c"], rows)
    rec = read_csv(path, {"l_middle": ["a", "b", "c"]}, frame_rate=50)
    np.testing.assert_array_equal(rec.positions[:, 0], np.array(rows))


def test_read_recording_dispatches_to_csv(tmp_path):
    header, values = table(3, 1)
    path = write_table(tmp_path / "d.csv", header, values.tolist())
    rec = read_recording(path, "csv", columns=COLUMNS, frame_rate=60.0, units="mm")
    np.testing.assert_allclose(rec.point("r_elbow")[:, 2], col(header, values, "ez") / 1000)


@pytest.mark.parametrize(("units", "scale"), [("m", 1.0), ("cm", 0.01), ("mm", 0.001)])
def test_units(tmp_path, units, scale):
    header, values = table(4, 2)
    path = write_table(tmp_path / "u.csv", header, values.tolist())
    rec = read_csv(path, COLUMNS, frame_rate=10.0, units=units)
    np.testing.assert_allclose(rec.point("r_shoulder")[:, 1], col(header, values, "sy") * scale)


def test_axes_matrix(tmp_path):
    header, values = table(5, 3)
    path = write_table(tmp_path / "ax.csv", header, values.tolist())
    a = Rotation.from_euler("ZYX", [30.0, -20.0, 75.0], degrees=True).as_matrix()
    rec = read_csv(path, COLUMNS, frame_rate=10.0, units="mm", axes=a)
    raw = np.stack([col(header, values, c) for c in ("ex", "ey", "ez")], axis=-1) / 1000
    np.testing.assert_allclose(rec.point("r_elbow"), raw @ a.T, atol=1e-15)
    # A file in y-forward, x-right, z-up (ROAG-like): ours = (y, -x, z).
    flip = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]
    rec = read_csv(path, COLUMNS, frame_rate=10.0, axes=flip)
    np.testing.assert_array_equal(rec.point("r_elbow"), raw[:, [1, 0, 2]] * [1000, -1000, 1000])
    for bad in (np.eye(2), [[1, 0, 0], [0, 1, 0], [0, 0, np.nan]]):
        with pytest.raises(InputError, match="3x3"):
            read_csv(path, COLUMNS, frame_rate=10.0, axes=bad)


def test_label_column_and_delimiter_and_skip_rows(tmp_path):
    header, values = table(6, 4)
    labels = [1, 1, 2, 2, 0, 3]
    values[:, header.index("label")] = labels
    rows = [[f"{v:.17g}" for v in r] for r in values]
    rows[3][header.index("label")] = "2.0"  # an integral float (MATLAB exports) is accepted
    path = tmp_path / "semi.csv"
    with path.open("w", newline="") as f:
        f.write("# exported by some lab tool\n# second comment line\n")
        csv.writer(f, delimiter=";").writerows([header, *rows])
    rec = read_csv(path, COLUMNS, frame_rate=120, delimiter=";", label_column="label", skip_rows=2)
    np.testing.assert_array_equal(rec.labels, labels)
    assert rec.labels.dtype.kind == "i"
    np.testing.assert_allclose(rec.point("r_shoulder")[:, 0], col(header, values, "sx"))


def test_empty_cells_are_gaps(tmp_path):
    header, values = table(5, 5)
    rows = [[repr(float(v)) for v in r] for r in values]
    rows[1][header.index("ex")] = ""
    rows[3][header.index("sz")] = "  "
    rows[4][header.index("sx")] = "NaN"
    path = write_table(tmp_path / "gaps.csv", header, rows)
    rec = read_csv(path, COLUMNS, frame_rate=10.0)
    elbow, shoulder = rec.point("r_elbow"), rec.point("r_shoulder")
    assert np.isnan(elbow[1]).all()  # the whole sample of that point is a gap
    assert np.isnan(shoulder[[3, 4]]).all()
    assert np.isfinite(elbow[[0, 2, 3, 4]]).all()
    assert np.isfinite(shoulder[[0, 1, 2]]).all()


def test_utf8_bom_and_blank_lines(tmp_path):
    path = tmp_path / "bom.csv"
    path.write_bytes(b"\xef\xbb\xbfa,b,c\r\n1,2,3\r\n\r\n4,5,6\r\n\r\n")
    rec = read_csv(path, {"l_thumb": ("a", "b", "c")}, frame_rate=1.0, units="cm")
    np.testing.assert_allclose(rec.positions[:, 0], [[0.01, 0.02, 0.03], [0.04, 0.05, 0.06]])


# ----------------------------------------------------------------------------------------------
# Errors


def good(tmp_path: Path, name: str = "good.csv") -> Path:
    header, values = table(3, 6)
    return write_table(tmp_path / name, header, values.tolist())


def test_missing_columns_are_named(tmp_path):
    path = good(tmp_path, "cols.csv")
    with pytest.raises(
        DataFormatError, match=r"cols\.csv: column\(s\) \['wx', 'wy', 'wz'\] not in"
    ):
        read_csv(path, {**COLUMNS, "r_wrist": ("wx", "wy", "wz")}, frame_rate=10)
    with pytest.raises(DataFormatError, match=r"\['frame'\] not in"):
        read_csv(path, COLUMNS, frame_rate=10, label_column="frame")


def test_non_numeric_cell_names_line_and_column(tmp_path):
    header, values = table(4, 7)
    rows = [[repr(float(v)) for v in r] for r in values]
    rows[2][header.index("ey")] = "12,5mm"
    path = write_table(tmp_path / "text.csv", header, rows)
    with pytest.raises(DataFormatError, match=r"text\.csv: line 4, column 'ey': '12,5mm' is not a"):
        read_csv(path, COLUMNS, frame_rate=10)
    rows[2][header.index("ey")] = "inf"
    path = write_table(tmp_path / "inf.csv", header, rows)
    with pytest.raises(DataFormatError, match=r"inf\.csv: line 4, column 'ey'.*not finite"):
        read_csv(path, COLUMNS, frame_rate=10)


@pytest.mark.parametrize("bad", ["1.5", "one", ""])
def test_label_not_integer(tmp_path, bad):
    header, values = table(3, 8)
    values[:, header.index("label")] = 7
    rows = [[repr(float(v)) for v in r] for r in values]
    rows[1][header.index("label")] = bad
    path = write_table(tmp_path / "lab.csv", header, rows)
    with pytest.raises(DataFormatError, match=r"lab\.csv: line 3, column 'label': label .* not an"):
        read_csv(path, COLUMNS, frame_rate=10, label_column="label")


def test_empty_header_only_short_row(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_bytes(b"")
    with pytest.raises(DataFormatError, match=r"empty\.csv: empty file"):
        read_csv(empty, COLUMNS, frame_rate=10)
    blank = tmp_path / "blank.csv"
    blank.write_text("\n\n  \n")
    with pytest.raises(DataFormatError, match=r"blank\.csv: empty file"):
        read_csv(blank, COLUMNS, frame_rate=10)
    header_only = write_table(tmp_path / "head.csv", ["sx", "sy", "sz", "ex", "ey", "ez"], [])
    with pytest.raises(DataFormatError, match=r"head\.csv: header only"):
        read_csv(header_only, COLUMNS, frame_rate=10)
    with pytest.raises(DataFormatError, match=r"head\.csv: empty file \(after skipping 5 rows\)"):
        read_csv(header_only, COLUMNS, frame_rate=10, skip_rows=5)
    short = write_table(
        tmp_path / "short.csv", ["sx", "sy", "sz", "ex", "ey", "ez"], [[1] * 6, [1] * 4]
    )
    with pytest.raises(DataFormatError, match=r"short\.csv: line 3: 4 cells, the header has 6"):
        read_csv(short, COLUMNS, frame_rate=10)
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81" * 10)
    with pytest.raises(DataFormatError, match=r"bin\.csv: not a UTF-8"):
        read_csv(binary, COLUMNS, frame_rate=10)


def test_point_with_no_sample(tmp_path):
    rows = [["1", "2", "3", "", "", ""], ["4", "5", "6", "", "", ""]]
    path = write_table(tmp_path / "never.csv", ["sx", "sy", "sz", "ex", "ey", "ez"], rows)
    with pytest.raises(DataFormatError, match=r"never\.csv: no finite samples.*r_elbow"):
        read_csv(path, COLUMNS, frame_rate=10)


def test_duplicate_header_column(tmp_path):
    path = write_table(tmp_path / "dup.csv", ["sx", "sx", "sy", "sz"], [[1, 2, 3, 4]])
    with pytest.raises(DataFormatError, match=r"dup\.csv: column\(s\) \['sx'\] appear more"):
        read_csv(path, {"r_shoulder": ("sx", "sy", "sz")}, frame_rate=10)


@pytest.mark.parametrize("rate", [0, -5.0, float("nan"), float("inf"), "100", True])
def test_bad_frame_rate(tmp_path, rate):
    with pytest.raises(InputError, match="frame_rate"):
        read_csv(good(tmp_path), COLUMNS, frame_rate=rate)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"columns": {}}, "columns is empty"),
        ({"columns": {"r_elbow": ("ex", "ey")}}, "three column names"),
        ({"columns": {"r_elbow": "exy"}}, "three column names"),
        ({"columns": {"r_elbow": ("ex", "", "ez")}}, "three column names"),
        ({"units": "inch"}, "units"),
        ({"skip_rows": -1}, "skip_rows"),
        ({"delimiter": ";;"}, "delimiter"),
    ],
)
def test_bad_arguments(tmp_path, kwargs, message):
    args = {"columns": COLUMNS, "frame_rate": 10.0, **kwargs}
    with pytest.raises(InputError, match=message):
        read_csv(good(tmp_path), **args)


# ----------------------------------------------------------------------------------------------
# parse_column_map


def test_parse_column_map():
    spec = " r_shoulder = sx, sy ,sz ; r_elbow=h_Elbow_x,h_Elbow_y,h_Elbow_z; "
    assert parse_column_map(spec) == {
        "r_shoulder": ("sx", "sy", "sz"),
        "r_elbow": ("h_Elbow_x", "h_Elbow_y", "h_Elbow_z"),
    }
    assert list(parse_column_map("r_wrist=1,2,3;l_wrist=4,5,6")) == ["r_wrist", "l_wrist"]


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("", "empty"),
        (" ; ;", "empty"),
        ("r_shoulder", "expected POINT=X,Y,Z"),
        ("=a,b,c", "expected POINT=X,Y,Z"),
        ("r_shoulder=a,b", "needs 3 column names"),
        ("r_shoulder=a,b,c,d", "needs 3 column names"),
        ("r_shoulder=a,,c", "needs 3 column names"),
        ("r_elbow=a,b,c;r_elbow=d,e,f", "given twice"),
        ("r_wrist=wx,wx,wx", r"column\(s\) \['wx'\] used more than once"),
        ("r_wrist=a,b,c;r_elbow=c,d,e", r"\['c'\] used more than once"),
        ("nose=a,b,c", r"unknown point name\(s\) \['nose'\]"),
    ],
)
def test_parse_column_map_errors(spec, message):
    with pytest.raises(InputError, match=message):
        parse_column_map(spec)


def test_parsed_map_reads_a_file(tmp_path):
    header, values = table(3, 9)
    path = write_table(tmp_path / "cli.csv", header, values.tolist())
    rec = read_csv(path, parse_column_map("r_elbow=ex,ey,ez"), frame_rate=10)
    np.testing.assert_allclose(rec.point("r_elbow")[:, 0], col(header, values, "ex"))


# ----------------------------------------------------------------------------------------------
# Real data: the ROAG reaching CSV read through the generic reader


def test_roag_file_through_generic_reader(roag_files):
    """p01: mm, z up, y towards the targets, x to the subject's right (see its SOURCES.md)."""
    columns = {
        "r_shoulder": ("h_Sh_x", "h_Sh_y", "h_Sh_z"),
        "r_elbow": ("h_Elbow_x", "h_Elbow_y", "h_Elbow_z"),
        "r_wrist": ("h_Wrist_x", "h_Wrist_y", "h_Wrist_z"),
    }
    to_ours = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]
    path = roag_files[0]
    rec = read_csv(
        path, columns, frame_rate=100.0, units="mm", label_column="interval_label", axes=to_ours
    )
    assert rec.n_samples > 1000
    assert set(np.unique(rec.labels)) == set(range(1, 50))
    assert np.all(np.diff(rec.labels) >= 0)  # contiguous, increasing
    upper = np.linalg.norm(rec.point("r_elbow") - rec.point("r_shoulder"), axis=-1)
    fore = np.linalg.norm(rec.point("r_wrist") - rec.point("r_elbow"), axis=-1)
    assert 0.25 < np.nanmedian(upper) < 0.32
    assert 0.22 < np.nanmedian(fore) < 0.30
    starts = np.flatnonzero(np.diff(rec.labels, prepend=0))
    ends = np.append(starts[1:] - 1, rec.n_samples - 1)
    # At rest the wrist hangs below the shoulder; every reach ends in front of the shoulder.
    drop = rec.point("r_shoulder")[starts, 2] - rec.point("r_wrist")[starts, 2]
    assert np.median(drop) > 0.3
    reach = rec.point("r_wrist")[ends, 0] - rec.point("r_shoulder")[ends, 0]
    assert np.all(reach > 0.1)
