import os
import shutil

import pytest


@pytest.fixture(scope="session")
def cli():
    """Path of the `subgoal` executable (CTest passes it in SUBGOAL_CLI)."""
    path = os.environ.get("SUBGOAL_CLI") or shutil.which("subgoal")
    if not path:
        pytest.fail("SUBGOAL_CLI is not set: run the Python tests through CTest")
    return path
