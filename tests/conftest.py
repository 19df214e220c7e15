"""Shared fixtures: one quick reproduction per test session (reproduce and notebooks read it)."""

import pytest

from sandbox.reproduce import reproduce


@pytest.fixture(scope="session")
def quick_reproduction(tmp_path_factory):
    """``reproduce --scale quick`` into a temporary folder, made once (about 10 s)."""
    return reproduce("quick", tmp_path_factory.mktemp("quick-figures"), workers=2)
