"""Shared fixtures: small hand-made meshes and the built-in actors."""
from __future__ import annotations

import pytest
from facehelpers import grid_actor

import facecore as fc


@pytest.fixture
def grid():
    return grid_actor()


@pytest.fixture(scope="session")
def ada():
    return fc.builtin_actor("ada")


@pytest.fixture(scope="session")
def bruno():
    return fc.builtin_actor("bruno")
