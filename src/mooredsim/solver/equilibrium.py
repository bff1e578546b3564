"""Static equilibrium under pretension and mean loads, before the dynamic run.

Solves ``F(q) = 0`` for the six generalised coordinates ``q`` with
``F = F_mean − C (q − q_ref) + F_lines(q) + F_fenders(q, q̇ = 0) + Σ F_state(t = 0, q, 0)``,
the same numba force function the integrator uses (``total_force`` of the generated
module), with :func:`scipy.optimize.root` (MINPACK ``hybr``, falling back on
Levenberg–Marquardt).  At rest the fender friction vanishes and the regularised
hysteresis factor is ``1 − h/2`` (see :mod:`mooredsim.mooring.fenders`).

Residuals are scaled (forces by a reference force, moments by it times a length), so
the tolerance is meaningful for both; a solution whose scaled residual exceeds
``tol`` raises :class:`EquilibriumError`.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.optimize import root


class EquilibriumError(RuntimeError):
    """No static equilibrium found (e.g. no line holds the ship against a mean load)."""


def _entry_point(dispatcher, args):
    """A callable equal to ``dispatcher`` for arguments of the types of ``args``: the
    compiled entry point when the numba dispatcher holds a single compiled signature
    after a call with ``args`` (so that is the one it dispatches them to), else the
    dispatcher itself."""
    dispatcher(*args)
    overloads = getattr(dispatcher, "overloads", None)
    if overloads is None or len(overloads) != 1:
        return dispatcher
    return next(iter(overloads.values())).entry_point


def solve_equilibrium(mod, sysarr, Chs, x_ref, f_mean, eff_p, eff_off, *, x_start=None,
                      length_scale: float = 10.0, tol: float = 1e-9):
    """Return ``(q_eq, tensions, reactions)``; ``sysarr`` from :func:`mooredsim.solver.run.system_arrays`."""
    R = np.zeros((3, 3))
    Tm = np.zeros((3, 3))
    tens = np.zeros(sysarr["n_lines"])
    reac = np.zeros(sysarr["n_fenders"])
    f = np.zeros(6)
    v0 = np.zeros(6)
    f_mean = np.ascontiguousarray(f_mean, dtype=float)
    f_mean2d = f_mean.reshape(1, 6)
    broken = sysarr["broken"].copy()
    f_ref = max(1.0e4, float(np.abs(f_mean[:3]).max()), float(sysarr["l_pre"].sum()))
    scale = np.array([f_ref] * 3 + [f_ref * length_scale] * 3)
    q0 = np.array(x_ref if x_start is None else x_start, dtype=float)
    # the arguments after t and q, bound once; the root finder calls the force ~100 times, so
    # the compiled entry point of the matching signature is called directly (the same
    # machine code as through the dispatcher, without its per-call type dispatch)
    tail = (v0, f_mean2d, 0, Chs, x_ref, sysarr["fair_B"], sysarr["boll_E"], sysarr["L0"], sysarr["l_strain"],
            sysarr["l_tension"], broken, sysarr["f_pos"], sysarr["half_beam"], sysarr["f_defl"], sysarr["f_reac"],
            sysarr["f_h"], sysarr["f_mu"], sysarr["v_reg"], eff_p, eff_off, R, Tm, tens, reac, f)
    total_force = _entry_point(mod.total_force, (0.0, q0) + tail)

    def force(q):
        total_force(0.0, np.ascontiguousarray(q, dtype=float), *tail)
        return f.copy()

    def resid(q):
        total_force(0.0, np.ascontiguousarray(q, dtype=float), *tail)
        return f / scale

    best = None
    for method in ("hybr", "lm"):
        sol = root(resid, q0, method=method, options={"xtol": 1e-13} if method == "hybr" else {"xtol": 1e-13, "ftol": 1e-14})
        r = np.abs(resid(sol.x)).max()
        if best is None or r < best[1]:
            best = (sol.x.copy(), r)
        if r <= tol:
            break
    q, r = best
    if not r <= tol:
        raise EquilibriumError(f"no static equilibrium: scaled residual {r:.3g} > {tol:g} (generalised force {force(q)})")
    force(q)
    return q, tens.copy(), reac.copy()
