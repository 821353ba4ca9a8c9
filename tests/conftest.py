import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
EXAMPLES = REPO / "examples"

# Tests run with the built-ins only unless a test asks for more.
os.environ.setdefault("CRITERA_PLUGINS", "")



@pytest.fixture
def repo():
    return REPO


@pytest.fixture
def examples():
    return EXAMPLES
