"""Long tool paths: the steps solved in chunks — in process or on Dask workers —,
checkpointed as they finish, resumable, interruptible, within resource limits.

A *chunk* is a fixed run of ``chunk_steps`` nominal steps (the last one shorter),
solved on its own by :func:`critera.solver.halving.solve_chunk` (halving
included).  The chunking does not depend on how the chunks are run, so a serial run,
a run on N Dask workers and a resumed run give the same steps.  Memory is that of one
chunk (per worker) however long the path.

Stopping early — Ctrl-C / SIGTERM (:class:`KeyboardInterrupt`), ``--time-limit``,
``--max-boxes`` — keeps every chunk already certified; the steps of the chunks not
finished are reported as failed with the reason (``not solved: …``), so the steps
still tile ``[T0, T1]`` and the status is ``partial``.
"""

from __future__ import annotations

import functools
import hashlib
import pickle
import time
from dataclasses import dataclass, field

import numpy as np

from critera.solver.bnb.closing import Status, stopped_status
from critera.solver.halving import solve_chunk, step_grid, summarise
from critera.solver.limits import LimitReached, Limits
from critera.solver.result import TrajectoryStep

CHUNK_STEPS = 200


@dataclass
class Interrupted:
    """Why a run stopped early (kept with the result)."""

    reason: str
    signal: bool  # True for Ctrl-C / SIGTERM (exit code 130)


@dataclass
class ChunkRun:
    """What :func:`run_chunks` returns (as ``scipy.optimize`` returns an ``OptimizeResult``):
    the ``status`` (``ok`` / ``partial`` / ``infeasible``) and ``reason`` of the run, its
    ``steps`` in order, the :class:`Interrupted` record of an early ``stop`` (None: it ran
    to the end) and, with ``resume``, the checkpoint lines ``rejected`` (not trusted: their
    chunks were solved again)."""

    status: str
    steps: list
    reason: str | None = None
    stop: Interrupted | None = None
    rejected: list = field(default_factory=list)


def plan_chunks(n_steps: int, chunk_steps: int = CHUNK_STEPS) -> list[tuple[int, int]]:
    """``[(start, stop), …]``: the nominal steps of each chunk."""
    chunk_steps = max(1, int(chunk_steps))
    return [(i, min(i + chunk_steps, n_steps)) for i in range(0, n_steps, chunk_steps)]


# -- checkpoints: see critera.solver.checkpoint (kept importable from here) ----------

from critera.solver.checkpoint import (  # noqa: E402
    CHECKPOINT_FORMAT,
    Checkpoint,
    ChunkPlan,
    input_hashes,
    plugin_list,
    step_from_json as _step_from_json,  # noqa: F401  (the name of earlier versions)
)

__all__ = ["CHECKPOINT_FORMAT", "Checkpoint", "ChunkPlan", "ChunkRun", "Interrupted", "Limits",
           "input_hashes", "plan_chunks", "run_chunks"]


# -- running the chunks ---------------------------------------------------------------

_WORKER_FUNCS: dict = {}

#: glibc's malloc parameters in a worker (see :func:`tune_malloc`).
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
TRIM_THRESHOLD = 64 * 2**20
MMAP_THRESHOLD = 32 * 2**20
_MALLOC_TUNED = False


def tune_malloc() -> None:
    """Undo the Dask nanny's ``MALLOC_TRIM_THRESHOLD_=65536`` in this worker process.

    With it glibc hands freed memory back to the system at once and maps every array
    over 128 kB afresh: the solver's numpy temporaries then cost page faults, and a
    chunk takes about 1.5× as long (sys time 5× the serial run's).  The thresholds
    are set back to glibc's dynamic maxima (heap trimmed beyond 64 MiB free, arrays
    over 32 MiB mapped).  A no-op where glibc is not the C library.
    """
    global _MALLOC_TUNED
    if _MALLOC_TUNED:
        return
    _MALLOC_TUNED = True
    libc = _glibc()
    if libc is not None:
        libc.mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD)
        libc.mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)


def trim_malloc() -> None:
    """Hand the C heap's free memory back to the system (glibc's ``malloc_trim(0)``): after
    a phase whose temporaries were large, so that the next phase does not start on a heap
    the freed pieces keep big (long paths' post-solve: the resident size would otherwise
    grow phase after phase, though what is live does not).  Nothing computed is touched.
    A no-op where glibc is not the C library."""
    libc = _glibc()
    if libc is not None:
        libc.malloc_trim(0)


@functools.lru_cache(maxsize=1)
def _glibc():
    """The C library, loaded once, where it is glibc (it has ``mallopt`` and
    ``malloc_trim``); None elsewhere (macOS, musl)."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.mallopt, libc.malloc_trim  # noqa: B018  (glibc's own functions)
    except (OSError, AttributeError):
        return None
    return libc


def worker_registry(plugins=None):
    """The default registry of this (Dask worker) process; when ``plugins`` (the client's
    :func:`plugin_list`) is given, it is the worker's own plugin list, else a
    :class:`~critera.errors.CriteraError` names both: a worker with other plugins would
    certify with other constraints."""
    from critera.errors import CriteraError
    from critera.plugin.manager import load_plugins

    registry = load_plugins()  # the worker's own default registry
    if plugins is not None and plugin_list(registry) != list(plugins):
        raise CriteraError("a Dask worker loads other plugins than this process: "
                           f"{', '.join(plugin_list(registry)) or 'none'} on the worker, "
                           f"{', '.join(plugins) or 'none'} here (set CRITERA_PLUGINS alike)")
    return registry


def _chunk_task(problem_bytes: bytes, backend, accuracy, seed, width_min, t0, t1,
                plugins=None, max_boxes=None):
    """Solve one chunk in a worker process (the problem's compiled functions are
    cached per process).  ``plugins`` (:func:`plugin_list` of the client) must be the
    worker's own, else a :class:`~critera.errors.CriteraError` names both: a worker
    with other plugins would certify with other constraints.  ``max_boxes``: the
    worker's share of the limits (the client watches the time limit): the chunk
    raises :class:`LimitReached` when its buffer passes it."""
    from critera.evaluation import ProblemFunctions

    registry = worker_registry(plugins)
    tune_malloc()
    key = hashlib.sha256(problem_bytes).hexdigest() + str(backend)
    funcs = _WORKER_FUNCS.get(key)
    if funcs is None:
        funcs = _WORKER_FUNCS[key] = ProblemFunctions(pickle.loads(problem_bytes), registry,
                                                      backend=backend)
    limits = Limits(max_boxes, None, time.perf_counter()) if max_boxes else None
    return solve_chunk(funcs, accuracy, seed, width_min, np.asarray(t0), np.asarray(t1),
                       limits=limits)


def _serial(funcs, accuracy, seed, width_min, chunks, t0, t1, progress, limits):
    """Solve the chunks in this process, in order; ``progress(size)`` gives the event
    callback of a chunk of ``size`` nominal steps (or None)."""
    for index, (a, b) in chunks:
        cb = progress(b - a) if progress is not None else None
        yield index, solve_chunk(funcs, accuracy, seed, width_min, t0[a:b], t1[a:b], cb, limits)


#: seconds between two checks of the limits while chunks run on Dask workers
DASK_POLL_S = 1.0


def in_flight(client) -> int:
    """How many chunks :func:`_dask` keeps submitted at once: two per worker thread
    (one running, one queued behind it), at least 2."""
    try:
        threads = sum(client.nthreads().values())
    except Exception:  # noqa: BLE001 (a client that cannot say: a safe default)
        threads = 4
    return max(2, 2 * int(threads))


def _dask(client, funcs, accuracy, seed, width_min, chunks, t0, t1, limits):
    """Yield ``(index, steps)`` as the chunks finish on the cluster; the limits are
    checked every DASK_POLL_S seconds, so ``--time-limit`` holds however long a chunk
    runs (the futures left are cancelled).  At most :func:`in_flight` chunks are
    submitted at a time, the next one as one finishes: the client's and the
    scheduler's memory is that of a few chunks, not of the whole path's task list."""
    from distributed import wait

    blob = pickle.dumps(funcs.problem)
    plugins = plugin_list(funcs.registry)  # the workers must load the same
    backend = funcs.backend.name
    problem_future = client.scatter(blob, broadcast=True)
    tag = hashlib.sha256(blob).hexdigest()[:8]
    todo = iter(chunks)
    window = in_flight(client)
    futures: dict = {}

    def submit() -> bool:
        item = next(todo, None)
        if item is None:
            return False
        index, (a, b) = item
        fut = client.submit(_chunk_task, problem_future, backend, accuracy, seed, width_min,
                            t0[a:b].tolist(), t1[a:b].tolist(), plugins,
                            None if limits is None else limits.max_boxes,
                            key=f"critera-chunk-{index}-{tag}", pure=False)
        futures[fut] = index
        return True

    try:
        while len(futures) < window and submit():
            pass
        while futures:
            if limits is not None:
                limits.check(0)  # the time limit (the workers check max_boxes)
            try:
                done = wait(list(futures), timeout=DASK_POLL_S, return_when="FIRST_COMPLETED").done
            except TimeoutError:  # nothing finished within the poll: check the limits again
                continue
            for fut in sorted(done, key=futures.get):
                index = futures.pop(fut)
                steps = fut.result()
                submit()
                yield index, steps
    finally:
        for fut in futures:
            fut.cancel()


def _open_checkpoint(funcs, path, resume, accuracy, seed, width_min, chunk_steps, plan,
                     progress):
    """The :class:`Checkpoint` of a run; on ``--resume`` each line it does not trust is
    sent to ``progress`` as a :class:`~critera.solver.events.CheckpointRejected`."""
    registry = funcs.registry
    hashes = input_hashes(funcs.problem, accuracy, seed, width_min, chunk_steps,
                          funcs.backend.name, registry)
    return Checkpoint(path, hashes, plan, resume, notify=progress, plugins=plugin_list(registry))


def run_chunks(funcs, accuracy: float, seed: int = 0, progress=None, width_min=None, *,
               chunk_steps: int = CHUNK_STEPS, client=None, checkpoint: str | None = None,
               resume: bool = False, max_boxes: int | None = None,
               time_limit: float | None = None) -> ChunkRun:
    """Solve every chunk (see the module docstring); returns a :class:`ChunkRun` (the
    status, steps and reason, and the :class:`Interrupted` record of an early stop or
    None).  With ``resume``, only the checkpoint lines that pass
    :mod:`critera.solver.checkpoint`'s checks are kept; the others are listed in
    ``ChunkRun.rejected`` (and sent to ``progress``) and their chunks solved."""
    from critera.solver.events import TrajectoryProgress

    problem = funcs.problem
    tr = problem.trajectory
    t0, t1 = step_grid(tr.T0, tr.T1, tr.dt)
    chunks = list(enumerate(plan_chunks(t0.size, chunk_steps)))
    t_start = time.perf_counter()
    limits = Limits(max_boxes, time_limit, t_start) if (max_boxes or time_limit) else None
    rejected: list = []
    ckpt = None
    if checkpoint:
        ckpt = _open_checkpoint(funcs, checkpoint, resume, accuracy, seed, width_min,
                                chunk_steps, ChunkPlan([c for _, c in chunks], t0, t1, accuracy),
                                progress)
        rejected = ckpt.rejected
    done: dict[int, list] = dict(ckpt.done) if ckpt else {}
    todo = [c for c in chunks if c[0] not in done]
    n_done_steps = sum(b - a for i, (a, b) in chunks if i in done)
    total = t0.size

    shown = [0.0]  # the count last sent: rounding in the sums of widths never sends less

    def send(done, *rest):
        shown[0] = min(float(total), max(shown[0], float(done)))
        progress(TrajectoryProgress(shown[0], total, *rest, time.perf_counter() - t_start))

    def chunk_progress(size):
        def cb(event):  # the chunk's counts, shifted to the whole path
            send(n_done_steps + event.steps_done, event.steps_failed, event.live_ranges,
                 event.live_cells, event.boxes_evaluated, event.round)
        return cb

    stop = None
    try:
        if client is None:
            runner = _serial(funcs, accuracy, seed, width_min, todo, t0, t1,
                             chunk_progress if progress else None, limits)
        else:
            runner = _dask(client, funcs, accuracy, seed, width_min, todo, t0, t1, limits)
        for index, steps in runner:
            done[index] = steps
            if ckpt is not None:
                ckpt.add(index, steps)
            a, b = chunks[index][1]
            n_done_steps += b - a
            if progress is not None:
                send(n_done_steps, 0, 0, 0, 0, 0)
    except KeyboardInterrupt:
        stop = Interrupted("interrupted (Ctrl-C or SIGTERM)", True)
    except LimitReached as exc:
        stop = Interrupted(str(exc), False)
    finally:
        if ckpt is not None:
            ckpt.close()
    steps = _assemble(chunks, done, t0, t1, stop)
    status, reason = summarise(steps)
    if stop is not None:
        status = stopped_status()
        solved = sum(b - a for i, (a, b) in chunks if i in done)
        _, failed_reason = summarise([s for i, _ in chunks if i in done for s in done[i]])
        reason = (f"{stop.reason}: {solved} of {total} nominal steps solved"
                  + (f"; among them {failed_reason}" if failed_reason else ""))
    return ChunkRun(status, steps, reason, stop, rejected)


def _assemble(chunks, done, t0, t1, stop) -> list[TrajectoryStep]:
    """The steps of the run in order: those of each chunk done, and one failed step
    (``not solved: …``) for each run of consecutive chunks not done — so the result of a
    run stopped early costs memory and time for what was solved, not for the steps
    left (a 10⁷-step path stopped after a few chunks makes a few steps)."""
    why = f"not solved: {stop.reason}" if stop else "not solved"
    steps: list[TrajectoryStep] = []
    gap = None  # the first nominal step of the run of chunks not done
    for index, (a, b) in chunks + [(None, (t0.size, t0.size))]:
        if index in done or index is None:
            if gap is not None:
                lo, hi = float(t0[gap]), float(t1[a - 1])
                steps.append(TrajectoryStep(
                    t0=lo, t1=hi, phi=None, phi_range=None, lower_bound=None, upper_bound=None,
                    status=Status.FAILED, reason=f"T in [{lo:.6g}, {hi:.6g}]: {why}",
                    solved=False))
                gap = None
            steps += done.get(index, [])
        elif gap is None:
            gap = a
    return steps
