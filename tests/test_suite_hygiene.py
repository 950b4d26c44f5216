"""The suite's own hygiene: tests that cannot fail are found by a static scan of tests/ (no test is run).

Three rules, each a pattern of the AST of every ``tests/**/*.py`` file:

1. **Membership in a whole vocabulary.** ``assert x in C`` (anywhere in an assert, also inside ``all(...)`` or
   ``and``) where ``C`` is a literal tuple, list or set of strings holding every value of one of the model's
   closed vocabularies: the verdicts ``go`` / ``no-go`` or the regimes ``snow`` / ``ground`` / ``immobilized``
   (the non-empty codes of ``snowwheel.sweeps.fields.VERDICTS`` and ``REGIMES``; the test checks the two lists
   agree). Every answer of the model is in such a container, so the assert cannot fail. A container that leaves
   one value out (``regime in ("snow", "ground")``: not immobilized) can fail and is not flagged.
2. **Early return in a hypothesis test.** A ``return`` statement in the body of a function decorated with
   ``@given`` (nested functions aside): an example that returns early passes whatever it found, so a test that
   returns on every example passes with every case failing.
3. **Skips of core features.** ``pytest.importorskip`` of a module of the core dependencies
   (``[project].dependencies`` of pyproject.toml: installed wherever snowwheel is), and ``pytest.skip`` where
   the condition is the code under test: in an ``except`` of a snowwheel error (``snowwheel.errors``), or in an
   ``if`` whose test calls a helper of the test module or a name imported from snowwheel. A skip on the
   environment (an optional extra, a capability of the machine such as Pillow's libtiff or a bind mount) is
   not flagged.

On main before issue 28 (commit e983ef8) the scan found 12: 4 of rule 1, 3 of rule 2 and 5 of rule 3; now 0.
"""
from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[1]
TESTS = ROOT / "tests"

VOCABULARIES = {"verdicts": frozenset({"go", "no-go"}),
                "regimes": frozenset({"snow", "ground", "immobilized"})}
SNOWWHEEL_ERRORS = frozenset({"SnowwheelError", "InputError", "UnknownNameError", "EquilibriumError"})


def core_modules() -> frozenset[str]:
    """Import names of the core dependencies (pyproject.toml [project].dependencies)."""
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    return frozenset(re.split(r"[<>=!~\[ ;]", d, maxsplit=1)[0].strip().lower().replace("-", "_") for d in deps)


def _is_given(fn: ast.AST) -> bool:
    for d in getattr(fn, "decorator_list", ()):
        f = d.func if isinstance(d, ast.Call) else d
        if (isinstance(f, ast.Name) and f.id == "given") or (isinstance(f, ast.Attribute) and f.attr == "given"):
            return True
    return False


def _string_literals(node: ast.AST) -> frozenset[str] | None:
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)) and node.elts and all(
            isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts):
        return frozenset(e.value for e in node.elts)
    return None


def _is_pytest(call: ast.Call, attr: str) -> bool:
    f = call.func
    return isinstance(f, ast.Attribute) and f.attr == attr and isinstance(f.value, ast.Name) and f.value.id == "pytest"


def _own_returns(fn: ast.FunctionDef):
    """The return statements of fn itself (not of functions or lambdas defined in it)."""
    stack = list(fn.body)
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Return):
            yield n
        if not isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            stack.extend(ast.iter_child_nodes(n))


def _local_names(tree: ast.Module) -> set[str]:
    """Functions defined at module level and names imported from snowwheel: calls to them are the code under test."""
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
    for n in ast.walk(tree):
        if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("snowwheel"):
            names |= {a.asname or a.name for a in n.names}
        elif isinstance(n, ast.Import):
            names |= {a.asname or a.name.split(".")[0] for a in n.names if a.name.startswith("snowwheel")}
    return names


def _calls_under_test(test: ast.AST, local: set[str]) -> bool:
    for c in ast.walk(test):
        if isinstance(c, ast.Call):
            f = c.func
            while isinstance(f, ast.Attribute):
                f = f.value
            if isinstance(f, ast.Name) and f.id in local:
                return True
    return False


def _handler_names(h: ast.ExceptHandler) -> set[str]:
    if h.type is None:
        return set()
    types = h.type.elts if isinstance(h.type, ast.Tuple) else [h.type]
    return {t.id if isinstance(t, ast.Name) else getattr(t, "attr", "") for t in types}


def scan_file(path: Path, core: frozenset[str], root: Path = TESTS) -> list[tuple[str, str, int, str]]:
    """(rule, file, line, text) for each finding in one test file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    rel = str(path.relative_to(root))
    out = []
    local = _local_names(tree)

    def add(rule, node, what):
        out.append((rule, rel, node.lineno, what))

    # rule 1
    for a in ast.walk(tree):
        if not isinstance(a, ast.Assert):
            continue
        for c in ast.walk(a.test):
            if isinstance(c, ast.Compare) and len(c.ops) == 1 and isinstance(c.ops[0], ast.In):
                values = _string_literals(c.comparators[0])
                if values is None:
                    continue
                for name, vocab in VOCABULARIES.items():
                    if vocab <= values:
                        add("whole-vocabulary", c, f"{ast.unparse(c)} (every value of the {name})")
    # rule 2
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)) and _is_given(fn):
            for r in _own_returns(fn):
                add("hypothesis-return", r, f"return in @given test {fn.name}")
    # rule 3
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    for c in ast.walk(tree):
        if not isinstance(c, ast.Call):
            continue
        if _is_pytest(c, "importorskip") and c.args and isinstance(c.args[0], ast.Constant):
            mod = str(c.args[0].value).split(".")[0].lower()
            if mod in core:
                add("core-skip", c, f"importorskip({mod!r}): a core dependency")
        elif _is_pytest(c, "skip"):
            node = c
            while node in parents:
                node = parents[node]
                if isinstance(node, ast.ExceptHandler) and _handler_names(node) & SNOWWHEEL_ERRORS:
                    add("core-skip", c, f"skip in except {sorted(_handler_names(node))}")
                    break
                if isinstance(node, ast.If) and _calls_under_test(node.test, local):
                    add("core-skip", c, f"skip if {ast.unparse(node.test)}")
                    break
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    break
    return sorted(out, key=lambda f: f[2])


def scan(tests: Path = TESTS, core: frozenset[str] | None = None) -> list[tuple[str, str, int, str]]:
    core = core_modules() if core is None else core
    found = []
    for p in sorted(tests.rglob("*.py")):
        found += scan_file(p, core, tests)
    return found


def test_the_vocabularies_are_the_models():
    from snowwheel.sweeps import fields
    assert VOCABULARIES["verdicts"] == set(fields.VERDICTS) - {""}
    assert VOCABULARIES["regimes"] == set(fields.REGIMES) - {""}


def test_the_rules_find_what_they_describe(tmp_path):
    """Each rule on a file made to break it, and not on its near misses."""
    bad = tmp_path / "tests" / "test_bad.py"
    bad.parent.mkdir()
    bad.write_text(
        "import pytest\nfrom hypothesis import given\nfrom snowwheel.errors import UnknownNameError\n"
        "from snowwheel import drive\n"
        "def helper():\n    return True\n"
        "def test_a(r):\n    assert r.verdict in ('go', 'no-go') and r.reason\n"
        "    assert all(p.regime in ['immobilized', 'snow', 'ground'] for p in r.passes)\n"
        "    assert r.regime in ('snow', 'ground')\n"          # leaves immobilized out: can fail
        "    assert r.verdict in ('go',)\n"
        "@given(x=1)\ndef test_b(x):\n    def inner():\n        return 1\n    if x:\n        return\n"
        "def test_c():\n    pint = pytest.importorskip('pint')\n    pytest.importorskip('fastapi')\n"
        "    try:\n        drive()\n    except UnknownNameError:\n        pytest.skip('no tyre')\n"
        "    if not helper():\n        pytest.skip('helper')\n"
        "    if not features.check('x'):\n        pytest.skip('environment')\n")
    found = scan(tmp_path / "tests", core=frozenset({"pint", "numpy"}))
    rules = [(r, line) for r, _, line, _ in found]
    assert rules == [("whole-vocabulary", 8), ("whole-vocabulary", 9), ("hypothesis-return", 17),
                     ("core-skip", 19), ("core-skip", 24), ("core-skip", 26)], found


def test_no_test_of_the_suite_cannot_fail():
    found = scan()
    assert found == [], "\n".join(f"{f}:{line}: {rule}: {what}" for rule, f, line, what in found)
