"""The package layout: imports run maths <- studies <- report, never back.

``gpcore`` is the paper's mathematics in numpy/scipy; ``gpstudy`` orchestrates
the studies on top of it; ``gpreport`` builds tables, figures and claims from
the studies' results. Checked two ways: statically (every import statement of
every module) and at run time (importing all of gpcore loads nothing else of
ours, nor the reporting libraries).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("gpcore", "gpstudy", "gpreport", "data_synth")

#: what each package may import of the project's packages
ALLOWED = {
    "gpcore": {"gpcore"},
    "data_synth": {"gpcore", "data_synth"},
    "gpstudy": {"gpcore", "gpstudy"},
    "gpreport": {"gpcore", "gpstudy", "gpreport"},
}
#: third-party libraries the maths package must not need
NOT_IN_MATHS = {"pandas", "matplotlib", "snakemake", "OpenEXR", "yaml", "jsonschema", "tabulate"}


def _modules(package: str) -> list[Path]:
    return sorted((ROOT / package).glob("*.py"))


def _imported_roots(path: Path, package: str) -> set[str]:
    """Top-level names of every module ``path`` imports (relative imports resolve to ``package``)."""
    roots = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            roots.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            roots.add(package if node.level else node.module.split(".")[0])
    return roots


@pytest.mark.parametrize("package", PACKAGES)
def test_package_imports_only_what_its_layer_allows(package):
    assert _modules(package), f"{package}/ has no modules"
    for path in _modules(package):
        ours = _imported_roots(path, package) & set(PACKAGES)
        assert ours <= ALLOWED[package], f"{path.relative_to(ROOT)} imports {sorted(ours - ALLOWED[package])}"


def test_maths_package_needs_no_reporting_libraries():
    for path in _modules("gpcore"):
        extra = _imported_roots(path, "gpcore") & NOT_IN_MATHS
        assert not extra, f"{path.relative_to(ROOT)} imports {sorted(extra)}"


def test_importing_all_of_gpcore_loads_nothing_else_of_ours():
    names = [p.stem for p in _modules("gpcore") if p.stem != "__init__"]
    code = (
        "import importlib, sys\n"
        f"for m in {names!r}: importlib.import_module('gpcore.' + m)\n"
        "print(' '.join(sorted({k.split('.')[0] for k in sys.modules})))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    loaded = set(out.stdout.split())
    assert "gpcore" in loaded
    assert not loaded & (set(PACKAGES) - {"gpcore"}), loaded & set(PACKAGES)
    assert not loaded & NOT_IN_MATHS, loaded & NOT_IN_MATHS


def test_layout_check_sees_a_backward_import(tmp_path):
    """The static check is not vacuous: a maths module importing a study module is caught."""
    bad = tmp_path / "bad.py"
    bad.write_text("from gpstudy.learning import learn\nfrom .kernels import make\n")
    roots = _imported_roots(bad, "gpcore")
    assert roots == {"gpstudy", "gpcore"}
    assert roots & set(PACKAGES) - ALLOWED["gpcore"] == {"gpstudy"}
