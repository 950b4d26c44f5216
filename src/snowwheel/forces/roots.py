"""The Illinois regula falsi's state and a small in-place sort, shared by the force kernel's modules.

The kernels that locate the integrands' breakpoints (theta_cs of Eq. 26 and the delta = pi/2 crossings in
forces.breakpoints, theta_tau of Eq. 44 there too, the width switches of Eq. 46-48 and the flow sector's jumps
of Eq. 50-54 in forces.switches) each iterate their own residual; what they share is the bracket's state,
kept in a tuple so that the inner loops allocate nothing (leaf_kernel). _sort_small orders the few
breakpoints of a quadrature (forces.resultants) before its segments are integrated.
"""
from __future__ import annotations

from .._jit import kernel, leaf_kernel


@leaf_kernel
def falsi_start(lo, hi, flo, fhi):
    """State of the Illinois regula falsi on a bracket [lo, hi] with sign change: (lo, hi, flo, fhi, side),
    a tuple (no allocation: the root finders run in the force kernel's inner loops)."""
    return lo, hi, flo, fhi, 0.0


@leaf_kernel
def falsi_point(st):
    """Next trial point of the Illinois regula falsi."""
    return st[1] - st[3] * (st[1] - st[0]) / (st[3] - st[2])


@leaf_kernel
def falsi_update(st, x, fx):
    """The state with the bracket end on fx's side replaced (halving the stale end's value, Illinois)."""
    lo, hi, flo, fhi, side = st
    if (fx < 0.0) == (flo < 0.0):
        if side == -1.0:
            fhi *= 0.5
        return x, hi, fx, fhi, -1.0
    if side == 1.0:
        flo *= 0.5
    return lo, x, flo, fx, 1.0


@kernel
def _sort_small(v, n):
    for i in range(1, n):
        x = v[i]
        j = i - 1
        while j >= 0 and v[j] > x:
            v[j + 1] = v[j]
            j -= 1
        v[j + 1] = x
