"""--csv of a trajectory result: the SPEC §5 columns, one row per step, atomic."""

import csv
import math
import os

import pytest
from handmade_trajectory import REASON, circle_functions, scan_steps, trajectory_result

from critera.report.writers import CSV_COLUMNS, csv_text, write_csv
from critera.solver.result import Result


@pytest.fixture(scope="module")
def result():
    funcs = circle_functions()
    return trajectory_result(funcs, scan_steps(funcs, failed=(3,)), samples_per_step=3)


def read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def test_columns_and_rows(tmp_path, result):
    path = tmp_path / "out.csv"
    write_csv(path, result)
    rows = read(path)
    assert tuple(rows[0]) == CSV_COLUMNS
    assert rows[0][:8] == ["t0", "t1", "phi_deg", "phi_lo_deg", "phi_hi_deg", "lower_bound",
                           "upper_bound", "status"]
    assert rows[0][-1] == "reason"
    body = rows[1:]
    assert len(body) == len(result.steps)
    for row, step in zip(body, result.steps):
        rec = dict(zip(CSV_COLUMNS, row))
        assert float(rec["t0"]) == step.t0 and float(rec["t1"]) == step.t1
        assert rec["status"] == step.status
        if step.status == "ok":
            assert float(rec["phi_deg"]) == pytest.approx(math.degrees(step.phi), rel=1e-15)
            assert float(rec["phi_lo_deg"]) == pytest.approx(math.degrees(step.phi_range[0]), rel=1e-15)
            assert float(rec["phi_hi_deg"]) == pytest.approx(math.degrees(step.phi_range[1]), rel=1e-15)
            assert float(rec["lower_bound"]) == step.lower_bound  # full precision
            assert float(rec["upper_bound"]) == step.upper_bound
            assert rec["reason"] == ""
        else:
            assert [rec[k] for k in CSV_COLUMNS[2:7]] == [""] * 5
            assert rec["reason"] == REASON
    # the steps tile the range in order
    assert all(float(a[1]) == float(b[0]) for a, b in zip(body, body[1:]))


def test_reason_with_commas_and_quotes_round_trips(tmp_path, result):
    from dataclasses import replace

    step = replace(result.steps[3], reason='legs 2, 5 reach "leg_max"')
    r = replace(result, steps=[step])
    path = tmp_path / "q.csv"
    write_csv(path, r)
    assert read(path)[1][-1] == 'legs 2, 5 reach "leg_max"'


def test_atomic_replace_and_no_leftovers(tmp_path, result):
    path = tmp_path / "sub" / "out.csv"
    write_csv(path, result)
    write_csv(path, result)  # over an existing file
    assert path.read_text() == csv_text(result)
    assert os.listdir(path.parent) == ["out.csv"]


def test_a_pose_result_has_no_csv():
    r = Result(kind="pose", status="ok", criterion="C", accuracy=1.0, elapsed_s=0.0)
    with pytest.raises(ValueError, match="trajectory"):
        csv_text(r)
