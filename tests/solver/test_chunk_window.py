"""The chunks sent to a Dask cluster a few at a time: at most ``in_flight(client)``
submitted and not yet collected, every chunk yielded once, the ones left cancelled when
the run stops (a fake client and ``distributed.wait``: no cluster started)."""

from __future__ import annotations

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from critera.solver import chunks  # noqa: E402


class _Future:
    def __init__(self, client, args):
        self.client, self.args, self.cancelled = client, args, False

    def result(self):
        return [("steps of", self.args[5][0])]

    def cancel(self):
        self.cancelled = True


class _Client:
    def __init__(self, threads):
        self.threads, self.live, self.most, self.made = threads, set(), 0, []

    def nthreads(self):
        return {f"w{i}": 1 for i in range(self.threads)}

    def scatter(self, blob, broadcast):
        return "problem"

    def submit(self, fn, *args, key, pure):
        fut = _Future(self, args)
        self.live.add(fut)
        self.made.append(fut)
        self.most = max(self.most, len(self.live))
        return fut


class _Done:
    def __init__(self, done):
        self.done = done


class _Funcs:
    class problem:  # noqa: N801 (a stand-in, pickled)
        pass

    registry = None

    class backend:  # noqa: N801
        name = "numpy"


def _fake_wait(futs, timeout, return_when):
    fut = min(futs, key=lambda f: f.args[5][0])  # the oldest finishes first
    fut.client.live.discard(fut)
    return _Done({fut})


def test_at_most_two_chunks_per_worker_thread_are_in_flight(monkeypatch):
    monkeypatch.setattr(distributed, "wait", _fake_wait)
    monkeypatch.setattr(chunks, "plugin_list", lambda registry: [])
    client = _Client(threads=2)
    t0 = np.arange(0.0, 100.0)
    todo = list(enumerate(chunks.plan_chunks(100, 10)))
    got = list(chunks._dask(client, _Funcs, 1.0, 0, None, todo, t0, t0 + 1.0, None))
    assert chunks.in_flight(client) == 4 and client.most == 4
    assert sorted(i for i, _ in got) == list(range(10)) and len(client.made) == 10
    assert [s for _, s in got] == [[("steps of", 10.0 * i)] for i, _ in got]


def test_a_stopped_run_submits_no_more_and_cancels_what_is_in_flight(monkeypatch):
    monkeypatch.setattr(distributed, "wait", _fake_wait)
    monkeypatch.setattr(chunks, "plugin_list", lambda registry: [])
    client = _Client(threads=1)
    t0 = np.arange(0.0, 100.0)
    run = chunks._dask(client, _Funcs, 1.0, 0, None, list(enumerate(chunks.plan_chunks(100, 10))),
                       t0, t0 + 1.0, None)
    next(run)
    run.close()  # as run_chunks does on Ctrl-C or a limit
    assert len(client.made) == 3  # two in flight, one submitted when the first came back
    assert [f.cancelled for f in client.made] == [False, True, True]
