"""facecore stays free of Qt and VTK, so it is scriptable and testable headless."""
import subprocess
import sys

FORBIDDEN = ("PySide6", "vtk", "vtkmodules", "pyvista", "pyvistaqt", "app")


def test_facecore_imports_no_gui_or_vtk():
    code = ("import sys, facecore, facecore.cli; "
            f"bad = [m for m in {FORBIDDEN!r} if m in sys.modules]; print(','.join(bad))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "", f"facecore imported {result.stdout.strip()}"


def test_facecore_sources_do_not_name_gui_modules():
    from pathlib import Path

    import facecore

    root = Path(facecore.__file__).parent
    offenders = []
    for path in root.rglob("*.py"):
        for line in path.read_text().splitlines():
            stripped = line.strip()
            if stripped.startswith(("import ", "from ")):
                module = stripped.split()[1].split(".")[0]
                if module in FORBIDDEN:
                    offenders.append(f"{path.name}: {stripped}")
    assert not offenders
