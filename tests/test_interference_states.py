"""The states the bounder hands on to the constraints classified after (``ictx.states_so_far``):
the leg interference and the keep-out volumes read the leg limits' states from there instead
of classifying them again, with the same answers as without them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import critera.builtin.constraints as builtin_constraints
from critera.api import load_problem
from critera.evaluation import ProblemFunctions
from critera.intervals import compare
from critera.plugin.specs import StatesSoFar
from critera.solver.bounding import Bounder

POSE = Path(__file__).resolve().parents[1] / "examples" / "paper" / "pose.toml"


def _boxes():
    edges = np.linspace(-np.pi, np.pi, 721)
    return edges[:-1], edges[1:]


def _count_workspace(monkeypatch):
    calls = []
    real = builtin_constraints._squared_limits

    def counted(ictx):
        calls.append(ictx.n)
        return real(ictx)

    monkeypatch.setattr(builtin_constraints, "_squared_limits", counted)
    return calls


def test_workspace_is_classified_once_per_bounder_batch_with_the_legs(monkeypatch):
    funcs = ProblemFunctions(load_problem(POSE))
    names = [c.name for c in funcs.constraints]
    assert "leg_interference" in names and "keepout" in names and "workspace" in names
    lo, hi = _boxes()
    calls = _count_workspace(monkeypatch)
    b = Bounder(funcs)(lo, hi, 0.0, 0.0, criterion=False)
    assert calls == [lo.size]  # once: the legs and the volumes read its states
    ws = names.index("workspace")
    # the boxes the leg limits rule out: both leg constraints leave them undecided
    out = b.cls[:, ws] == compare.FALSE
    assert out.any() and (b.status == compare.FALSE).any()
    for name in ("leg_interference", "keepout"):
        assert np.all(b.cls[out, names.index(name)] == compare.UNDECIDED)


def test_states_handed_on_give_the_same_answers_as_classifying_again(monkeypatch):
    funcs = ProblemFunctions(load_problem(POSE))
    lo, hi = _boxes()
    b = Bounder(funcs)(lo, hi, 0.0, 0.0, criterion=False)
    # the same constraints, one by one on a fresh context with nothing handed on
    ictx = funcs.interval_context(funcs.backend.wrap(lo, hi),
                                  funcs.backend.wrap(np.zeros(lo.size), np.zeros(lo.size)))
    assert getattr(ictx, "states_so_far", None) is None
    alone = np.column_stack([np.asarray(c.classify(ictx), np.int8) for c in funcs.constraints])
    assert np.array_equal(alone, b.cls)


def test_states_so_far_is_read_only():
    s = StatesSoFar(["workspace"], np.zeros((3, 1), np.int8))
    assert s.get("workspace").shape == (3,) and s.get("keepout") is None
    try:
        s.states[0, 0] = 1
    except ValueError:
        pass
    else:
        raise AssertionError("states_so_far is writable")


def test_boxes_proved_on_a_parent_are_not_enclosed_again(monkeypatch):
    """With the legs' constraints proved on a parent for part of the boxes (``known``),
    only the others are enclosed for them, and every state is the one the whole batch
    gets without ``known``."""
    import critera.builtin.interference as interference

    funcs = ProblemFunctions(load_problem(POSE))
    names = [c.name for c in funcs.constraints]
    lo, hi = _boxes()
    full = Bounder(funcs)(lo, hi, 0.0, 0.0, criterion=False)
    legs = [names.index("leg_interference"), names.index("keepout")]
    proved = np.all(full.cls[:, legs] == compare.TRUE, axis=1)
    assert 10 < proved.sum() < lo.size - 10
    known = np.zeros_like(full.cls)
    known[np.ix_(proved, legs)] = compare.TRUE
    sizes = []
    real = interference.pair_gaps

    def counted(ictx, **kw):
        sizes.append(ictx.n)
        return real(ictx, **kw)

    monkeypatch.setattr(interference, "pair_gaps", counted)
    b = Bounder(funcs)(lo, hi, 0.0, 0.0, known=known, criterion=False)
    assert np.array_equal(b.cls, full.cls) and np.array_equal(b.status, full.status)
    # the boxes left: neither proved for the legs nor ruled out by the leg limits or the
    # singularity distance (classified before them)
    before = [names.index(k) for k in ("workspace", "singularity") if k in names]
    ruled = np.any(full.cls[:, before] == compare.FALSE, axis=1)
    assert 0 < sizes[0] < lo.size // 2
    assert sizes == [int((~proved & ~ruled).sum())]
