"""Long paths: chunks, checkpoint / resume (a real SIGKILL), interruption (SIGTERM),
resource limits — and the same steps whatever happened in between."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from critera.api import load_problem, solve
from critera.errors import InputError
from critera.solver.chunks import plan_chunks
from helpers import same_critera_env
from solver.trajectory_checks import check_tiling

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "paper"
CIRCLE = EXAMPLES / "circle_eps50.toml"


def _steps(result):
    return [s.to_json() for s in result.steps]


@pytest.fixture(scope="module")
def reference():
    """The uninterrupted run, in chunks of 10 steps."""
    return solve(load_problem(CIRCLE), chunk_steps=10)


def test_plan_chunks_tiles_the_steps():
    assert plan_chunks(25, 10) == [(0, 10), (10, 20), (20, 25)]
    assert plan_chunks(5, 200) == [(0, 5)]


@pytest.mark.slow
def test_checkpoint_then_resume_equals_the_uninterrupted_run(tmp_path, reference):
    ck = tmp_path / "run.ckpt"
    first = solve(load_problem(CIRCLE), chunk_steps=10, checkpoint=str(ck))
    assert _steps(first) == _steps(reference)
    lines = ck.read_text().splitlines()
    assert len(lines) == 1 + 10  # header + one line per chunk
    # a kill mid-write: keep 3 chunks and half of the fourth line
    ck.write_text("\n".join(lines[:4]) + "\n" + lines[4][: len(lines[4]) // 2])
    resumed = solve(load_problem(CIRCLE), chunk_steps=10, checkpoint=str(ck), resume=True)
    assert _steps(resumed) == _steps(reference)
    assert resumed.status == "ok"


@pytest.mark.slow
def test_resume_refuses_other_inputs_and_says_which(tmp_path):
    ck = tmp_path / "run.ckpt"
    problem = load_problem(CIRCLE)
    short = problem.with_overrides(dt=0.05)
    solve(short, chunk_steps=5, checkpoint=str(ck))
    with pytest.raises(InputError) as err:
        solve(short.with_overrides(accuracy=20.0), chunk_steps=5, checkpoint=str(ck), resume=True)
    assert "settings changed" in str(err.value)
    other = load_problem(EXAMPLES / "cone.toml").with_overrides(dt=0.05, accuracy=50.0)
    with pytest.raises(InputError) as err:
        solve(other, chunk_steps=5, checkpoint=str(ck), resume=True)
    assert "trajectory" in str(err.value) and "wrench" in str(err.value)


@pytest.mark.slow
def test_time_limit_keeps_what_is_certified():
    problem = load_problem(EXAMPLES / "cone.toml")
    r = solve(problem, chunk_steps=5, time_limit=1.0)
    assert r.status == "partial" and r.exit_code == 1 and not r.interrupted
    assert "--time-limit" in r.stopped and "--time-limit" in r.reason
    check_tiling(r.steps, 0.0, 1.0)
    rest = [s for s in r.steps if s.status != "ok"]
    assert rest and all("not solved" in s.reason for s in rest)
    assert all(not s.solved for s in rest)
    # whatever was certified before the limit is kept as it is in a full run
    ok = [s for s in r.steps if s.status == "ok"]
    if ok:
        full = solve(problem.with_overrides(dt=0.01), chunk_steps=5, time_limit=None)
        assert [s.to_json() for s in ok] == [s.to_json() for s in full.steps[:len(ok)]]


def test_max_boxes_stops_with_the_limit_named():
    r = solve(load_problem(EXAMPLES / "cone.toml").with_overrides(dt=0.05), max_boxes=100)
    assert r.status == "partial" and "--max-boxes 100" in r.stopped
    check_tiling(r.steps, 0.0, 1.0)


def _critera(*args, **kw):
    env = same_critera_env(CRITERA_PLUGINS="")
    return subprocess.Popen([sys.executable, "-m", "critera", *map(str, args)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **kw)


def _wait_lines(path: Path, n: int, proc, timeout=60.0):
    t = time.time()
    while time.time() - t < timeout:
        if path.exists() and len(path.read_text().splitlines()) >= n:
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.02)
    return False


@pytest.mark.slow
def test_sigkill_mid_run_then_resume(tmp_path, reference):
    ck = tmp_path / "run.ckpt"
    proc = _critera("solve", CIRCLE, "--chunk-steps", 10, "--checkpoint", ck, "--quiet")
    reached = _wait_lines(ck, 3, proc)  # header + 2 chunks
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert reached, "the run ended before it could be killed"
    kept = len(ck.read_text().splitlines()) - 1
    assert kept < 10  # killed mid-run
    out = tmp_path / "resumed.json"
    proc = _critera("solve", CIRCLE, "--chunk-steps", 10, "--checkpoint", ck, "--resume",
                    "--json", out, "--quiet")
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    data = json.loads(out.read_text())
    assert data["steps"] == _steps(reference)


@pytest.mark.slow
def test_sigterm_writes_the_partial_result_and_exits_130(tmp_path):
    ck = tmp_path / "run.ckpt"
    out = tmp_path / "partial.json"
    proc = _critera("solve", EXAMPLES / "cone.toml", "--chunk-steps", 10, "--checkpoint", ck,
                    "--json", out, "--quiet")
    assert _wait_lines(ck, 2, proc)
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=60)
    err = proc.stderr.read()
    assert rc == 130, err
    assert "Traceback" not in err and "stopped: interrupted" in err
    data = json.loads(out.read_text())
    assert data["status"] == "partial" and "interrupted" in data["stopped"]
    assert any(s["status"] == "ok" for s in data["steps"])
    assert any(s["reason"] and "not solved" in s["reason"] for s in data["steps"])
