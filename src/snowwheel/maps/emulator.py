"""The machine's emulator: the full model tabulated once over the axes that vary on the map (depth, density, liquid
water, slope), interpolated per cell, and its error measured against the full model on a random sample of the map's
own cells (docs/maps.md, "The emulator").

The table is a set of **columns**, one per (density, liquid water, slope) node, each the model along depth. Along
depth a column is cut into **segments** of one regime (go; no-go with numbers; no-go without numbers, i.e.
immobilized; failed), their ends bisected on the full model to BOUNDARY_TOL, and refined inside each segment
wherever the model at an interval's midpoint differs from the straight line between its ends by more than
``tol`` x the machine's weight in spare drawbar pull (measured, not guessed from neighbouring differences). Across
the other axes, a node is added between two columns wherever the column solved there differs from the interpolation
of its neighbours (another regime sequence, a segment end off by more than BOUNDARY_TOL_INTERP, or a spare pull off
by more than ``tol`` x weight). A cell is read in segment-relative depth: its segment from the interpolated segment
ends, and each corner column at the same relative place in that segment, so the go / no-go limit splits the numeric
interpolation and the response is read where it is smooth. Where the corner columns' regime sequences differ (the
model's regimes reorder between nodes), the nearest column alone answers, and the table's notes say where.
"""
from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field

import numpy as np

from .cells import DEPTH_MAX, MIN_DEPTH, NUMBERS, CellInput, cell_layers

BOUNDARY_TOL = 0.001
"""A segment end (the go / no-go limit depth among them) is bisected to this, m."""
BOUNDARY_TOL_INTERP = 0.002
"""Largest error of an interpolated segment end, m, before an axis node is added between two columns."""
MIN_DEPTH_STEP = 0.005
"""Depth intervals are not split below this, m; one still off by more than the tolerance is a jump of the model."""
MIN_AXIS_STEP = {"density": 2.0, "liquid_water": 0.001, "slope": 0.005}
"""Axis intervals are not split below these (kg/m3, volume fraction, rise over run)."""
DEPTH_STEP = 0.1
"""Spacing of a column's first depth nodes, m."""
DENSITY_STEP = 50.0
"""Spacing of the table's first density nodes, kg/m3 (at least two nodes)."""
REFINE_TOL = 0.01
"""Refinement tolerance on the spare drawbar pull, share of the machine's weight (half the 2 % target)."""
MAX_SOLVES = 3000
"""Most full-model calls the adaptive table may take."""
REGIMES = ("go", "no-go", "no-go", "failed")
"""Verdict of each regime code: 0 go, 1 no-go with numbers, 2 no-go without (immobilized), 3 failed."""
AXES = ("density", "liquid_water", "slope")


def regime_of(out: dict) -> int:
    """The regime code of one model output."""
    if out["verdict"] == "go":
        return 0
    if out["verdict"] == "failed":
        return 3
    return 1 if math.isfinite(out["spare_drawbar_pull_N"]) else 2


SIGNED = (NUMBERS.index("spare_drawbar_pull_N"), NUMBERS.index("clearance_margin_m"))
"""The numbers whose sign decides go / no-go (docs/machines.md, The verdict): a change between go and no-go with
numbers is where one of them crosses zero."""


def _change_depth(a: float, b: float, va, vb) -> float:
    """Where the regime changes between nodes a < b (bisected to BOUNDARY_TOL) from go to no-go with numbers or back
    (``va``, ``vb`` their NUMBERS): the zero of the spare pull or the clearance margin (the one that changes sign;
    of two, the one nearer the go side), linear between the nodes; the midpoint where neither changes sign."""
    best = None
    for j in SIGNED:
        fa, fb = va[j], vb[j]
        if math.isfinite(fa) and math.isfinite(fb) and (fa >= 0.0) != (fb >= 0.0) and fa != fb:
            x = a + (b - a) * fa / (fa - fb)
            go_a = fa >= 0.0
            if best is None or (x < best if go_a else x > best):
                best = x
    return 0.5 * (a + b) if best is None else min(max(best, a), b)


def segments(depths: np.ndarray, regimes: np.ndarray, values: np.ndarray | None = None):
    """[(regime, first node, end node (exclusive), lo, hi)] of one column: runs of one regime; ends between runs
    where the regime changes (_change_depth with the column's NUMBERS ``values``; without them the midpoint of the
    two nodes around the change, bisected to BOUNDARY_TOL)."""
    cut = np.flatnonzero(np.diff(regimes) != 0) + 1
    starts, ends = np.r_[0, cut], np.r_[cut, depths.size]
    mids = 0.5 * (depths[cut - 1] + depths[cut])
    if values is not None:
        for n, c in enumerate(cut):
            if {int(regimes[c - 1]), int(regimes[c])} <= {0, 1}:     # go and no-go, both with numbers
                mids[n] = _change_depth(float(depths[c - 1]), float(depths[c]), values[c - 1], values[c])
    los, his = np.r_[depths[0], mids], np.r_[mids, depths[-1]]
    return [(int(regimes[a]), int(a), int(b), float(lo), float(hi)) for a, b, lo, hi in zip(starts, ends, los, his)]


@dataclass(kw_only=True)
class Table:
    """The tabulated machine: axes and, per column (density, water, slope node), the model's nodes along depth."""

    machine: str
    weight: float
    """The machine's weight, N (the scale of the tolerances)."""
    density: np.ndarray
    """Density nodes, kg/m3."""
    liquid_water: np.ndarray
    """Liquid water nodes, volume fraction."""
    slope: np.ndarray
    """Slope nodes, rise over run."""
    columns: dict
    """(i density, i water, i slope) -> {"depth": m (sorted), "regime": codes, "values": (n, NUMBERS), "reason":
    text index}."""
    reasons: list[str]
    passes: int = 1
    solves: int = 0
    """Full-model calls it took to build."""
    notes: list[str] = field(default_factory=list)
    jumps: list[str] = field(default_factory=list)
    """Where the model itself jumps: depth intervals at MIN_DEPTH_STEP still off by more than the tolerance."""

    def to_json(self) -> str:
        cols = [{"key": list(k), "depth": c["depth"].tolist(), "regime": c["regime"].tolist(),
                 "values": np.where(np.isfinite(c["values"]), c["values"], None).tolist(),
                 "reason": c["reason"].tolist()} for k, c in sorted(self.columns.items())]
        return json.dumps({"machine": self.machine, "weight": self.weight, "density": self.density.tolist(),
                           "liquid_water": self.liquid_water.tolist(), "slope": self.slope.tolist(),
                           "columns": cols, "reasons": self.reasons, "passes": self.passes, "solves": self.solves,
                           "notes": self.notes, "jumps": self.jumps, "numbers": list(NUMBERS)})

    @classmethod
    def from_json(cls, text: str) -> "Table":
        d = json.loads(text)
        cols = {tuple(c["key"]): {"depth": np.array(c["depth"], float), "regime": np.array(c["regime"], np.int8),
                                  "values": np.array(c["values"], float).reshape(-1, len(NUMBERS)),
                                  "reason": np.array(c["reason"], np.int64)} for c in d["columns"]}
        return cls(machine=d["machine"], weight=d["weight"], density=np.array(d["density"], float),
                   liquid_water=np.array(d["liquid_water"], float), slope=np.array(d["slope"], float), columns=cols,
                   reasons=d["reasons"], passes=d.get("passes", 1), solves=d["solves"], notes=d["notes"],
                   jumps=d.get("jumps", []))

    def identity(self) -> str:
        return hashlib.sha256(self.to_json().encode()).hexdigest()

    def nodes(self) -> int:
        return sum(c["depth"].size for c in self.columns.values())

    def node_texts(self, width: int | None = None) -> np.ndarray:
        """The emulated reason of every node (the model's reason there, naming the node), built once per table:
        objects, or fixed-width strings cut to ``width``."""
        cache = self.__dict__.setdefault("_texts", {})
        if width not in cache:
            arrays = self.arrays()
            depths, reasons_idx, keys = arrays[10], arrays[12], arrays[13]
            texts = [f"{self.reasons[reasons_idx[u]]} [emulated; table node {depths[u]:.3f} m, {keys[u, 0]:.0f} "
                     f"kg/m3, {keys[u, 1]:.1%} water, slope {100 * keys[u, 2]:.3g} %]" for u in range(depths.size)]
            cache[width] = np.array([t[:width] for t in texts] if width else texts,
                                    dtype=object if width is None else f"<U{width}")
        return cache[width]

    def node_reasons(self, width: int) -> np.ndarray:
        """The model's reason at every node (without the node's name), as UTF-8 bytes of at most ``width`` bytes
        (cut at a character boundary), built once per table: what a map store keeps per cell."""
        cache = self.__dict__.setdefault("_reason_bytes", {})
        if width not in cache:
            idx = self.arrays()[12]
            cut = [utf8_cut(t, width) for t in self.reasons]
            cache[width] = np.array(cut, dtype=f"S{width}")[idx] if cut else np.zeros(0, f"S{width}")
        return cache[width]

    def node_places(self) -> dict[str, np.ndarray]:
        """Every node's depth (m), density (kg/m3), liquid water (volume fraction) and slope (rise over run), in the
        order of the nodes the lookup returns."""
        arrays = self.arrays()
        keys = arrays[13]
        return {"depth": arrays[10], "density": keys[:, 0], "liquid_water": keys[:, 1], "slope": keys[:, 2]}

    def arrays(self) -> tuple:
        """The flat arrays of the compiled lookup (maps._kernel.emulate_kernel), built once per table."""
        if getattr(self, "_arrays", None) is None:
            self._arrays = _arrays(self.density, self.liquid_water, self.slope, self.columns)
        return self._arrays


@functools.lru_cache(maxsize=2)
def parsed_table(table_json: str) -> Table:
    """The table of a JSON text, parsed (and its lookup arrays built) once per process."""
    return Table.from_json(table_json)


def utf8_cut(text: str, width: int) -> bytes:
    """``text`` as UTF-8, cut to at most ``width`` bytes at a character boundary."""
    return text.encode("utf-8")[:width].decode("utf-8", "ignore").encode("utf-8")


def _scs(a: tuple, b: tuple) -> tuple:
    """A shortest common supersequence of two regime sequences (dynamic programming; they are short)."""
    n, m = len(a), len(b)
    L = [[0] * (m + 1) for _ in range(n + 1)]
    for i in range(n + 1):
        for j in range(m + 1):
            L[i][j] = i + j if i == 0 or j == 0 else (L[i - 1][j - 1] + 1 if a[i - 1] == b[j - 1]
                                                      else min(L[i - 1][j], L[i][j - 1]) + 1)
    out, i, j = [], n, m
    while i and j:
        if a[i - 1] == b[j - 1]:
            out.append(a[i - 1])
            i, j = i - 1, j - 1
        elif L[i - 1][j] <= L[i][j - 1]:
            out.append(a[i - 1])
            i -= 1
        else:
            out.append(b[j - 1])
            j -= 1
    out.extend(reversed(a[:i]))
    out.extend(reversed(b[:j]))
    return tuple(reversed(out))


MAX_MASTER = 9
"""Longest common regime sequence the columns are aligned to; columns that do not fit answer alone."""


def _master(seqs) -> tuple:
    """The regime sequence every column is aligned to: the shortest common supersequence, built pairwise from the
    most common sequence on (at most MAX_MASTER segments)."""
    from collections import Counter
    order = [q for q, _ in Counter(seqs).most_common()]
    master = order[0]
    for q in order[1:]:
        cand = _scs(master, q)
        if len(cand) <= MAX_MASTER:
            master = cand
    return master


def _embeddings(seq: tuple, master: tuple):
    """Every placement of ``seq``'s segments in ``master`` (increasing positions of equal regime)."""
    return [list(p) for p in itertools.combinations(range(len(master)), len(seq))
            if all(master[j] == g for j, g in zip(p, seq))]


def _embed(seq: tuple, master: tuple, segs=None, reference=None):
    """Positions of ``seq``'s segments in ``master``, or None where it is not a subsequence: of several, the one
    whose aligned segment ends lie nearest ``reference`` (the mean ends of the columns of the master sequence)."""
    cands = _embeddings(seq, master)
    if not cands:
        return None
    if len(cands) == 1 or segs is None or reference is None:
        return cands[0]
    return min(cands, key=lambda p: sum(abs(x[3] - y) for x, y in zip(aligned(segs, master, p), reference)))


def aligned(segs, master, pos):
    """A column's segments on the master sequence: a segment it lacks has zero width where it would sit (at the
    end of the segment before it, or at the first node) and reads the nearest node of its neighbour."""
    out, k = [], 0
    first = segs[0]
    for j, g in enumerate(master):
        if k < len(pos) and pos[k] == j:
            out.append(segs[k])
            k += 1
        elif k == 0:
            out.append((g, first[1], first[1] + 1, first[3], first[3]))
        else:
            prev = segs[k - 1]
            out.append((g, prev[2] - 1, prev[2], prev[4], prev[4]))
    return out


def _arrays(rn, wn, sn, columns):
    nw, ns = len(wn), len(sn)
    keys = [(a, b, c) for a in range(len(rn)) for b in range(nw) for c in range(ns)]
    segs = {k: segments(columns[k]["depth"], columns[k]["regime"], columns[k]["values"]) for k in keys}
    seqs = {k: tuple(x[0] for x in v) for k, v in segs.items()}
    master = _master(list(seqs.values()))
    full = [[x[3] for x in segs[k]] for k in keys if seqs[k] == master]
    reference = np.mean(full, axis=0).tolist() if full else None
    for k in keys:
        pos = _embed(seqs[k], master, segs[k], reference)
        if pos is not None:
            segs[k] = aligned(segs[k], master, pos)
    kmax = max(len(v) for v in segs.values())
    nc = len(keys)
    nseg = np.zeros(nc, np.int64)
    sig = np.zeros(nc, np.int64)
    seg_lo, seg_hi = np.zeros((nc, kmax)), np.zeros((nc, kmax))
    seg_regime = np.zeros((nc, kmax), np.int8)
    seg_start, seg_end = np.zeros((nc, kmax), np.int64), np.zeros((nc, kmax), np.int64)
    sigs: dict = {}
    depth_parts, value_parts, reason_parts, key_parts, off = [], [], [], [], 0
    for ci, k in enumerate(keys):
        col, sg = columns[k], segs[k]
        nseg[ci] = len(sg)
        sig[ci] = sigs.setdefault(tuple(x[0] for x in sg), len(sigs))
        for j, (g, a, b, lo, hi) in enumerate(sg):
            seg_regime[ci, j], seg_lo[ci, j], seg_hi[ci, j] = g, lo, hi
            seg_start[ci, j], seg_end[ci, j] = off + a, off + b
        depth_parts.append(col["depth"])
        value_parts.append(col["values"])
        reason_parts.append(col["reason"])
        key_parts.append(np.tile([rn[k[0]], wn[k[1]], sn[k[2]]], (col["depth"].size, 1)))
        off += col["depth"].size
    return (np.asarray(rn, float), np.asarray(wn, float), np.asarray(sn, float), nseg, sig, seg_lo, seg_hi,
            seg_regime, seg_start, seg_end, np.concatenate(depth_parts), np.concatenate(value_parts),
            np.concatenate(reason_parts), np.concatenate(key_parts))


def _lookup(arrays, d, r, w, s):
    from ._kernel import emulate_kernel
    d, r, w, s = (np.ascontiguousarray(np.broadcast_to(np.asarray(a, float), np.shape(d))).ravel()
                  for a in (d, r, w, s))
    return emulate_kernel(d, r, w, s, *arrays[:-2])


def table_axes(depth_max: float | None, density_min: float, density_max: float, waters, slopes=(0.0,),
               depth_min: float = MIN_DEPTH):
    """First node axes covering the map's valid cells (their deepest and shallowest depth, density range, liquid
    water and slope values; None: no valid cell): depths from the shallowest (MIN_DEPTH, or the multiple of
    DEPTH_STEP below the shallowest cell), then every DEPTH_STEP to past the deepest, densities every
    DENSITY_STEP over the range, liquid water and slope the values themselves where there are at most three (as
    from temperature, or a constant slope), else four nodes over their range. Returns (depth, density, water,
    slope, exact axes)."""
    def few(vals, lo0):
        u = np.unique(np.round(np.asarray(sorted(vals), dtype=float), 6))
        if u.size == 0:
            return np.array([lo0]), True
        return (u, True) if u.size <= 3 else (np.linspace(min(lo0, u.min()), u.max(), 4), False)
    if depth_max is None:
        return np.array([MIN_DEPTH, DEPTH_STEP]), np.array([200.0, 250.0]), np.array([0.0]), np.array([0.0]), \
            ("liquid_water", "slope")
    first = math.floor(depth_min / DEPTH_STEP + 1e-9)
    dn = np.unique(np.r_[MIN_DEPTH if first == 0 else first * DEPTH_STEP,
                         np.arange(max(first, 1), math.ceil(depth_max / DEPTH_STEP) + 2) * DEPTH_STEP])
    dn = np.unique(np.minimum(dn, DEPTH_MAX))         # machines.drive takes depths up to 5 m
    lo = math.floor(density_min / DENSITY_STEP) * DENSITY_STEP
    hi = math.ceil(density_max / DENSITY_STEP) * DENSITY_STEP
    rn = np.arange(lo, max(hi, lo + DENSITY_STEP) + 1e-9, DENSITY_STEP)
    wn, w_exact = few(waters, 0.0)
    sn, s_exact = few(slopes, 0.0)
    exact = tuple(n for n, e in (("liquid_water", w_exact), ("slope", s_exact)) if e)
    return dn, rn, wn, sn, exact


class _Builder:
    """The adaptive table under construction: memoised model calls, batched through ``mapper``."""

    def __init__(self, model, weight, mapper, memo, tol, max_solves, passes):
        self.model, self.weight, self.mapper, self.memo = model, weight, mapper, memo
        self.tol, self.max_solves, self.passes = tol, max_solves, passes
        self.n0 = len(memo)
        self.cols: dict = {}          # (rho, w, s) -> {depth: output}
        self.accepted: dict = {}      # (rho, w, s) -> set of (a, b) depth intervals checked linear
        self.suspect: dict = {}       # (rho, w, s) -> set of (a, b) that failed a check
        self.jumps: list[str] = []
        self.capped = False

    def used(self) -> int:
        return len(self.memo) - self.n0

    def left(self) -> int:
        return self.max_solves - self.used()

    def solve(self, cells):
        todo = list(dict.fromkeys(c for c in cells if c not in self.memo))
        for c, o in zip(todo, self.mapper(self.model, todo)):
            self.memo[c] = o
        return [self.memo[c] for c in cells]

    def cell(self, key, depth):
        return CellInput(depth=float(depth), density=float(key[0]), liquid_water=float(key[1]), slope=float(key[2]),
                         passes=self.passes)

    def add_columns(self, keys, depth_nodes):
        keys = [k for k in keys if k not in self.cols]
        cells = [self.cell(k, d) for k in keys for d in depth_nodes]
        for k in keys:
            self.cols[k], self.accepted[k], self.suspect[k] = {}, set(), set()
        for c, o in zip(cells, self.solve(cells)):
            self.cols[(c.density, c.liquid_water, c.slope)][c.depth] = o
        self.converge(keys)

    def converge(self, keys):
        """Bisect every regime change to BOUNDARY_TOL and refine every segment until its midpoints agree."""
        while True:
            bis, checks = [], []
            for k in keys:
                col = self.cols[k]
                ds = sorted(col)
                g = [regime_of(col[d]) for d in ds]
                for a, b, ga, gb in zip(ds, ds[1:], g, g[1:]):
                    if ga != gb:
                        if b - a > BOUNDARY_TOL:
                            bis.append((k, a, b))
                    elif (a, b) not in self.accepted[k]:
                        if ga >= 2:
                            self.accepted[k].add((a, b))
                        elif b - a <= MIN_DEPTH_STEP:
                            va, vb = col[a]["spare_drawbar_pull_N"], col[b]["spare_drawbar_pull_N"]
                            if (a, b) in self.suspect[k] and abs(vb - va) > self.tol * self.weight:
                                self.jumps.append(f"{a:.3f}-{b:.3f} m at {k[0]:g} kg/m3, {k[1]:.1%} water, slope "
                                                  f"{100 * k[2]:g} %: spare pull {va:.0f} to {vb:.0f} N")
                            self.accepted[k].add((a, b))
                        else:
                            checks.append((k, a, b))
            if not bis and not checks:
                return
            checks.sort(key=lambda x: (-((x[1], x[2]) in self.suspect[x[0]]), x[1] - x[2]))
            todo = bis + checks
            if len(todo) > self.left():
                todo = todo[:max(self.left(), 0)]
                self.capped = True
                if not todo:
                    return
            res = self.solve([self.cell(k, 0.5 * (a + b)) for k, a, b in todo])
            for (k, a, b), o in zip(todo, res):
                m = 0.5 * (a + b)
                col = self.cols[k]
                col[m] = o
                ga = regime_of(col[a])
                if ga == regime_of(col[b]) == regime_of(o):
                    va, vb, vm = (x["spare_drawbar_pull_N"] for x in (col[a], col[b], o))
                    err = abs(vm - 0.5 * (va + vb)) if all(map(math.isfinite, (va, vb, vm))) else 0.0
                    target = self.accepted if err <= self.tol * self.weight else self.suspect
                    target[k] |= {(a, m), (m, b)}
            if self.capped:
                return


def _column_arrays(col: dict, reasons: dict):
    ds = np.array(sorted(col), dtype=float)
    outs = [col[d] for d in ds]
    return {"depth": ds, "regime": np.array([regime_of(o) for o in outs], np.int8),
            "values": np.array([[o[k] for k in NUMBERS] for o in outs], dtype=float).reshape(-1, len(NUMBERS)),
            "reason": np.array([reasons.setdefault(o["reason"], len(reasons)) for o in outs], np.int64)}


def build_table(machine_name: str, model, weight: float, depth_nodes, density_nodes, water_nodes, slope_nodes=(0.0,),
                *, exact_axes=("liquid_water", "slope"), mapper=map, tol: float = REFINE_TOL,
                max_solves: int = MAX_SOLVES, passes: int = 1, memo: dict | None = None,
                rounds: int = 8) -> Table:
    """The adaptive table of ``model(CellInput) -> dict`` (cells.machine_cell with the machine bound): every column
    converged along depth, then, round after round (at most ``rounds``), an axis node added between two columns
    wherever the column solved there differs from their interpolation, the worst first, until none does or the next
    round would pass ``max_solves`` model calls (the notes say so). ``exact_axes`` are axes whose nodes are the
    map's own values (nothing to interpolate). ``mapper`` maps the calls (builtin map or an executor's); ``memo``
    (cell -> output) keeps them."""
    bl = _Builder(model, weight, mapper, {} if memo is None else memo, tol, max_solves, passes)
    dn = np.asarray(depth_nodes, dtype=float)
    axes = {"density": sorted(map(float, density_nodes)), "liquid_water": sorted(map(float, water_nodes)),
            "slope": sorted(map(float, slope_nodes))}
    bl.add_columns(list(itertools.product(*axes.values())), dn)
    notes: list[str] = []
    open_pairs = {(ax, a, b): math.inf for ax in AXES if ax not in exact_axes
                  for a, b in zip(axes[ax], axes[ax][1:])}
    for _ in range(rounds):
        cand = sorted(((e, p) for p, e in open_pairs.items() if p[2] - p[1] > MIN_AXIS_STEP[p[0]]), reverse=True)
        if not cand or bl.capped:
            break
        per_col = float(np.percentile([len(c) for c in bl.cols.values()], 75))   # a column's cost, cautious
        chosen, cost = [], 0.0
        for e, (ax, a, b) in cand:
            others = [axes[o] for o in AXES if o != ax]
            c = per_col * len(others[0]) * len(others[1])
            if cost + c > bl.left():
                bl.capped = True
                break
            chosen.append((ax, a, b))
            cost += c
        for ax, a, b in chosen:
            m = 0.5 * (a + b)
            axes[ax] = sorted(set(axes[ax]) | {m})
            keys = _keys_with(axes, ax, m)
            bl.add_columns(keys, dn)
            if bl.capped:          # the budget ran out inside these columns: not converged, so not kept
                for k in keys:
                    bl.cols.pop(k, None)
                axes[ax].remove(m)
                break
            e = _pair_error(bl, axes, ax, a, m, b)
            del open_pairs[(ax, a, b)]
            if e > 1.0:
                open_pairs[(ax, a, m)] = open_pairs[(ax, m, b)] = e
        if bl.capped:
            break
    left = {p: e for p, e in open_pairs.items() if e > 1.0 and p[2] - p[1] > MIN_AXIS_STEP[p[0]]}
    if bl.capped:
        notes.append(f"refinement stopped at {bl.used()} model solves (limit {max_solves}); "
                     f"{len(left)} axis interval(s) untested or still off")
    for (ax, a, b), e in open_pairs.items():
        if e > 1.0 and b - a <= MIN_AXIS_STEP[ax] and math.isfinite(e):
            notes.append(f"{ax} {a:g}-{b:g}: the model's regimes or numbers change faster than the axis step "
                         f"{MIN_AXIS_STEP[ax]:g} resolves (error {e:.1f} x the tolerance)")
    reasons: dict = {}
    r_idx = {ax: {v: i for i, v in enumerate(axes[ax])} for ax in AXES}
    columns = {(r_idx["density"][k[0]], r_idx["liquid_water"][k[1]], r_idx["slope"][k[2]]):
               _column_arrays(col, reasons) for k, col in bl.cols.items()}
    if bl.jumps:
        notes.append(f"the model jumps in {len(bl.jumps)} depth interval(s) of {MIN_DEPTH_STEP * 1000:g} mm by more "
                     f"than {tol:.0%} of the weight (see jumps)")
    return Table(machine=machine_name, weight=weight, density=np.array(axes["density"]),
                 liquid_water=np.array(axes["liquid_water"]), slope=np.array(axes["slope"]), columns=columns,
                 reasons=list(reasons), passes=passes, solves=bl.used(), notes=notes, jumps=bl.jumps)



def _keys_with(axes, ax, v):
    lists = [[v] if o == ax else axes[o] for o in AXES]
    return list(itertools.product(*lists))


def _pair_error(bl: _Builder, axes, ax, a, m, b) -> float:
    """How far the columns at ``m`` (between ``a`` and ``b`` on axis ``ax``) are from the interpolation of the
    columns at a and b, in units of the tolerance (the worst of segment ends / BOUNDARY_TOL_INTERP and spare pull
    / (tol x weight)); inf where a regime sequence differs."""
    worst = 0.0
    sp = NUMBERS.index("spare_drawbar_pull_N")
    reasons: dict = {}
    for km in _keys_with(axes, ax, m):
        i = AXES.index(ax)
        ka, kb = km[:i] + (a,) + km[i + 1:], km[:i] + (b,) + km[i + 1:]
        ca, cb, cm = (_column_arrays(bl.cols[k], reasons) for k in (ka, kb, km))
        sa, sb, sm = (segments(c["depth"], c["regime"], c["values"]) for c in (ca, cb, cm))
        qs = [tuple(x[0] for x in q) for q in (sa, sb, sm)]
        master = _master(qs)
        full = [[x[3] for x in q] for q, t in zip((sa, sb, sm), qs) if t == master]
        reference = np.mean(full, axis=0).tolist() if full else None
        pos = [_embed(t, master, q, reference) for q, t in zip((sa, sb, sm), qs)]
        if any(p is None for p in pos):
            return math.inf
        sa, sb, sm_al = (aligned(q, master, p) for q, p in zip((sa, sb, sm), pos))
        for x, y, z in zip(sa, sb, sm_al):
            worst = max(worst, abs(z[3] - 0.5 * (x[3] + y[3])) / BOUNDARY_TOL_INTERP,
                        abs(z[4] - 0.5 * (x[4] + y[4])) / BOUNDARY_TOL_INTERP)
        ax_nodes = [np.array([km[j]]) if j != i else np.array([a, b]) for j in range(3)]
        cols2 = {(0, 0, 0): ca, (1, 0, 0): cb} if i == 0 else ({(0, 0, 0): ca, (0, 1, 0): cb} if i == 1 else
                                                              {(0, 0, 0): ca, (0, 0, 1): cb})
        arr = _arrays(*ax_nodes, cols2)
        n = cm["depth"].size
        reg, vals, _ = _lookup(arr, cm["depth"], np.full(n, km[0]), np.full(n, km[1]), np.full(n, km[2]))
        same = reg == cm["regime"]
        ends = np.array([x[3] for x in sm[1:]])      # interior segment ends: their error is counted above
        inner = (np.abs(cm["depth"][:, None] - ends[None, :]) > BOUNDARY_TOL_INTERP).all(axis=1) if ends.size \
            else np.ones(n, bool)
        if (~same & inner).any():
            return math.inf
        ok = same & np.isfinite(vals[:, sp]) & np.isfinite(cm["values"][:, sp])
        if ok.any():
            worst = max(worst, float(np.abs(vals[ok, sp] - cm["values"][ok, sp]).max()) / (bl.tol * bl.weight))
    return worst


def emulate(table: Table, depth, density, liquid_water, slope=0.0, *, width: int | None = None) -> dict[str, np.ndarray]:
    """The emulated outputs at valid cells (1-D arrays of equal length, slope rise over run): verdict, reason,
    NUMBERS (``width``: verdict and reason as fixed-width strings of at most that many characters, else
    objects)."""
    arrays = table.arrays()
    reg, vals, node = _lookup(arrays, np.asarray(depth, float).ravel(), density, liquid_water, slope)
    out: dict[str, np.ndarray] = {"verdict": np.array(REGIMES, dtype=object if width is None else "<U7")[reg],
                                  "reason": table.node_texts(width)[node]}
    for j, k in enumerate(NUMBERS):
        out[k] = vals[:, j]
    return out


def emulate_codes(table: Table, depth, density, liquid_water, slope=0.0):
    """The bare lookup: (regime codes, NUMBERS array, nearest node index) per cell, no strings."""
    return _lookup(table.arrays(), np.asarray(depth, float).ravel(), density, liquid_water, slope)


@dataclass(frozen=True, kw_only=True)
class ErrorCheck:
    """The emulator against the full model on a random sample of a map's own valid cells."""

    sampled: int
    verdict_agreement: float
    """Fraction of sampled cells with the same verdict, -."""
    disagreement_upper_95: float
    """One-sided 95 % upper confidence bound of the share of cells whose verdict differs (exact binomial), -."""
    max_spare_error_of_load: float
    """Largest |emulated - full| spare drawbar pull over the machine's weight, among sampled cells where both give
    a number, -."""
    median_spare_error_of_load: float
    """The median of the same, -."""
    spare_compared: int
    spare_within_target: float
    """Share of the compared cells within 2 % of the weight, -."""
    number_mismatch: int
    """Cells of one verdict where one of emulator and model gives a spare pull and the other none."""
    disagreements: tuple[str, ...]
    """The cells where the verdicts differ: depth, density, water, both verdicts."""
    worst: str = ""
    """The cell of the largest spare-pull error: depth, density, water, both spare pulls."""
    exact_in_sample: int = 0
    """Sampled cells that the map solved with the full model (a hybrid map of a layered grid): their verdicts are
    the model's by construction and count as agreeing; they are not solved again nor in the spare-pull figures."""

    def meets_target(self) -> bool:
        """The target of issue 16: verdict identical in >= 99.9 % of sampled cells, spare pull within 2 % of load."""
        return self.verdict_agreement >= 0.999 and self.max_spare_error_of_load <= 0.02

    def to_dict(self) -> dict:
        return {"sampled": self.sampled, "verdict_agreement": self.verdict_agreement,
                "disagreement_upper_95": self.disagreement_upper_95,
                "max_spare_error_of_load": self.max_spare_error_of_load,
                "median_spare_error_of_load": self.median_spare_error_of_load, "spare_compared": self.spare_compared,
                "spare_within_target": self.spare_within_target, "number_mismatch": self.number_mismatch,
                "worst": self.worst, "exact_in_sample": self.exact_in_sample, "meets_target": self.meets_target(),
                "disagreements": list(self.disagreements[:20])}


def upper_95(k: int, n: int) -> float:
    """One-sided 95 % upper bound of a binomial share with k of n (Clopper-Pearson); 1 for n = 0."""
    if n == 0:
        return 1.0
    if k >= n:
        return 1.0
    from scipy.stats import beta
    return float(beta.ppf(0.95, k + 1, n - k))


def check_error(table: Table, model, weight: float, depth, density, liquid_water, slope=None, *, sample: int,
                seed: int = 0, mapper=map, passes: int = 1, layers=None, exact=None) -> ErrorCheck:
    """Emulated against ``model`` on ``sample`` cells drawn at random (``seed``) from the valid cells given (1-D);
    ``weight`` the machine's weight, N; ``layers`` (cells x layers x 3, thickness, density, liquid water, surface
    first) of a layered grid go to the model, the emulator reads the bulk; ``exact`` (cells, bool): the cells the
    map solved with the model itself, which agree by construction (counted in ``exact_in_sample``, not solved)."""
    d, r, w = (np.asarray(a, dtype=float).ravel() for a in (depth, density, liquid_water))
    s = np.zeros_like(d) if slope is None else np.broadcast_to(np.asarray(slope, float).ravel(), d.shape)
    rng = np.random.default_rng(seed)
    drawn = np.sort(rng.choice(d.size, size=min(sample, d.size), replace=False)) if d.size else np.array([], int)
    idx = drawn if exact is None else drawn[~np.asarray(exact, dtype=bool).ravel()[drawn]]
    em = emulate(table, d[idx], r[idx], w[idx], s[idx])
    full = list(mapper(model, [CellInput(depth=float(d[i]), density=float(r[i]), liquid_water=float(w[i]),
                                         slope=float(s[i]), passes=passes,
                                         layers=cell_layers(None if layers is None else layers[i])) for i in idx]))
    same = np.array([f["verdict"] == e for f, e in zip(full, em["verdict"])], dtype=bool)
    fs = np.array([f["spare_drawbar_pull_N"] for f in full], dtype=float)
    es = em["spare_drawbar_pull_N"]
    both = np.isfinite(fs) & np.isfinite(es) & same
    mismatch = int((same & (np.isfinite(fs) != np.isfinite(es))).sum())
    errs = np.abs(fs[both] - es[both]) / weight
    worst = ""
    if errs.size:
        n = int(np.flatnonzero(both)[int(errs.argmax())])
        i = idx[n]
        worst = (f"{d[i]:.3f} m, {r[i]:.0f} kg/m3, {w[i]:.1%}, slope {100 * s[i]:.1f} %: emulator {es[n]:.0f} N, "
                 f"model {fs[n]:.0f} N")
    dis = tuple(f"{d[i]:.3f} m, {r[i]:.0f} kg/m3, {w[i]:.1%}, slope {100 * s[i]:.1f} %: emulator {e}, model "
                f"{f['verdict']}" for i, e, f, ok in zip(idx, em["verdict"], full, same) if not ok)
    k = int((~same).sum())
    return ErrorCheck(sampled=int(drawn.size), verdict_agreement=(drawn.size - k) / drawn.size if drawn.size else 1.0,
                      disagreement_upper_95=upper_95(k, int(drawn.size)),
                      max_spare_error_of_load=float(errs.max()) if errs.size else 0.0,
                      median_spare_error_of_load=float(np.median(errs)) if errs.size else 0.0,
                      spare_compared=int(both.sum()),
                      spare_within_target=float((errs <= 0.02).mean()) if errs.size else 1.0,
                      number_mismatch=mismatch, disagreements=dis, worst=worst,
                      exact_in_sample=int(drawn.size - idx.size))
