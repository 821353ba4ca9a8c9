import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
EXAMPLES = REPO / "examples"

# Tests run with the built-ins only unless a test asks for more.
os.environ.setdefault("CRITERA_PLUGINS", "")

# Property tests draw the same examples in every run (CI included), so that a run that
# passed passes again; CRITERA_FUZZ_RANDOM=1 explores new ones (and keeps failures in
# hypothesis' example database).
if not os.environ.get("CRITERA_FUZZ_RANDOM"):
    from hypothesis import settings

    settings.register_profile("critera-ci", derandomize=True, database=None)
    settings.load_profile("critera-ci")



@pytest.fixture
def repo():
    return REPO


@pytest.fixture
def examples():
    return EXAMPLES
