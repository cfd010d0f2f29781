"""CSV writers/readers with units in the headers."""
import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.io.csv_io import (ARMS_HEADER, read_arms_csv, read_numeric_csv, read_table_csv,
                                  write_arms_csv, write_table_csv)


def _arms(n=50):
    t = np.arange(n) / 205.0
    th = np.radians(30.0) + 0.1 * np.sin(2 * np.pi * t[:, None] + np.arange(12))
    return t, th


def test_arms_round_trip_and_header_in_degrees(tmp_path):
    t, th = _arms()
    p = write_arms_csv(tmp_path / "sub" / "arms.csv", t, th)
    lines = p.read_text().splitlines()
    assert lines[0] == "t_s," + ",".join(f"{s}{i}_deg" for s in "LR" for i in range(1, 7))
    assert tuple(lines[0].split(",")) == ARMS_HEADER
    assert float(lines[1].split(",")[1]) == pytest.approx(np.degrees(th[0, 0]), abs=1e-12)  # degrees on disk
    t2, th2 = read_arms_csv(p)
    assert np.array_equal(t2, t)                      # repr floats: exact
    # rad -> deg -> rad: two roundings of a multiplication, ~2 ulp of 0.6 rad
    assert np.max(np.abs(th2 - th)) <= 4 * np.finfo(float).eps


def test_table_round_trip(tmp_path):
    rows = [[1, 0.1, 2.5e-7], [2, 1 / 3, -4.0]]
    p = write_table_csv(tmp_path / "tab.csv", ["run", "rms_deg", "phase_rad"], rows)
    h, d = read_table_csv(p)
    assert h == ["run", "rms_deg", "phase_rad"] and np.array_equal(d, np.array(rows, dtype=float))
    with pytest.raises(InputError, match="row 0 has 2 values but the header has 3"):
        write_table_csv(tmp_path / "x.csv", ["a", "b", "c"], [[1, 2]])


def _bad_file(tmp_path, edit):
    t, th = _arms(6)
    p = write_arms_csv(tmp_path / "arms.csv", t, th)
    lines = p.read_text().splitlines()
    edit(lines)
    p.write_text("\n".join(lines) + "\n")
    return p


def _set(lines, row, col, value):
    f = lines[row].split(","); f[col] = value; lines[row] = ",".join(f)


@pytest.mark.parametrize("edit, pattern", [
    (lambda L: L.__setitem__(0, L[0].replace("L3_deg", "L3")), r"arms.csv: missing column\(s\) \['L3_deg'\]"),
    (lambda L: _set(L, 3, 4, "nan"), r"arms.csv: line 4, column 'L4_deg': value 'nan' is not finite"),
    (lambda L: _set(L, 4, 0, "0.0"), r"arms.csv: line 5, column 't_s'.*strictly increasing"),
    (lambda L: _set(L, 2, 12, "x"), r"arms.csv: line 3, column 'R6_deg': 'x' is not a number"),
    (lambda L: L.__setitem__(2, L[2] + ",1"), r"arms.csv: line 3: expected 13 values"),
    (lambda L: L.__setitem__(slice(1, None), []), r"arms.csv: no data rows"),
])
def test_bad_arms_csv_names_row_and_column(tmp_path, edit, pattern):
    with pytest.raises(InputError, match=pattern):
        read_arms_csv(_bad_file(tmp_path, edit))


def test_comments_and_blank_lines_skipped_and_line_numbers_kept(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("# comment\na,b\n\n1,2\n# mid\n3,inf\n")
    with pytest.raises(InputError, match=r"line 6, column 'b'"):
        read_numeric_csv(p)
    with pytest.raises(InputError, match="cannot read"):
        read_numeric_csv(tmp_path / "missing.csv")


def test_write_arms_rejects_wrong_shape(tmp_path):
    with pytest.raises(InputError, match=r"shape \(3, 12\)"):
        write_arms_csv(tmp_path / "a.csv", np.zeros(3), np.zeros((3, 11)))
