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
