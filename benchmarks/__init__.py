"""Human Factory's benchmarks (``python -m benchmarks [suite ...]``).

facecore is imported first, before numpy loads OpenBLAS, so the benchmarks run with one BLAS
thread as the editor, the CLI and the batch workers do (``facecore/_threads.py``): on two
threads a face detection took 1.7-2.1 s against 1.1-1.3 s.
"""
import facecore  # noqa: F401
