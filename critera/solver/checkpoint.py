"""Checkpoints of long trajectory runs: a JSON-lines file that ``--resume`` can trust.

The first line is a header: the format, a hash per input of the run
(:func:`input_hashes`: robot, criterion, tool path, load, settings, and the loaded
plugins that contributed anything, with their versions), the plugins in clear and the
number of chunks.  Then one line per certified chunk, ``{"chunk": i, "steps": [...],
"hash": h}``, where ``h`` hashes the line's content together with the run's input
hashes (:func:`line_hash`).

Guarantees on ``--resume`` (:class:`Checkpoint`):

* a header that is not a critera checkpoint of this format, or that was written for
  other inputs (other plugins included) or another chunk plan, is an
  :class:`~critera.errors.InputError` naming what differs; nothing is resumed;
* every chunk line is validated on its own (:mod:`critera.solver.checkpoint_lines`):
  its shape, its chunk id, its steps (types, finiteness, ordered brackets within ε on
  ``ok`` steps, φ inside its range), their tiling of the chunk's T-span, and its hash.
  Only lines that pass are trusted; any other line — a line cut short by a kill
  included — is reported through ``notify`` (a
  :class:`~critera.solver.events.CheckpointRejected` event, naming the line, the chunk
  and why) and its chunk is solved again.  No content of a line raises;
* when a line was rejected (or the file does not end with a newline), the file is
  rewritten atomically with the header and the trusted lines only, before new chunks
  are appended, so a rejected line is reported once and a cut line never swallows the
  next one.

The hash detects edits and damage, not a deliberate forgery (whoever can edit the
file can recompute it); the content checks apply to every line regardless.
"""

from __future__ import annotations

import hashlib
import json
import os

import numpy as np

from critera.solver.checkpoint_lines import (BadLine, ChunkPlan, line_hash, parse_chunk_line,
                                             step_from_json)
from critera.solver.events import CheckpointRejected
from critera.solver.result import TrajectoryStep

__all__ = ["CHECKPOINT_FORMAT", "Checkpoint", "ChunkPlan", "input_hashes", "line_hash",
           "plugin_list", "step_from_json"]

CHECKPOINT_FORMAT = 2


def plugin_list(registry) -> list[str]:
    """``"name version"`` of each loaded plugin that registered anything, sorted."""
    if registry is None:
        return []
    return [f"{name} {version}" for name, version in registry.contributors()]


def input_hashes(problem, accuracy: float, seed: int, width_min, chunk_steps: int,
                 backend: str, registry=None) -> dict[str, str]:
    """A hash per input of the run: the robot, the criterion, the tool path, the load,
    the settings and the plugins of ``registry`` that contributed records (every value
    that changes the steps)."""
    from critera import __version__

    def h(obj) -> str:
        return hashlib.sha256(repr(obj).encode()).hexdigest()[:16]

    r = problem.robot
    tr = problem.trajectory
    table = tr.table
    path = ({k: str(v) for k, v in sorted(tr.exprs.items())} if table is None else
            hashlib.sha256(b"".join(np.ascontiguousarray(table.coord(k)).tobytes()
                                    for k in ("x", "y", "z", "psi", "theta"))
                           + np.ascontiguousarray(table.T).tobytes()).hexdigest())
    return {
        "robot": h((r.base.tolist(), r.platform.tolist(), r.leg_min.tolist(), r.leg_max.tolist(),
                    sorted(map(str, r.tables.items())))
                   + ((r.cert_leg_min.tolist(), r.cert_leg_max.tolist()) if r.has_tolerances
                      else ()) + _bodies(r)),
        "criterion": h(str(problem.criterion.expr)),
        "trajectory": h((path, tr.T0, tr.T1, tr.dt, tr.dt_min)),
        "wrench": h(sorted((k, str(v)) for k, v in problem.wrench.exprs.items())),
        "settings": h((float(accuracy), float(problem.det_min)
                       if not problem.det_rel_min else ("det_rel_min", float(problem.det_rel_min)), int(seed), width_min,
                       int(chunk_steps), backend, __version__,
                       sorted(map(str, problem.extra.items())))
                      # a hard limit on the criterion is one more constraint
                      + (() if problem.criterion_max is None else (problem.criterion_max,))),
        "plugins": h(plugin_list(registry)),
    }


def _bodies(robot) -> tuple:
    """The legs as bodies, the keep-outs and the clearances certified (tolerance margins
    included), for the robot's hash: ``()`` for a robot without ``[legs]``."""
    if robot.legs is None:
        return ()
    from critera.model.body_margins import body_needs

    legs = robot.legs
    needs = body_needs(robot)
    return ((legs.radius.tolist(), legs.clearance, legs.joint_zone, sorted(legs.zones.items()),
             [(k.name, k.frame, k.kind, k.radius, k.start, k.stop, tuple(k.center), tuple(k.lo),
               tuple(k.hi), k.clearance) for k in robot.keepouts],
             None if needs is None else (needs.pair[1].tolist(),
                                         [n[1].tolist() for n in needs.keepout])),)


def run_key(hashes: dict) -> str:
    """One string standing for all the input hashes of a run."""
    return hashlib.sha256(json.dumps(hashes, sort_keys=True).encode()).hexdigest()


class Checkpoint:
    """A checkpoint file (see the module docstring).  ``done`` maps each trusted chunk to
    its steps; :meth:`add` appends a chunk, flushed and fsync'd (a killed run loses at
    most the chunks in flight)."""

    def __init__(self, path, hashes: dict, plan: ChunkPlan, resume: bool, notify=None,
                 plugins=()):
        self.path = str(path)
        self.hashes = hashes
        self.key = run_key(hashes)
        self.plan = plan
        self.notify = notify
        self.rejected: list[CheckpointRejected] = []
        self.done: dict[int, list[TrajectoryStep]] = {}
        self._fh = None
        header = {"critera_checkpoint": CHECKPOINT_FORMAT, "inputs": hashes,
                  "plugins": list(plugins), "chunks": plan.n_chunks}
        if resume and os.path.exists(self.path):
            lines, complete = _read_lines(self.path)
            if lines:
                self._check_header(lines[0], list(plugins))
                kept = self._read_chunks(lines[1:])
                if self.rejected or not complete:
                    _rewrite(self.path, [lines[0]] + kept)
                self._fh = open(self.path, "a", encoding="utf-8")
                return
        self._fh = open(self.path, "w", encoding="utf-8")
        self._write(header)

    # -- reading -------------------------------------------------------------------
    def _check_header(self, line: str, plugins: list[str]) -> None:
        head = _header(line, self.path)
        inputs = head.get("inputs")
        if not isinstance(inputs, dict):
            raise _error("not a critera checkpoint (its header has no input hashes)", self.path)
        changed = [k for k, v in self.hashes.items() if inputs.get(k) != v]
        if changed:
            raise _error("the checkpoint was written for other inputs: " + ", ".join(changed)
                         + " changed since" + _plugins_note(changed, head, plugins), self.path)
        if head.get("chunks") != self.plan.n_chunks:
            raise _error(f"the checkpoint's header plans {head.get('chunks')!r} chunks, this "
                         f"run {self.plan.n_chunks}: the header was edited or damaged", self.path)

    def _read_chunks(self, lines: list[str]) -> list[str]:
        """Validate each chunk line (line 2 on); return the text of the trusted ones.
        The rejected lines are reported once all are read (so each report can say
        whether its chunk is solved again)."""
        kept, where, bad = [], {}, []
        for lineno, text in enumerate(lines, start=2):
            if not text.strip():
                continue
            try:
                chunk, steps = parse_chunk_line(text, self.plan, self.key)
                if chunk in where:
                    raise BadLine(f"chunk {chunk} is already given by line {where[chunk]}",
                                  chunk, duplicate=True)
            except BadLine as exc:
                bad.append((lineno, exc))
                continue
            where[chunk] = lineno
            self.done[chunk] = steps
            kept.append(text)
        for lineno, exc in bad:
            again = (exc.chunk is not None and not exc.duplicate
                     and 0 <= exc.chunk < self.plan.n_chunks and exc.chunk not in self.done)
            event = CheckpointRejected(self.path, lineno, exc.chunk, exc.reason, again)
            self.rejected.append(event)
            if self.notify is not None:
                self.notify(event)
        return kept

    # -- writing -------------------------------------------------------------------
    def _write(self, obj) -> None:
        self._fh.write(json.dumps(obj) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def add(self, index: int, steps) -> None:
        self.done[index] = steps
        data = [s.to_json() for s in steps]
        self._write({"chunk": index, "steps": data, "hash": line_hash(self.key, index, data)})

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()


def _error(message: str, path: str):
    from critera.errors import InputError

    return InputError("--resume: " + message, path)


def _read_lines(path: str) -> tuple[list[str], bool]:
    """The file's lines (bytes that are not UTF-8 replaced) and whether it ends with a
    newline."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as exc:
        raise _error(f"cannot read the checkpoint: {exc.strerror or exc}", path) from None
    lines = data.decode("utf-8", errors="replace").split("\n")
    complete = data.endswith(b"\n") or not data
    if lines and lines[-1] == "":
        lines.pop()
    return lines, complete


def _header(line: str, path: str) -> dict:
    try:
        head = json.loads(line)
    except ValueError:
        raise _error("not a critera checkpoint (its first line is not JSON)", path) from None
    if not isinstance(head, dict) or "critera_checkpoint" not in head:
        raise _error("not a critera checkpoint (its first line is not a checkpoint header)", path)
    fmt = head["critera_checkpoint"]
    if fmt != CHECKPOINT_FORMAT:
        older = isinstance(fmt, int) and not isinstance(fmt, bool) and 0 < fmt < CHECKPOINT_FORMAT
        why = (f"was written in checkpoint format {fmt} by an older critera" if older else
               f"is of an unknown checkpoint format {fmt!r}")
        raise _error(f"the checkpoint {why}; this critera reads format {CHECKPOINT_FORMAT}: "
                     "run again without --resume", path)
    return head


def _plugins_note(changed: list[str], head: dict, plugins: list[str]) -> str:
    """What differs between the plugins of the header and those loaded now."""
    if "plugins" not in changed:
        return ""
    then = head.get("plugins")
    then = set(map(str, then)) if isinstance(then, list) else set()
    now = set(plugins)
    parts = []
    if now - then:
        parts.append("loaded now, not then: " + ", ".join(sorted(now - then)))
    if then - now:
        parts.append("loaded then, not now: " + ", ".join(sorted(then - now)))
    return (f" ({'; '.join(parts) or 'the plugins differ'}; load the plugins of then with "
            "CRITERA_PLUGINS, or run without --resume)")


def _rewrite(path: str, lines: list[str]) -> None:
    """Replace the file by ``lines`` atomically (a kill leaves the old or the new file)."""
    target = os.path.realpath(path)
    tmp = f"{target}.{os.getpid()}.tmp"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write("".join(line + "\n" for line in lines))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise _error(f"cannot rewrite the checkpoint: {exc.strerror or exc}", path) from None
