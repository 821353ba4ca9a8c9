"""``critera place`` end to end: a path that only fits when moved, the written file
solved again, workers, and bad input.  Coarse accuracies, short paths, few candidates."""

from __future__ import annotations

import csv
import json
import math
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from critera.api import evaluate, load_problem, solve
from critera.model.placement import Placement
from critera.placement_search import parse_axis, search_placements
from helpers import same_critera_env

ROOT = Path(__file__).resolve().parents[2]


def run(*args) -> subprocess.CompletedProcess:
    env = same_critera_env(COLUMNS="200", NO_COLOR="1", TERM="dumb")
    return subprocess.run([sys.executable, "-m", "critera", *map(str, args)], check=False,
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)


def cone(directory: Path, T1: float, dt: float, placement: str = "", dt_min: float | None = None):
    """A short stretch of the shipped CL cone (examples/cl/cone_apt.toml) at a coarse
    accuracy, its paths relative to ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)

    def rel(p):
        return os.path.relpath(ROOT / p, directory)

    path = directory / "problem.toml"
    path.write_text(f'''robot = "{rel("examples/robots/example.toml")}"
criterion = "{rel("criteria_files/max_abs_tau.crit")}"
accuracy = 200.0
det_min = 1e9
seed = 0

[trajectory]
file = "{rel("examples/cl/cone.apt")}"
T = [0.0, {T1}]
dt = {dt}
dt_min = {dt_min or dt / 4}

[wrench]
file = "{rel("examples/paper/cone_wrench.mpl")}"

[[compare]]
phi = "-p"
{placement}''')
    return path


def _steps(path: Path) -> list:
    return json.loads(path.read_text())["steps"]


@pytest.mark.slow
def test_a_path_that_only_fits_when_moved(tmp_path):
    # the cone moved 12 along x leaves the workspace for part of T in [0, 0.1]
    src = cone(tmp_path / "in", 0.1, 0.05, "[placement]\nx = 12.0\n")
    out, table, plot = tmp_path / "out" / "best.toml", tmp_path / "all.csv", tmp_path / "p.png"
    out.parent.mkdir()
    r = run("place", src, "--dx", "-12:0:3", "--refine", "0", "--write", out, "--csv", table,
            "--plot", plot)
    assert r.returncode == 0, r.stderr
    assert "The original placement failed" in r.stdout and "sampled" in r.stdout
    rows = list(csv.DictReader(table.open()))
    orig = next(row for row in rows if float(row["dx"]) == 0)
    best = rows[0]
    assert orig["status"] != "ok" and best["status"] == "ok" and float(best["dx"]) < 0
    # the best on the end -12 of the range searched is said, on the output and in the file
    on_edge = float(best["dx"]) == -12.0
    warning = "the best placement is on the lower bound of the searched --dx range -12:0"
    assert (warning in r.stdout) == on_edge
    assert (warning in out.read_text()) == on_edge

    # the original's failed share, from a direct solve of the original file
    r = run("solve", src, "-q", "--json", tmp_path / "orig.json")
    assert r.returncode == 1
    steps = _steps(tmp_path / "orig.json")
    failed = sum(s["t1"] - s["t0"] for s in steps if s["status"] != "ok") / 0.1
    assert 0 < failed < 1 and abs(float(orig["failed_share"]) - failed) < 1e-12

    # the best placement's objective against a direct solve of the written file
    r = run("solve", out, "-q", "--json", tmp_path / "best.json")
    assert r.returncode == 0, r.stderr
    steps = _steps(tmp_path / "best.json")
    assert all(s["status"] == "ok" for s in steps)
    assert max(s["upper_bound"] for s in steps) == float(best["objective"])
    written = load_problem(out)
    assert written.placement.x == 12.0 + float(best["dx"]) and written.placement.y == 0.0
    for s in steps:  # the law at the step middles: feasible, within the step's bound
        ev = evaluate(written, phi=s["phi"] - 2 * 3.141592653589793 * s["turns"],
                      T=(s["t0"] + s["t1"]) / 2)
        assert all(ok for ok, _ in ev.constraints.values())
        assert ev.criterion <= s["upper_bound"]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_workers_give_the_same_candidates(tmp_path):
    problem = load_problem(cone(tmp_path, 0.01, 0.01))
    axes = (parse_axis("dx", "-16:16:3"), parse_axis("dy", None), parse_axis("dz", None),
            parse_axis("rotation_deg", None))
    one = search_placements(problem, axes, refine=1, keep=1, objective="mean")
    two = search_placements(problem, axes, refine=1, keep=1, objective="mean", workers=2)
    assert [c.offset for c in one.candidates] == [c.offset for c in two.candidates]
    assert [(c.status, c.objective) for c in one.candidates] == \
           [(c.status, c.objective) for c in two.candidates]
    assert len(one.candidates) == 5 and one.best is not None  # -16, 0, 16, then ±8 around 0
    assert {c.offset[0] for c in one.candidates if c.round == 1} == {-8.0, 8.0}
    assert one.best.objective == one.best.mean_upper


@pytest.mark.slow
def test_no_feasible_placement_exits_1_and_writes_nothing(tmp_path):
    src = cone(tmp_path, 0.01, 0.01, "[placement]\nx = 20.0\n")
    r = run("place", src, "--dx", "0:4:2", "--refine", "1", "--write", tmp_path / "best.toml")
    assert r.returncode == 1
    assert "No placement tried is feasible" in r.stdout and "not written" in r.stderr
    assert not (tmp_path / "best.toml").exists()


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--dx", "1:a"], "<command line>: --dx: expected numbers"),
    (["--rotation-deg", "0:360:1"], "<command line>: --rotation-deg: N in A:B:N must be >= 2"),
    (["--dz", "1:a"], "<command line>: --dz: expected numbers in A:B[:N], got '1:a'"),
    (["--dz", "2:-2"], "<command line>: --dz: A must be below B in A:B, got '2:-2'"),
    (["--dz", "0:1:1"], "<command line>: --dz: N in A:B:N must be >= 2"),
    (["--dz", "0:1:2:3"], "<command line>: --dz: expected A, A:B or A:B:N"),
    (["--dz", "inf:1"], "<command line>: --dz: the ends must be finite numbers"),
    (["--write", "{src}"], "<command line>: --write: '{src}' is an input of this run"),
    (["--plot", "{tmp}/p.txt"], "--plot"),
])
def test_bad_options(tmp_path, args, message):
    src = cone(tmp_path, 0.01, 0.01)
    args = [a.format(src=src, tmp=tmp_path) for a in args]
    r = run("place", src, *args)
    assert r.returncode == 2 and message.format(src=src) in r.stderr
    assert "Traceback" not in r.stderr


def test_a_pose_problem_is_refused():
    r = run("place", ROOT / "examples" / "paper" / "pose.toml", "--dx", "-1:1")
    assert r.returncode == 2 and "trajectory problems" in r.stderr and "Traceback" not in r.stderr


def _legs(robot_file: Path, position, psi: float, theta: float, phis) -> np.ndarray:
    """The six leg lengths ρ_i = |C + R·b_i − A_i| (docs/conventions.md), R = Rz(ψ)·Rx(θ)·Rz(φ),
    for each φ of ``phis``: one row per φ, straight from the robot file with numpy."""
    rob = tomllib.loads(robot_file.read_text())
    A, b = np.array(rob["base"], float), np.array(rob["platform"], float)

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    def rx(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    return np.array([np.linalg.norm(np.asarray(position) + b @ (rz(psi) @ rx(theta) @ rz(p)).T - A,
                                    axis=1) for p in phis])


def _first_cl_point():
    """The cone's pose at T = 0, read from the first GOTO of cone.apt: (x, y, z), ψ, θ of
    the tool axis (i, j, k) = (sin ψ sin θ, −cos ψ sin θ, cos θ)."""
    line = next(ln for ln in (ROOT / "examples/cl/cone.apt").read_text().splitlines()
                if ln.startswith("GOTO/"))
    x, y, z, i, j, k = map(float, line[5:].split(","))
    return (x, y, z), math.atan2(i, -j), math.acos(k)


@pytest.mark.slow
@pytest.mark.parametrize("z0, dz, side", [(4.0, "-6:0:3", "leg_max"), (-6.0, "0:6:3", "leg_min")])
def test_a_height_out_of_the_leg_limits_is_moved_into_them(tmp_path, z0, dz, side):
    # the cone raised by 4 (lowered by 6): at T = 0 every leg is too long (too short) for
    # every φ; --dz finds a height where the legs fit
    robot = ROOT / "examples/robots/example.toml"
    limits = tomllib.loads(robot.read_text())
    (x, y, z), psi, theta = _first_cl_point()
    phis = np.linspace(-math.pi, math.pi, 721)
    legs = _legs(robot, (x, y, z + z0), psi, theta, phis)
    if side == "leg_max":
        assert (legs.max(axis=1) > limits["leg_max"]).all()
    else:
        assert (legs.min(axis=1) < limits["leg_min"]).all()

    src = cone(tmp_path / "in", 0.01, 0.01, f"[placement]\nz = {z0}\n")
    out, table = tmp_path / "out" / "best.toml", tmp_path / "all.csv"
    out.parent.mkdir()
    r = run("place", src, "--dz", dz, "--refine", "1", "--keep", "1", "--write", out,
            "--csv", table, "--plot", tmp_path / "p.png")
    assert r.returncode == 0, r.stderr
    assert "The original placement failed" in r.stdout and f"{side} " in r.stdout
    header = next(line for line in r.stdout.splitlines() if "rot °" in line)
    assert re.search(r"\bdx\b\W+\bdy\b\W+\bdz\b\W+rot °", header)  # the table's dz column
    rows = list(csv.DictReader(table.open()))
    assert list(rows[0])[:6] == ["rank", "round", "dx", "dy", "dz", "rotation_deg"]
    orig, best = next(row for row in rows if float(row["dz"]) == 0), rows[0]
    assert orig["status"] != "ok" and float(orig["failed_share"]) == 1.0 and side in orig["reason"]
    assert best["status"] == "ok" and float(best["dz"]) != 0
    assert f"Best placement: dx=0, dy=0, dz={float(best['dz']):g}, rotation=0°" in r.stdout
    assert all(float(row[k]) == 0 for row in rows for k in ("dx", "dy", "rotation_deg"))
    assert all(float(row["z"]) == z0 + float(row["dz"]) for row in rows)

    # the coarse dz values, then round 1: the best coarse dz ± half its spacing (inside)
    lo, hi, n = map(float, dz.split(":"))
    coarse = [lo + k * (hi - lo) / (n - 1) for k in range(int(n))]
    assert {float(row["dz"]) for row in rows if row["round"] == "0"} == set(coarse) | {0.0}
    ok0 = [row for row in rows if row["round"] == "0" and row["status"] == "ok"]
    centre = float(min(ok0, key=lambda row: float(row["objective"]))["dz"])
    half = (hi - lo) / (n - 1) / 2
    assert {float(row["dz"]) for row in rows if row["round"] == "1"} == \
           {d for d in (centre - half, centre + half) if lo <= d <= hi}
    for row in rows:  # a certified-feasible height has a φ with the legs in limits at T = 0,
        legs = _legs(robot, (x, y, float(row["z"]) + z), psi, theta, phis)  # none otherwise
        fits = ((legs.min(axis=1) >= limits["leg_min"]) & (legs.max(axis=1) <= limits["leg_max"]))
        if row["status"] == "ok":
            assert fits.any()
        elif "no φ keeps every leg" in row["reason"]:
            assert not fits.any()

    # the written file: [placement] z rewritten, solved directly: the same objective
    written = load_problem(out)
    assert written.placement == Placement(0.0, 0.0, z0 + float(best["dz"]), 0.0)
    assert tomllib.loads(out.read_text())["placement"]["z"] == z0 + float(best["dz"])
    result = solve(written)
    assert result.status == "ok" and all(s.status == "ok" for s in result.steps)
    assert max(s.upper_bound for s in result.steps) == float(best["objective"])
    for s in result.steps:  # the law's φ at T = 0 keeps the legs in limits (numpy)
        if s.t0 == 0.0:
            legs = _legs(robot, (x, y, z + written.placement.z), psi, theta, [s.phi])[0]
            assert limits["leg_min"] <= legs.min() and legs.max() <= limits["leg_max"]
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
