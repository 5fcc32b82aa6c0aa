"""facecore stays free of Qt and VTK, so it is scriptable and testable headless."""
import subprocess
import sys

FORBIDDEN = ("PySide6", "vtk", "vtkmodules", "pyvista", "pyvistaqt", "app")


def test_facecore_imports_no_gui_or_vtk():
    code = ("import sys, facecore, facecore.cli; "
            f"bad = [m for m in {FORBIDDEN!r} if m in sys.modules]; print(','.join(bad))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "", f"facecore imported {result.stdout.strip()}"


def _imports(path):
    for line in path.read_text().splitlines():
        stripped = line.strip()
        if stripped.startswith(("import ", "from ")):
            yield stripped, stripped.split()[1]


def test_facecore_sources_do_not_name_gui_modules():
    """The model names neither Qt nor VTK; rendering.py, the one module that renders, may name
    pyvista but never Qt, and only the command line and the batch worker import rendering.py (fc.render
    loads it lazily)."""
    from pathlib import Path

    import facecore

    root = Path(facecore.__file__).parent
    offenders = []
    for path in root.rglob("*.py"):
        allowed = {"pyvista", "vtk", "vtkmodules"} if path.name == "rendering.py" else set()
        for stripped, module in _imports(path):
            top = module.split(".")[0]
            if top in FORBIDDEN and top not in allowed:
                offenders.append(f"{path.name}: {stripped}")
            # the batch worker renders in its own processes (one cached renderer each), lazily
            renders = path.name in ("__init__.py", "cli.py") or (path.parent.name, path.name) == ("batch", "worker.py")
            if "rendering" in module.split(".") and not renders:
                offenders.append(f"{path.name}: {stripped}")
    assert not offenders


def test_batch_loads_neither_dask_nor_vtk_on_import():
    code = ("import sys, facecore as fc; fc.batch.load_spec; "
            "print([m for m in ('distributed', 'dask', 'vtkmodules', 'pyvista') if m in sys.modules])")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_numba_loads_only_with_the_first_transform():
    """numba costs about half a second to import: facecore's import does not pay it, the first
    transform does (and then runs its compiled kernel)."""
    code = ("import sys, numpy as np, facecore as fc, facecore.cli; before = 'numba' in sys.modules; "
            "out = fc.guided_translation(np.zeros((4, 3)), fc.Region([1, 2], 4), [0, 0, 0], [1, 2, 3], 0.5); "
            "print(before, 'numba' in sys.modules, out[1].tolist())")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.split() == ["False", "True", "[0.5,", "1.0,", "1.5]"]


def test_render_loads_vtk_only_when_called():
    code = ("import sys, facecore as fc; assert callable(fc.render); "
            "print('vtkmodules' in sys.modules or 'pyvista' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"


# what importing the model must not load: each costs from a few tenths of a second to seconds,
# and the editor's window waits for ``import facecore`` (scipy alone was a second of it)
HEAVY = ("scipy", "trimesh", "matplotlib", "pyvista", "vtkmodules", "ai_edge_litert", "tensorflow", "dask", "numba",
         "distributed", "bokeh", "PIL", "imageio_ffmpeg", "pocketsphinx")


def test_importing_facecore_loads_no_heavy_library():
    """scipy and the rest load on first use (facecore._lazy, imports inside functions), in a fresh
    process so that nothing imported by other tests hides one."""
    code = ("import sys, facecore, facecore.cli; "
            f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "", f"import facecore loaded {result.stdout.strip()}"


def test_lazy_scipy_is_imported_on_first_use_and_gives_the_same_results():
    code = ("import sys, numpy as np, facecore as fc\n"
            "from facecore import topology\n"
            "assert 'scipy' not in sys.modules\n"
            "points = np.random.default_rng(0).random((500, 3))\n"
            "tree = topology.cKDTree(points)\n"
            "assert 'scipy.spatial' in sys.modules\n"
            "from scipy.spatial import cKDTree\n"
            "from scipy import sparse\n"
            "assert type(tree) is cKDTree and topology.sparse.csr_matrix is sparse.csr_matrix\n"
            "assert 'not imported' not in repr(topology.sparse)\n"
            "queries = np.random.default_rng(1).random((50, 3))\n"
            "near = tree.query(queries)[1]\n"
            "brute = np.argmin(((queries[:, None] - points[None]) ** 2).sum(axis=2), axis=1)\n"
            "print(np.array_equal(near, brute))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "True"
