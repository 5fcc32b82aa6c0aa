"""Batch work on dask.distributed: ``facecore batch SPEC.toml`` and ``fc.batch.run(spec)``.

Three jobs (``facecore.batch.jobs``): ``register`` a folder of scans onto a template,
``synthesize`` a dataset of faces with exact ground truth, ``render`` takes x actors into
videos. Resumable through a manifest of finished items (``manifest``), fault-tolerant (atomic
outputs, bounded retries), from a LocalCluster on a laptop to any dask cluster (``runner``).
Importing this package loads neither dask nor VTK: ``run`` does, when called.
"""
from .items import Item
from .manifest import Manifest
from .spec import Spec, load_spec, parse_spec


def run(spec, client=None, **options):
    """Run a batch spec (a Spec or a TOML path) on ``client`` or a new LocalCluster (see
    ``facecore.batch.runner.run`` for the options); returns a ``Summary``."""
    from .runner import run as _run

    return _run(spec, client=client, **options)


__all__ = ["Item", "Manifest", "Spec", "load_spec", "parse_spec", "run"]
