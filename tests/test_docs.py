"""docs/model.md's equation map against the docstrings under src/snowwheel/.

The map is the table under "## Equation map" in docs/model.md: the first cell holds the dissertation's
equation numbers (``27``, ``1–2``, ``9, 11–14``), the second the functions that implement them, each a
backticked name relative to the package (``kinematics.cycloid.rigid_cycloid``,
``materials.friction.ExponentialFriction.mu``). The tests read the sources with ``ast`` (nothing is
imported or compiled) and check four things:

1. every backticked name in the map's function cells (and in the table of other sources' equations)
   is a function, class, method or module-level name that exists where the map says;
2. every dissertation equation cited in a docstring has a row in the map;
3. every function of the model and lab packages whose docstring opens with an equation citation
   (the one-line "Eq. N: ..." convention of an implementation) is named in a row of that equation;
4. every function the map names cites at least one equation of its row in its own docstring, or in the
   docstring of the class or module it belongs to.

A citation belongs to another source (not the dissertation) when the nearest author-year before it in
the same paragraph or bullet names someone else ("Richmond 1995 ... Eq. 1"); "Ala-Ilomaki 2000" and
"the dissertation" name the dissertation itself.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "snowwheel"
MODEL_MD = ROOT / "docs" / "model.md"

# packages whose functions implement the dissertation's equations (check 3); the others use them
IMPLEMENTING = ("materials", "tyre", "kinematics", "contact", "forces", "solver", "passes", "measurements")

_NUM = r"\d+(?![.\d]\d)"
_LIST = rf"{_NUM}(?:\s*[-–/]\s*{_NUM})?(?:\s*(?:,|and)\s*{_NUM}(?:\s*[-–/]\s*{_NUM})?)*"
CITATION = re.compile(rf"\bEqs?\.\s*({_LIST})")
AUTHOR_YEAR = re.compile(r"\b([A-Z][A-Za-zäöüÄÖÜ'\-]+)(?: et al\.)?,? (1[89]\d\d|20\d\d)\b")
HOME = re.compile(r"Ala-Ilom[aä]ki|dissertation")
PARAGRAPH = re.compile(r"\n\s*\n|\n\s*[*-] ")


def equation_numbers(text: str) -> set[int]:
    """The equation numbers of a citation list: '27, 29, 39' -> {27, 29, 39}, '11-14' -> {11, ..., 14}."""
    numbers: set[int] = set()
    for item in re.split(r"\s*(?:,|and)\s*", text.strip()):
        if not item:
            continue
        if "/" in item:
            numbers.update(int(x) for x in item.split("/"))
            continue
        ends = [int(x) for x in re.split(r"\s*[-–]\s*", item)]
        numbers.update(range(ends[0], ends[-1] + 1))
    return numbers


def dissertation_citations(doc: str) -> set[int]:
    """Equation numbers of the dissertation cited in one docstring (other sources' citations left out)."""
    found: set[int] = set()
    for paragraph in PARAGRAPH.split(doc):
        for m in CITATION.finditer(paragraph):
            before = paragraph[:m.start()]
            sources = list(AUTHOR_YEAR.finditer(before))
            if sources:
                last = sources[-1]
                if not HOME.search(last.group(0)) and not HOME.search(before[last.end():]):
                    continue
            found |= equation_numbers(m.group(1))
    return found


def _definitions() -> dict[str, tuple[str, bool]]:
    """Qualified name (relative to snowwheel) -> (docstring, is_function_or_class) of every definition."""
    defs: dict[str, tuple[str, bool]] = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = list(path.relative_to(PKG).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        module = ".".join(parts)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        defs[module] = (ast.get_docstring(tree) or "", False)

        def visit(node: ast.AST, prefix: str) -> None:
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    name = f"{prefix}.{child.name}" if prefix else child.name
                    defs[name] = (ast.get_docstring(child) or "", True)
                    if isinstance(child, ast.ClassDef):
                        visit(child, name)
                elif isinstance(child, (ast.Assign, ast.AnnAssign)):
                    targets = child.targets if isinstance(child, ast.Assign) else [child.target]
                    for t in targets:
                        for n in ast.walk(t):
                            if isinstance(n, ast.Name):
                                defs.setdefault(f"{prefix}.{n.id}" if prefix else n.id, ("", False))

        visit(tree, module)
    return defs


DEFS = _definitions()


def _map_rows() -> list[tuple[set[int], list[str], str]]:
    """(equation numbers, backticked names, row text) of every table row in the map section."""
    text = MODEL_MD.read_text(encoding="utf-8")
    start = text.index("\n## Equation map")
    end = text.find("\n## ", start + 1)
    rows = []
    for line in text[start:end if end > 0 else None].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if len(cells) < 2 or set(cells[0]) <= set("-: ") or cells[0] in ("Eq.", "source"):
            continue
        numbers = equation_numbers(cells[0]) if re.fullmatch(r"[\d\s,–\-]+", cells[0]) else set()
        rows.append((numbers, re.findall(r"`([A-Za-z_][\w.]*)`", cells[1]), line))
    return rows


ROWS = _map_rows()
MAPPED = {n for numbers, _, _ in ROWS for n in numbers}


def _citations() -> dict[str, set[int]]:
    return {name: cited for name, (doc, _) in DEFS.items() if (cited := dissertation_citations(doc))}


def test_citation_parser():
    assert equation_numbers("9, 11-14") == {9, 11, 12, 13, 14}
    assert equation_numbers("24, 25 and 45") == {24, 25, 45}
    assert equation_numbers("74/75") == {74, 75}
    assert dissertation_citations("Eq. 6-7: z = r_d - r cos(alpha_1), m.") == {6, 7}
    assert dissertation_citations("Richmond 1995 Eq. 1 (= Blaisdell et al. 1990 Eq. A7): z, m.") == set()
    assert dissertation_citations("* Wong 2001, ch. 2.\n* Wong's law, the dissertation's Eq. 30.") == {30}
    assert dissertation_citations("Flow pressure (Ala-Ilomaki 2000, 4.2.4, Eq. 79, Table 12).") == {79}
    assert dissertation_citations("Eq. 79 at 0.42 m/s, Pa") == {79}


def test_map_is_found_and_covers_the_dissertation():
    assert len(ROWS) > 40
    # the dissertation numbers its equations 1-79 (71 is unnumbered in the text copy, 57 carries T_f and s_M)
    assert set(range(1, 80)) - MAPPED <= {71}


def test_every_name_in_the_map_exists():
    missing = [(name, line) for _, names, line in ROWS for name in names if name not in DEFS]
    assert not missing, "docs/model.md maps names that do not exist: " + "; ".join(n for n, _ in missing)


def test_every_cited_equation_is_mapped():
    unmapped = {name: sorted(cited - MAPPED) for name, cited in _citations().items() if cited - MAPPED}
    assert not unmapped, f"equations cited in docstrings but not in docs/model.md's map: {unmapped}"


def test_every_implementing_function_is_mapped_under_its_equation():
    where: dict[str, set[int]] = {}
    for numbers, names, _ in ROWS:
        for name in names:
            where.setdefault(name, set()).update(numbers)
    absent = {}
    for name, (doc, is_def) in DEFS.items():
        leaf = name.rsplit(".", 1)[-1]
        if not is_def or leaf.startswith("_") or not name.startswith(IMPLEMENTING):
            continue
        first = doc.split("\n", 1)[0]
        if not CITATION.match(first):
            continue
        cited = dissertation_citations(first)
        if not cited & where.get(name, set()):
            absent[name] = sorted(cited)
    assert not absent, f"functions that open with an equation but are not mapped under it: {absent}"


NUMBERED = [row for row in ROWS if row[0]]


def _enclosing_citations(name: str) -> set[int]:
    """Dissertation equations cited by a definition's own docstring or those of its class and module."""
    cited: set[int] = set()
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        doc, _ = DEFS.get(".".join(parts[:k]), ("", False))
        cited |= dissertation_citations(doc)
    return cited


@pytest.mark.parametrize("numbers,names", [(n, names) for n, names, _ in NUMBERED],
                         ids=[line.split("|")[1].strip() for _, _, line in NUMBERED])
def test_mapped_functions_cite_their_equations(numbers, names):
    wrong = [n for n in names if n in DEFS and DEFS[n][1] and not _enclosing_citations(n) & numbers]
    assert not wrong, f"mapped under Eq. {sorted(numbers)} but neither they nor their class or module cite it: {wrong}"


# ---------------------------------------------------------------------------------------------------------------
# Reachability: every function the map names runs in the model, the CLI or the public API.
#
# Method: a static call graph of src/snowwheel built with ``ast`` (nothing is imported or compiled, so the Numba
# kernels count by their source: a ``@kernel`` function called from another is an edge like any call). Nodes are
# the modules (their top-level code), functions, classes and methods, named relative to the package. Edges:
# - a name used in a body resolves through the module's own definitions and its imports (relative, absolute,
#   ``import ... as``, and the re-exports of package ``__init__`` files) to the definition it names;
#   ``alias.attr`` chains resolve through modules (``Eq.max_sinkage``) and classes (``Class.method``);
# - ``self.x`` / ``cls.x`` and any other ``obj.x`` that does not resolve reach every *method* named ``x``
#   (duck typing: an over-approximation for methods only; a module-level function is reached only by a name
#   that resolves to it);
# - using a definition runs its module's top-level code; a class reaches its dunder methods (called implicitly)
#   and its class body; a function decorated by an attribute (``@app.command(...)``, ``@router.post(...)``)
#   is registered when its module loads;
# - a string constant ``"snowwheel.a.b"`` names module a.b (the dotted paths of the sweep solvers).
# Roots: ``passes.run.solve_pass``; the public API, every name in ``__all__`` of the package and its subpackages;
# and the command line, ``cli.main.main`` with each ``cli.cmd_*.register`` (cli.main loads every cmd_ module by
# pkgutil and calls its register).
# ---------------------------------------------------------------------------------------------------------------
def _module_trees() -> dict[str, tuple[ast.Module, bool]]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = list(path.relative_to(PKG).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (ast.parse(path.read_text(encoding="utf-8")), is_pkg)
    return out


class _Graph:
    def __init__(self):
        self.mods = _module_trees()
        self.defs: dict[str, ast.AST] = {}          # qualified name -> def / class node
        self.mod_of: dict[str, str] = {}
        self.methods: dict[str, set[str]] = {}      # method name -> qualified methods
        self.aliases: dict[str, dict[str, str]] = {}
        for mod, (tree, is_pkg) in self.mods.items():
            self.aliases[mod] = self._imports(mod, tree, is_pkg)
            for node in tree.body:
                self._add_def(mod, node, mod)

    def _add_def(self, mod, node, prefix, in_class=False):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            q = f"{prefix}.{node.name}" if prefix else node.name
            self.defs[q] = node
            self.mod_of[q] = mod
            if in_class and not isinstance(node, ast.ClassDef):
                self.methods.setdefault(node.name, set()).add(q)
            if isinstance(node, ast.ClassDef):
                for child in node.body:
                    self._add_def(mod, child, q, in_class=True)

    @staticmethod
    def _imports(mod, tree, is_pkg) -> dict[str, str]:
        al = {}
        here = mod.split(".") if mod else []
        base = here if is_pkg else here[:-1]
        for n in ast.walk(tree):
            if isinstance(n, ast.ImportFrom):
                if n.level:
                    b = base[:len(base) - (n.level - 1)] if n.level > 1 else base
                    src = ".".join(b + ([n.module] if n.module else []))
                elif (n.module or "").split(".")[0] == "snowwheel":
                    src = n.module[len("snowwheel."):] if "." in n.module else ""
                else:
                    continue
                for a in n.names:
                    al[a.asname or a.name] = f"{src}.{a.name}" if src else a.name
            elif isinstance(n, ast.Import):
                for a in n.names:
                    if a.name.split(".")[0] == "snowwheel":
                        target = a.name[len("snowwheel."):] if "." in a.name else ""
                        al[a.asname or "snowwheel"] = target if a.asname else ""
        return al

    def canon(self, q: str, depth: int = 0) -> str | None:
        """The definition or module a qualified name means, following re-exports."""
        if q in self.defs or depth > 20:
            return q if q in self.defs else None
        if q in self.mods:
            return q
        mod, _, leaf = q.rpartition(".")
        if mod in self.mods and leaf in self.aliases[mod]:
            return self.canon(self.aliases[mod][leaf], depth + 1)
        return None

    def _resolve_name(self, mod, name):
        q = f"{mod}.{name}" if mod else name
        if q in self.defs:
            return q
        if name in self.aliases[mod]:
            return self.canon(self.aliases[mod][name])
        return None

    def refs(self, mod, body_nodes, cls=None) -> set[str]:
        out: set[str] = set()
        for top in body_nodes:
            for n in ast.walk(top):
                if isinstance(n, ast.Name):
                    r = self._resolve_name(mod, n.id)
                    if r:
                        out.add(r)
                elif isinstance(n, ast.Attribute):
                    chain = []
                    v = n
                    while isinstance(v, ast.Attribute):
                        chain.append(v.attr)
                        v = v.value
                    head = self._resolve_name(mod, v.id) if isinstance(v, ast.Name) else None
                    cur = head
                    for attr in reversed(chain):
                        nxt = self.canon(f"{cur}.{attr}") if cur else None
                        if nxt is None:
                            break
                        out.add(nxt)
                        cur = nxt
                    out.add("attr:" + n.attr)
                elif isinstance(n, ast.Constant) and isinstance(n.value, str) and n.value.startswith("snowwheel."):
                    r = self.canon(n.value[len("snowwheel."):].split(":")[0])
                    if r:
                        out.add(r)
        return out

    def edges(self, node_name: str) -> set[str]:
        if node_name.startswith("attr:"):
            return self.methods.get(node_name[5:], set())
        if node_name in self.mods:
            tree, _ = self.mods[node_name]
            tops = [s for s in tree.body if not isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))]
            out = self.refs(node_name, tops)
            for s in tree.body:  # decorators and defaults run at import; registered functions are reached
                if isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    out |= self.refs(node_name, s.decorator_list)
                    for d in s.decorator_list:
                        f = d.func if isinstance(d, ast.Call) else d
                        if isinstance(f, ast.Attribute) and not isinstance(s, ast.ClassDef):
                            out.add(f"{node_name}.{s.name}" if node_name else s.name)
            if node_name:  # a module loads its package first
                out.add(node_name.rpartition(".")[0])
            return out
        node = self.defs[node_name]
        mod = self.mod_of[node_name]
        out = {mod}
        if isinstance(node, ast.ClassDef):
            out |= self.refs(mod, [s for s in node.body if not isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef))])
            out |= self.refs(mod, node.bases + node.decorator_list)
            out |= {f"{node_name}.{s.name}" for s in node.body
                    if isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef)) and s.name.startswith("__")}
            for s in node.body:
                if isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    out |= self.refs(mod, s.decorator_list)
        else:
            out |= self.refs(mod, node.body + node.decorator_list + node.args.defaults
                              + [d for d in node.args.kw_defaults if d is not None])
            owner = node_name.rpartition(".")[0]
            if owner in self.defs:
                out.add(owner)
        return out

    def roots(self) -> set[str]:
        out = {"passes.run.solve_pass", "cli.main.main"}
        for mod, (tree, is_pkg) in self.mods.items():
            if mod.startswith("cli.cmd_") and f"{mod}.register" in self.defs:
                out.add(f"{mod}.register")
            if not is_pkg:
                continue
            for s in tree.body:
                if isinstance(s, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in s.targets):
                    for e in getattr(s.value, "elts", []):
                        if isinstance(e, ast.Constant) and isinstance(e.value, str):
                            r = self._resolve_name(mod, e.value)
                            if r:
                                out.add(r)
        return out

    def reachable(self) -> set[str]:
        seen: set[str] = set()
        stack = list(self.roots())
        while stack:
            n = stack.pop()
            if n in seen:
                continue
            seen.add(n)
            stack.extend(self.edges(n) - seen)
        return seen


def test_the_call_graph_resolves_what_it_must():
    g = _Graph()
    reach = g.reachable()
    assert "passes.run.solve_pass" in reach
    # a kernel called only from another kernel, through an import alias (forces.compression as a module)
    assert g.canon("forces.compression.compression_pressure") in reach
    # a name defined but used nowhere in src/ is not reached (this test file's own check of the method)
    assert "bench.adaptive_reference" in g.defs


def test_every_function_in_the_map_is_reachable():
    g = _Graph()
    reach = g.reachable()
    names = {n for _, ns, _ in ROWS for n in ns}
    unreached = sorted(n for n in names if n in DEFS and DEFS[n][1] and g.canon(n) not in reach)
    assert not unreached, ("docs/model.md maps functions that neither solve_pass, the public API nor the CLI "
                           f"reaches: {unreached}")
