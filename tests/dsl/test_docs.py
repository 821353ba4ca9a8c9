"""The examples of docs/formats.md (criteria and MAPLE sections) parse as documented."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from critera.dsl import parse_criterion, parse_maple

DOC = Path(__file__).resolve().parents[2] / "docs" / "formats.md"


def section(title: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index(f"\n## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start:] if end < 0 else text[start:end]


def blocks(title: str) -> list[str]:
    return re.findall(r"```\n(.*?)```", section(title), re.S)


@pytest.mark.skipif(not DOC.exists(), reason="docs/formats.md not present")
def test_criteria_examples(symbols):
    found = blocks("Criteria files")
    assert len(found) >= 2
    for b in found:
        parse_criterion(b, "doc.crit", symbols)


@pytest.mark.skipif(not DOC.exists(), reason="docs/formats.md not present")
def test_maple_examples(symbols, trajectory_options, wrench_options, wrench_symbols):
    trajectory, wrench = blocks("MAPLE trajectory and wrench files")[:2]
    r = parse_maple(trajectory, "doc.mpl", {"T": symbols["T"]}, **trajectory_options)
    assert {"x", "y", "z", "p", "t"} <= set(r.assignments)
    r = parse_maple(wrench, "doc.mpl", wrench_symbols, **wrench_options)
    assert set(r.assignments) <= {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}
