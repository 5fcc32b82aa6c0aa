"""Shared fixtures: small hand-made meshes and the built-in actors."""
from __future__ import annotations

import facecore as fc  # noqa: I001  first: it sets one BLAS thread before numpy loads OpenBLAS
import pytest
from facehelpers import grid_actor


@pytest.fixture
def grid():
    return grid_actor()


@pytest.fixture(scope="session")
def ada():
    return fc.builtin_actor("ada")


@pytest.fixture(scope="session")
def bruno():
    return fc.builtin_actor("bruno")
