import os
from pathlib import Path

import pytest

# Load this package's plugin only (through its entry point, as an installed user would),
# whatever else is installed in the environment.
os.environ["CRITERA_PLUGINS"] = "arb"

PACKAGE = Path(__file__).resolve().parent.parent
REPO = PACKAGE.parent.parent  # plugins/critera-arb -> the critera checkout


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def pose_toml():
    path = REPO / "examples" / "paper" / "pose.toml"
    if not path.is_file():
        pytest.skip("the critera checkout's examples/ is not next to this package")
    return path
