"""The emulator's per-cell lookup, compiled (Numba): the cell's place on the table's axes by binary search, its
depth segment from the interpolated segment ends, and each corner column read at the same relative place in that
segment (docs/maps.md, "The emulator"). Self-contained: it calls no kernel of another file."""
from __future__ import annotations

import numpy as np

from .._jit import kernel


@kernel
def _bracket(nodes, lo, hi, x):
    """The index j in [lo, hi) with nodes[j] <= x < nodes[j + 1] (sorted nodes; lo or hi - 1 outside them), by
    bisection."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if nodes[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@kernel
def _locate(nodes, x):
    """Lower node index and weight of the upper one (clamped at the ends; 0, 0 for one node)."""
    n = nodes.size
    if n == 1:
        return 0, 0.0
    lo = _bracket(nodes, 0, n - 1, x)
    t = (x - nodes[lo]) / (nodes[lo + 1] - nodes[lo])
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return lo, t


@kernel
def _segment_read(c, k, x, seg_start, seg_end, node_depth, node_values, out_v, wgt, near):
    """Add ``wgt`` times column c's segment k at depth x (linear between its nodes, constant past its end nodes) to
    out_v; returns the index of the segment's node nearest x."""
    a = seg_start[c, k]
    b = seg_end[c, k]          # exclusive
    nv = node_values.shape[1]
    if b - a == 1 or x <= node_depth[a]:
        j = a
        for q in range(nv):
            out_v[q] += wgt * node_values[j, q]
        return j
    if x >= node_depth[b - 1]:
        j = b - 1
        for q in range(nv):
            out_v[q] += wgt * node_values[j, q]
        return j
    lo = _bracket(node_depth, a, b - 1, x)
    hi = lo + 1
    t = (x - node_depth[lo]) / (node_depth[hi] - node_depth[lo])
    for q in range(nv):
        out_v[q] += wgt * ((1.0 - t) * node_values[lo, q] + t * node_values[hi, q])
    if near >= 0:
        return near
    return lo if t < 0.5 else hi


@kernel
def emulate_kernel(d, r, w, s, r_nodes, w_nodes, s_nodes, nseg, sig, seg_lo, seg_hi, seg_regime, seg_start,
                   seg_end, node_depth, node_values):
    """Per cell: (regime code, NUMBERS, nearest node index) from the table arrays (emulator.Table.arrays)."""
    n = d.size
    nv = node_values.shape[1]
    nw, ns = w_nodes.size, s_nodes.size
    regime = np.empty(n, np.int8)
    values = np.empty((n, nv))
    node = np.empty(n, np.int64)
    kmax = seg_lo.shape[1]
    cols = np.empty(8, np.int64)
    wts = np.empty(8)
    lo_i = np.empty(kmax)
    hi_i = np.empty(kmax)
    acc = np.empty(nv)
    for i in range(n):
        ir, tr = _locate(r_nodes, r[i])
        iw, tw = _locate(w_nodes, w[i])
        js, ts = _locate(s_nodes, s[i])
        m = 0
        for a in range(2):
            wa = tr if a else 1.0 - tr
            if wa <= 0.0:
                continue
            for b in range(2):
                wb = tw if b else 1.0 - tw
                if wb <= 0.0:
                    continue
                for e in range(2):
                    we = ts if e else 1.0 - ts
                    if we <= 0.0:
                        continue
                    cols[m] = ((ir + a) * nw + (iw + b)) * ns + (js + e)
                    wts[m] = wa * wb * we
                    m += 1
        best = 0
        same = True
        for q in range(1, m):
            if wts[q] > wts[best]:
                best = q
            if sig[cols[q]] != sig[cols[0]]:
                same = False
        for q in range(nv):
            acc[q] = 0.0
        cb = cols[best]
        if same:
            K = nseg[cols[0]]
            for k in range(K):
                lo_i[k] = 0.0
                hi_i[k] = 0.0
                for q in range(m):
                    lo_i[k] += wts[q] * seg_lo[cols[q], k]
                    hi_i[k] += wts[q] * seg_hi[cols[q], k]
            k = 0
            while k + 1 < K and d[i] >= lo_i[k + 1]:
                k += 1
            span = hi_i[k] - lo_i[k]
            t = (d[i] - lo_i[k]) / span if span > 0.0 else 0.0
            t = min(max(t, 0.0), 1.0)
            near = -1
            for q in range(m):
                c = cols[q]
                x = seg_lo[c, k] + t * (seg_hi[c, k] - seg_lo[c, k])
                j = _segment_read(c, k, x, seg_start, seg_end, node_depth, node_values, acc, wts[q], -1)
                if q == best:
                    near = j
            regime[i] = seg_regime[cols[0], k]
            node[i] = near
        else:   # the columns' regime sequences differ: the nearest column alone, at the cell's depth
            K = nseg[cb]
            k = 0
            while k + 1 < K and d[i] >= seg_lo[cb, k + 1]:
                k += 1
            node[i] = _segment_read(cb, k, d[i], seg_start, seg_end, node_depth, node_values, acc, 1.0, -1)
            regime[i] = seg_regime[cb, k]
        for q in range(nv):
            values[i, q] = acc[q]
    return regime, values, node
