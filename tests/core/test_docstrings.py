"""Every public definition of facecore says what it does (the architecture issue: shapes and
units in docstrings)."""
import ast
from pathlib import Path

import facecore

ROOT = Path(facecore.__file__).parent


def _undocumented(tree: ast.AST, prefix: str = "") -> list[str]:
    missing = []
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            if ast.get_docstring(node) is None:
                missing.append(f"{prefix}{node.name} (line {node.lineno})")
            if isinstance(node, ast.ClassDef):
                missing += _undocumented(node, f"{prefix}{node.name}.")
    return missing


def test_every_public_definition_has_a_docstring():
    missing = {str(p.relative_to(ROOT)): m for p in sorted(ROOT.rglob("*.py"))
               if (m := _undocumented(ast.parse(p.read_text(encoding="utf-8"))))}
    assert not missing, missing


def test_the_check_sees_a_missing_docstring():
    assert _undocumented(ast.parse("def shown(x):\n    return x\n\nclass C:\n    def m(self):\n        pass\n")) == [
        "shown (line 1)", "C (line 4)", "C.m (line 5)"]
