# SPDX-License-Identifier: Apache-2.0
"""Where the suite finds the repository, the shared data and the tools."""
import os

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.environ.get("ACAL_DATA", os.path.join(ROOT, "..", "shared", "data"))
BIN = os.environ.get("ACAL_BIN", os.path.join(ROOT, "build", "bin"))


@pytest.fixture
def tool():
    """The path of a built tool; a missing one fails the test (never a skip)."""
    def path(name):
        p = os.path.join(BIN, name)
        assert os.access(p, os.X_OK), f"{p} not built (make {os.path.relpath(p, ROOT)})"
        return p
    return path


@pytest.fixture
def data():
    def path(*parts):
        p = os.path.join(DATA, *parts)
        assert os.path.exists(p), f"{p} missing (the shared data, ACAL_DATA)"
        return p
    return path
