"""Where the project's resources live (built-in actors, the expression library, models)."""
from __future__ import annotations

import os
from pathlib import Path


def resources_folder() -> Path:
    """The resources/ folder beside the package (or $HUMANFACTORY_RESOURCES)."""
    override = os.environ.get("HUMANFACTORY_RESOURCES")
    return Path(override) if override else Path(__file__).resolve().parent.parent / "resources"
