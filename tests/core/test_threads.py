"""facecore runs OpenBLAS on one thread (see facecore/_threads.py) in the editor, the CLI and
scripts that import it first, and a value the user set wins."""
import os
import subprocess
import sys

import pytest

# numpy's own OpenBLAS (the scipy-openblas64 build numpy's wheels carry), asked how many threads it runs
QUERY = """
import ctypes, glob, os, numpy
libs = glob.glob(os.path.join(os.path.dirname(numpy.__file__), os.pardir, "numpy.libs", "libscipy_openblas64_*.so"))
print(ctypes.CDLL(libs[0]).scipy_openblas_get_num_threads64_() if libs else "none")
"""


def _threads(first_import: str, **env) -> str:
    # OpenBLAS also reads these; a test elsewhere in the same run may have set them (Dask does)
    ignored = {"OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"}
    environ = {k: v for k, v in os.environ.items() if k not in ignored} | env
    done = subprocess.run([sys.executable, "-c", first_import + QUERY], capture_output=True, text=True, env=environ,
                          timeout=120, check=True)
    answer = done.stdout.split()[-1]
    if answer == "none":
        pytest.skip("this numpy does not carry scipy-openblas")
    return answer


@pytest.mark.parametrize("first_import", ["import facecore", "import facecore.cli", "import app.mainwindow"])
def test_blas_runs_on_one_thread_where_facecore_is_imported_first(first_import):
    assert _threads(first_import) == "1"


def test_a_thread_count_the_user_set_wins():
    assert _threads("import facecore", OPENBLAS_NUM_THREADS="2") == "2"
    if (os.cpu_count() or 1) >= 2:
        assert _threads("import numpy") == str(min(os.cpu_count(), 64))   # numpy alone: a thread a core
