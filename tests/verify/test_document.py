"""The JSON document of a verification: its per-move rows made lazily, a chunk at a time,
and written as the same text ``json.dumps`` writes for each row."""

from __future__ import annotations

import json

import numpy as np

from critera.report.writers import write_json
from critera.verify import document
from critera.verify.document import verify_document
from critera.verify.program import VerifyResult


def _result(n, rng):
    upper = rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, size=n)
    upper[rng.random(n) < 0.2] = np.nan
    upper[:4] = [np.inf, -np.inf, -0.0, 5e-324]
    lower = upper - 1.0
    return VerifyResult("p.ngc", "post", "ok", n, np.arange(3, 3 + n, dtype=np.int64),
                        rng.choice(np.array([1, 0, -1], np.int8), size=n), upper, lower, [],
                        {"ok": n, "violated": 0, "undecided": 0}, None, [])


def test_the_rows_are_the_lists_and_the_text_json_dumps_writes(tmp_path, monkeypatch):
    rng = np.random.default_rng(0)
    monkeypatch.setattr(document._PerMove, "CHUNK", 7)  # rows across chunks
    res = _result(50, rng)
    rows = verify_document(res)["per_move"]
    want = [[int(a), int(b), float(u) if np.isfinite(u) else None,
             float(lo) if np.isfinite(lo) else None]
            for a, b, u, lo in zip(res.line, res.seg_status, res.upper, res.lower)]
    assert len(rows) == 50 and list(rows) == want and rows[13] == want[13]
    assert rows[-1] == want[-1] and rows[0] == want[0] and rows[5:20:3] == want[5:20:3]
    assert list(rows.json_items()) == [json.dumps(r) for r in want]
    out = tmp_path / "v.json"
    write_json(out, verify_document(res))
    assert json.loads(out.read_text())["per_move"] == want
