"""``--resume`` trusts a checkpoint line only if it passes every check: each edit of a
real checkpoint below is caught, its chunk solved again, the user told, and the result
is that of the uninterrupted run (the independent reference).  Issue 12, "Checkpoints
that can lie"."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import critera.solver.chunks as chunks
from critera.api import load_problem, solve
from critera.errors import InputError
from critera.solver.checkpoint import line_hash, run_key
from critera.solver.events import CheckpointRejected
from helpers import same_critera_env
from solver.trajectory_checks import check_tiling

CIRCLE = Path(__file__).resolve().parents[2] / "examples" / "paper" / "circle_eps50.toml"
CHUNK = 5  # 100 steps: 20 chunks of 5 nominal steps (0.05 of T each)
N_CHUNKS = 20


def _steps(result):
    return [s.to_json() for s in result.steps]


@pytest.fixture(autouse=True)
def _builtins_only(monkeypatch):
    monkeypatch.setenv("CRITERA_PLUGINS", "")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A real checkpoint of the whole run (built-in plugins only), and the run's steps."""
    mp = pytest.MonkeyPatch()
    mp.setenv("CRITERA_PLUGINS", "")
    ck = tmp_path_factory.mktemp("ck") / "run.ckpt"
    result = solve(load_problem(CIRCLE), chunk_steps=CHUNK, checkpoint=str(ck))
    lines = ck.read_text().splitlines()
    assert len(lines) == 1 + N_CHUNKS
    assert [json.loads(x)["chunk"] for x in lines[1:]] == list(range(N_CHUNKS))
    mp.undo()
    return lines, _steps(result), result.status


@pytest.fixture
def solved(monkeypatch):
    """The chunks solved in this test, by their first nominal time (solve_chunk spied on)."""
    seen: list[float] = []
    real = chunks.solve_chunk

    def spy(funcs, accuracy, seed, width_min, t0, t1, *args, **kw):
        seen.append(float(t0[0]))
        return real(funcs, accuracy, seed, width_min, t0, t1, *args, **kw)

    monkeypatch.setattr(chunks, "solve_chunk", spy)
    return seen


def _chunk_of(t: float) -> int:
    return round(t / (0.01 * CHUNK))


def _resume(path: Path, lines: list[str], trailing_newline: bool = True):
    path.write_text("\n".join(lines) + ("\n" if trailing_newline else ""))
    events = []

    def keep(event):
        if isinstance(event, CheckpointRejected):
            events.append(event)

    result = solve(load_problem(CIRCLE), chunk_steps=CHUNK, checkpoint=str(path), resume=True,
                   progress=keep)
    return result, events


def _edit(line: str, edit) -> str:
    rec = json.loads(line)
    edit(rec)
    return json.dumps(rec)


def _lower_ub(rec):  # one UB lowered by 500: UB < LB
    rec["steps"][1]["upper_bound"] -= 500.0


def _widen_phi_range(rec):
    rec["steps"][0]["phi_range"] = [-3.0, 3.0]


def _widen_all_ranges(rec):  # consistent with each other: only the hash can tell
    for key in ("phi_range", "optimal_range", "feasible_range"):
        rec["steps"][0][key] = [-3.0, 3.0]


def _retype(key, value):
    def edit(rec):
        rec["steps"][2][key] = value
    return edit


# (what is done to chunk K's line, the reason's words)
TAMPERING = {
    "empty steps": (lambda line: '{"chunk": 3, "steps": []}', "no steps"),
    "UB lowered by 500": (lambda line: _edit(line, _lower_ub), "above upper_bound"),
    "phi_range widened": (lambda line: _edit(line, _widen_phi_range), "does not contain phi_range"),
    "all ranges widened": (lambda line: _edit(line, _widen_all_ranges), "hash does not match"),
    "no hash": (lambda line: _edit(line, lambda r: r.pop("hash")), "no 'hash'"),
    "t0 a string": (lambda line: _edit(line, _retype("t0", "x")), "'t0' must be a finite number"),
    "phi NaN": (lambda line: _edit(line, _retype("phi", float("nan"))), "'phi' must be a finite"),
    "boxes true": (lambda line: _edit(line, _retype("boxes", True)), "'boxes' must be an integer"),
    "huge integer": (lambda line: _edit(line, _retype("lower_bound", 10**400)), "lower_bound"),
    "a step dropped": (lambda line: _edit(line, lambda r: r["steps"].pop(2)), "a gap"),
    "a step not an object": (lambda line: _edit(line, lambda r: r["steps"].__setitem__(1, [1])),
                             "step 2: a JSON array"),
    "phi null on an ok step": (
        lambda line: _edit(line, _retype("phi", None)), "an ok step without phi"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(TAMPERING))
def test_an_edited_line_is_solved_again_and_reported(tmp_path, written, solved, case):
    lines, reference, status = written
    tamper, words = TAMPERING[case]
    k = 3
    edited = list(lines)
    edited[1 + k] = tamper(lines[1 + k])
    result, events = _resume(tmp_path / "run.ckpt", edited)
    assert _steps(result) == reference and result.status == status
    assert sorted(map(_chunk_of, solved)) == [k]
    assert len(events) == 1, events
    ev = events[0]
    assert ev.line == 2 + k and ev.chunk == k and ev.solved_again
    assert words in ev.reason, ev.reason
    assert f"chunk {k}" in ev.message and "not trusted" in ev.message


WRONG_SHAPES = ['{"chunk": 12}', "[1, 2, 3]", '"chunk": "x"', '{"chunk": "x", "steps": []}',
                "null", "17", '{"chunk": true, "steps": []}', '{"chunk": 3.0, "steps": []}',
                '{"chunk": 1e400, "steps": []}', "[" * 100000, "\udcff garbage"]


@pytest.mark.slow
@pytest.mark.parametrize("text", WRONG_SHAPES, ids=lambda t: t[:20])
def test_valid_json_of_the_wrong_shape_never_raises(tmp_path, written, solved, text):
    lines, reference, _ = written
    edited = list(lines)
    edited[1 + 5] = text
    (tmp_path / "run.ckpt").write_text("\n".join(edited) + "\n", errors="surrogateescape")
    events = []
    result = solve(load_problem(CIRCLE), chunk_steps=CHUNK, checkpoint=str(tmp_path / "run.ckpt"),
                   resume=True, progress=events.append)
    assert _steps(result) == reference
    assert sorted(map(_chunk_of, solved)) == [5]
    rejected = [e for e in events if isinstance(e, CheckpointRejected)]
    assert [e.line for e in rejected] == [7]


@pytest.mark.slow
def test_a_renumbered_chunk_is_not_taken_for_another(tmp_path, written, solved):
    """Chunk 1's line renumbered 12 (and chunk 12's line gone): today's code put the steps
    of T in [0.05, 0.1] in the place of chunk 12."""
    lines, reference, _ = written
    edited = [x for i, x in enumerate(lines) if i != 1 + 12]
    edited[1 + 1] = _edit(lines[1 + 1], lambda r: r.__setitem__("chunk", 12))
    result, events = _resume(tmp_path / "run.ckpt", edited)
    check_tiling(result.steps, 0.0, 1.0)
    assert _steps(result) == reference
    assert sorted(map(_chunk_of, solved)) == [1, 12]
    assert [(e.chunk, e.solved_again) for e in events] == [(12, True)]
    assert "start at T = 0.05" in events[0].reason


@pytest.mark.slow
def test_a_chunk_beyond_the_plan_is_reported(tmp_path, written, solved):
    lines, reference, _ = written
    edited = list(lines)
    edited[1 + 1] = _edit(lines[1 + 1], lambda r: r.__setitem__("chunk", 25))
    result, events = _resume(tmp_path / "run.ckpt", edited)
    assert _steps(result) == reference
    assert sorted(map(_chunk_of, solved)) == [1]
    assert [(e.chunk, e.solved_again) for e in events] == [(None, False)]
    assert "chunk 25 is not a chunk of this run (chunks 0 to 19)" in events[0].reason


def test_a_forged_hash_does_not_save_a_wrong_bracket(tmp_path, written, solved):
    """The content checks hold even when whoever edited the line recomputed its hash."""
    lines, reference, _ = written
    key = run_key(json.loads(lines[0])["inputs"])

    def forge(rec):
        _lower_ub(rec)
        rec["hash"] = line_hash(key, rec["chunk"], rec["steps"])

    edited = list(lines)
    edited[1 + 4] = _edit(lines[1 + 4], forge)
    _, events = _resume(tmp_path / "run.ckpt", edited)
    assert sorted(map(_chunk_of, solved)) == [4]
    assert [e.chunk for e in events] == [4] and "above upper_bound" in events[0].reason


def test_a_duplicated_line_is_ignored(tmp_path, written, solved):
    lines, reference, _ = written
    result, events = _resume(tmp_path / "run.ckpt", lines + [lines[1 + 2]])
    assert _steps(result) == reference and solved == []
    assert [(e.line, e.chunk, e.solved_again) for e in events] == [(2 + N_CHUNKS, 2, False)]
    assert "already given by line 4" in events[0].reason


@pytest.mark.slow
def test_a_line_cut_by_a_kill_is_solved_again_and_the_file_repaired(tmp_path, written, solved):
    lines, reference, _ = written
    ck = tmp_path / "run.ckpt"
    cut = lines[:-1] + [lines[-1][: len(lines[-1]) // 2]]
    result, events = _resume(ck, cut, trailing_newline=False)
    assert _steps(result) == reference
    assert sorted(map(_chunk_of, solved)) == [N_CHUNKS - 1]
    assert [e.chunk for e in events] == [None] and "not valid JSON" in events[0].reason
    # the cut line is gone and the chunk appended on a line of its own: a second resume
    # trusts everything and solves nothing
    again = ck.read_text().splitlines()
    assert len(again) == 1 + N_CHUNKS and all(json.loads(x) for x in again)
    solved.clear()
    result, events = _resume(ck, again)
    assert _steps(result) == reference and solved == [] and events == []


@pytest.mark.slow
def test_a_rejected_line_is_reported_once(tmp_path, written, solved):
    lines, reference, _ = written
    ck = tmp_path / "run.ckpt"
    edited = list(lines)
    edited[1 + 6] = _edit(lines[1 + 6], _lower_ub)
    _, events = _resume(ck, edited)
    assert len(events) == 1
    solved.clear()
    result, events = _resume(ck, ck.read_text().splitlines())
    assert events == [] and solved == [] and _steps(result) == reference


def test_an_untouched_checkpoint_is_trusted_whole(tmp_path, written, solved):
    lines, reference, _ = written
    result, events = _resume(tmp_path / "run.ckpt", lines)
    assert _steps(result) == reference and events == [] and solved == []


@pytest.mark.parametrize("header, words", [
    ("[1, 2, 3]", "not a critera checkpoint"),
    ('{"inputs": {}}', "not a critera checkpoint"),
    ('{"critera_checkpoint": 1, "inputs": {}, "chunks": 20}', "format 1 by an older critera"),
    ('{"critera_checkpoint": "2", "inputs": {}}', "unknown checkpoint format"),
    ('{"critera_checkpoint": 2, "inputs": [1]}', "no input hashes"),
    ("not json", "first line is not JSON"),
])
def test_a_bad_header_is_an_input_error(tmp_path, written, header, words):
    lines, _, _ = written
    with pytest.raises(InputError) as err:
        _resume(tmp_path / "run.ckpt", [header] + lines[1:])
    assert words in str(err.value) and "--resume" in str(err.value)


def test_an_edited_chunk_count_is_an_input_error(tmp_path, written):
    lines, _, _ = written
    head = json.loads(lines[0])
    head["chunks"] = 7
    with pytest.raises(InputError) as err:
        _resume(tmp_path / "run.ckpt", [json.dumps(head)] + lines[1:])
    assert "plans 7 chunks, this run 20" in str(err.value)


def _critera(*args, plugins=""):
    env = same_critera_env(CRITERA_PLUGINS=plugins)
    return subprocess.run([sys.executable, "-m", "critera", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_cli_says_on_stderr_which_line_it_did_not_trust(tmp_path, written):
    lines, reference, _ = written
    ck, out = tmp_path / "run.ckpt", tmp_path / "out.json"
    edited = list(lines)
    edited[1 + 3] = _edit(lines[1 + 3], _lower_ub)
    ck.write_text("\n".join(edited) + "\n")
    r = _critera("solve", CIRCLE, "--chunk-steps", CHUNK, "--checkpoint", ck, "--resume",
                 "--json", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert f"warning: {ck}:5: checkpoint line (chunk 3) not trusted" in r.stderr
    assert "above upper_bound" in r.stderr and "solved again" in r.stderr
    assert json.loads(out.read_text())["steps"] == reference


def _joint_limits_installed() -> bool:
    from importlib import metadata

    return any(ep.name == "joint_limits" for ep in metadata.entry_points(group="critera"))


@pytest.mark.skipif(not _joint_limits_installed(), reason="critera-joint-limits not installed")
def test_a_checkpoint_without_plugins_is_not_resumed_with_one(tmp_path, written, monkeypatch):
    """Written with CRITERA_PLUGINS="" (the tests' default), resumed with joint_limits."""
    lines, _, _ = written
    ck = tmp_path / "run.ckpt"
    ck.write_text("\n".join(lines) + "\n")
    assert json.loads(lines[0])["plugins"] and all(
        p.startswith("critera.builtin.") for p in json.loads(lines[0])["plugins"])
    monkeypatch.setenv("CRITERA_PLUGINS", "joint_limits")
    with pytest.raises(InputError) as err:
        solve(load_problem(CIRCLE), chunk_steps=CHUNK, checkpoint=str(ck), resume=True)
    msg = str(err.value)
    assert "plugins changed since" in msg and "joint_limits 0.1.0" in msg
    r = _critera("solve", CIRCLE, "--chunk-steps", CHUNK, "--checkpoint", ck, "--resume",
                 "--quiet", plugins="joint_limits")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "plugins changed since" in r.stderr
    assert ck.read_text().splitlines() == lines  # refused: the checkpoint is left as it was


def test_a_dask_worker_with_other_plugins_refuses_to_solve():
    """A worker (here: this process) must load the plugins of the client that sent the
    chunk: with others it would certify with other constraints."""
    import pickle

    from critera.errors import CriteraError
    from critera.plugin.manager import get_registry
    from critera.solver.chunks import _chunk_task, plugin_list

    problem = load_problem(CIRCLE).with_overrides(dt=0.05)
    blob = pickle.dumps(problem)
    mine = plugin_list(get_registry())
    steps = _chunk_task(blob, "numpy", problem.accuracy, 0, None, [0.0], [0.05], mine)
    assert [s.status for s in steps] == ["ok"]
    with pytest.raises(CriteraError) as err:
        _chunk_task(blob, "numpy", problem.accuracy, 0, None, [0.0], [0.05],
                    mine + ["joint_limits 0.1.0"])
    assert "other plugins" in str(err.value) and "joint_limits 0.1.0 here" in str(err.value)
