"""The package's layer contracts (pyproject.toml [tool.importlinter], docs/architecture.md), checked by
import-linter: no import runs back up the layers, and no physics package imports a CLI, terminal or figure
library. The test fails when either contract is broken, naming the offending import chain."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _lint_imports() -> list[str]:
    exe = Path(sys.executable).with_name("lint-imports")
    return [str(exe)] if exe.exists() else [shutil.which("lint-imports") or "lint-imports"]


def test_layer_contracts_kept():
    run = subprocess.run(_lint_imports() + ["--config", str(ROOT / "pyproject.toml"), "--no-cache"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    assert "0 broken" in run.stdout
    # every contract was read and kept (a config that lost a contract would also report 0 broken)
    import tomllib
    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    assert run.stdout.count(" KEPT") == len(contracts) >= 3, run.stdout[-2000:]


def test_contract_lists_every_subpackage():
    """A new subpackage must be placed in the layers: one left out would escape the contract."""
    import tomllib
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"][0]
    named = {name.strip() for layer in cfg["layers"] for name in layer.split("|")}
    pkg = ROOT / "src" / "snowwheel"
    present = {p.name for p in pkg.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    present |= {p.stem for p in pkg.glob("*.py") if p.stem != "__init__"}
    assert present - named == set()
    assert named - present == set()
