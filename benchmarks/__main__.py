"""Run every benchmark and print its tables: ``python -m benchmarks``."""
import platform
import sys

import numpy as np

from . import (
    bench_animation,
    bench_app,
    bench_batch,
    bench_dense,
    bench_face,
    bench_files,
    bench_foundation,
    bench_lipsync,
    bench_morph,
    bench_startup,
)

SUITES = {"foundation": bench_foundation.run, "morph": bench_morph.run, "dense": bench_dense.run,
          "animation": bench_animation.run, "files": bench_files.run, "lipsync": bench_lipsync.run,
          "app": bench_app.run, "face": bench_face.run,
          "batch": bench_batch.run, "startup": bench_startup.run}


def main(argv=None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or list(SUITES)
    print(f"Python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}\n")
    for name in names:
        if name not in SUITES:
            print(f"unknown benchmark {name!r}; choose from {', '.join(SUITES)}", file=sys.stderr)
            return 2
        print(SUITES[name]())
    return 0


if __name__ == "__main__":
    sys.exit(main())
