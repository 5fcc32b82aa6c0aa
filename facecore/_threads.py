"""One BLAS thread unless the user says otherwise, set before numpy (or scipy) loads OpenBLAS.

facecore's matrix products are tall and thin: (N, 3) points times a (3, 3) turn, (N, k) rig
weights. OpenBLAS splits such a product over its threads, and the hand-over costs more than
the work: measured on this project's 2-core machine under load, ``(105k, 3) @ (3, 3)`` took
75 ms on two threads and 7 ms on one, and face detection on a 105k-vertex face 1.7-2.1 s
against 1.1-1.3 s. Dask's worker processes (one a core) and the test runner's two workers
would also oversubscribe the cores. The correspondence's sparse solves do not use BLAS
threads, so nothing measured here got slower.

A value the user set (``OPENBLAS_NUM_THREADS=2 python ...``) wins; it takes effect only when
facecore is imported before numpy, as the editor, the CLI and the batch workers do.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
