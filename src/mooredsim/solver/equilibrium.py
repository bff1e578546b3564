"""Static equilibrium under pretension and mean loads, before the dynamic run.

Solves ``F(q) = 0`` for the six generalised coordinates ``q`` with
``F = F_mean − C (q − q_ref) + F_lines(q) + F_fenders(q, q̇ = 0) + Σ F_state(t = 0, q, 0)``,
the same numba force the integrator uses (``static_residual`` of the generated
module: ``total_force``'s numbers through the integrator's path), by a compiled damped
Newton iteration (``static_newton``), falling back on :func:`scipy.optimize.root`
(MINPACK ``hybr``, then Levenberg–Marquardt) where it does not converge.  At rest the fender friction vanishes and the regularised
hysteresis factor is ``1 − h/2`` (see :mod:`mooredsim.mooring.fenders`).

Residuals are scaled (forces by a reference force, moments by it times a length), so
the tolerance is meaningful for both; a solution whose scaled residual exceeds
``tol`` raises :class:`EquilibriumError`.
"""

from __future__ import annotations

import numpy as np


#: offset of the scaled residual in the buffer of :func:`static_buffer`, after F, C,
#: x_ref, v0, scale and f (6 + 36 + 6 + 6 + 6 + 6); the generated ``static_newton``
#: imports it from here (one definition)
STATIC_OUT = 66


#: sway shifts (m) of the Newton start, tried in order: the rest position first, then
#: 1 cm each way.  At rest the hull can sit exactly on the fender faces (a gap of 0),
#: a kink of the force where Newton stalls; a start just off it converges to the
#: equilibrium (docs/solver.md, "Speed: how the kernel is built").
RETRY_SHIFTS = (0.0, -0.01, 0.01)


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


def static_buffer(sysarr, Chs, x_ref, f_mean, eff_p, scale):
    """The arguments of the generated ``static_residual`` (see :mod:`mooredsim.solver.codegen`)
    in one float64 buffer: ``(buf, dims, views)``.

    ``buf`` holds, in this order, ``F_mean`` (6), ``C`` (6×6), ``x_ref`` (6), the rest
    velocity (6 zeros), ``scale`` (6), the force ``f`` (6, out), the scaled residual
    ``out`` (6, out), ``half_beam`` and ``v_reg``, then per line the fairleads and bollards
    (n_l×3 each), ``1/L0``, ``L0²``, strain, tension and slope tables (n_l×p_l each),
    tensions (out) and the lines' scratch (7 n_l), per fender the positions (n_f×3),
    deflection, reaction and slope tables (n_f×p_f each), hysteresis, friction and
    reactions (out), and the packed state-effect parameters; ``dims`` (int64)
    ``(n_l, p_l, n_f, p_f, n_eff_params, blocks)``.  ``views`` names the output blocks
    (``f``, ``out``, ``tens``, ``reac``) as views of ``buf``.
    """
    from mooredsim.mooring.lines import curve_slopes, line_tables

    from .kernel import is_block_pattern

    nl, nf = int(sysarr["n_lines"]), int(sysarr["n_fenders"])
    l_strain = np.asarray(sysarr["l_strain"], dtype=float)
    f_defl = np.asarray(sysarr["f_defl"], dtype=float)
    pl, pf = l_strain.shape[1], f_defl.shape[1]
    for name, a, rows, cols in (("l_tension", sysarr["l_tension"], nl, pl), ("l_strain", l_strain, nl, pl),
                                ("f_defl", f_defl, nf, pf), ("f_reac", sysarr["f_reac"], nf, pf),
                                ("fair_B", sysarr["fair_B"], nl, 3), ("boll_E", sysarr["boll_E"], nl, 3),
                                ("f_pos", sysarr["f_pos"], nf, 3)):
        if np.shape(a) != (rows, cols):
            raise ValueError(f"system arrays: {name} has shape {np.shape(a)}, expected {(rows, cols)}")
    l_inv, l_sq, l_slope = line_tables(sysarr["L0"], sysarr["l_strain"], sysarr["l_tension"])
    f_slope = curve_slopes(sysarr["f_defl"], sysarr["f_reac"])
    Chs = np.asarray(Chs, dtype=float)
    eff_p = np.asarray(eff_p, dtype=float).ravel()
    z = np.zeros
    parts = [("F", np.asarray(f_mean, dtype=float).reshape(6)), ("C", Chs.reshape(36)),
             ("x_ref", np.asarray(x_ref, dtype=float).reshape(6)), ("v0", z(6)), ("scale", np.asarray(scale, float)),
             ("f", z(6)), ("out", z(6)), ("hb", np.array([float(sysarr["half_beam"]), float(sysarr["v_reg"])])),
             ("fair_B", sysarr["fair_B"]), ("boll_E", sysarr["boll_E"]), ("l_inv", l_inv), ("l_sq", l_sq),
             ("l_strain", l_strain), ("l_tension", sysarr["l_tension"]), ("l_slope", l_slope), ("tens", z(nl)),
             ("l_work", z(7 * nl)), ("f_pos", sysarr["f_pos"]), ("f_defl", f_defl), ("f_reac", sysarr["f_reac"]),
             ("f_slope", f_slope), ("f_h", sysarr["f_h"]), ("f_mu", sysarr["f_mu"]), ("reac", z(nf)), ("eff_p", eff_p)]
    flat = [np.asarray(a, dtype=float).ravel() for _, a in parts]
    buf = np.concatenate(flat)
    views, o = {}, 0
    for (name, _), a in zip(parts, flat):
        if name == "out" and o != STATIC_OUT:
            raise RuntimeError(f"static_buffer: residual block at {o}, the kernel reads it at {STATIC_OUT}")
        views[name] = buf[o:o + a.size]
        o += a.size
    dims = np.array([nl, pl, nf, pf, eff_p.size, int(bool(is_block_pattern(Chs)))], dtype=np.int64)
    return buf, dims, views


def solve_equilibrium(mod, sysarr, Chs, x_ref, f_mean, eff_p, eff_off, *, x_start=None,
                      length_scale: float = 10.0, tol: float = 1e-9, newton_iter: int = 50,
                      r_stop: float = 1e-13):
    """Return ``(q_eq, tensions, reactions)``; ``sysarr`` from :func:`mooredsim.solver.run.system_arrays`.

    The residual is the generated ``static_residual`` of ``mod``: the force of its
    ``total_force`` (``F_mean − C (q − q_ref)`` + lines + fenders + state effects at rest)
    through the integrator's path (``hydrostatic_force`` + ``total_force_pre``, the line
    and fender tables computed once per solve), the same numbers to the last bit
    (tested), divided by the residual scale; its inputs travel in one buffer
    (:func:`static_buffer`).

    Solved first by the generated ``static_newton`` (damped Newton with a
    forward-difference Jacobian, compiled, from ``x_start`` or the rest position;
    ``newton_iter`` iterations at most, stopping at a scaled residual ``r_stop`` or at the
    rounding floor), accepted when its scaled residual is ≤ ``tol``; otherwise — a
    singular Jacobian (e.g. a direction no line or fender restrains), a kink the
    iteration cannot cross — by :func:`scipy.optimize.root` (MINPACK ``hybr``, then
    Levenberg–Marquardt) from the same start, as before ``SOLVER`` 5.  ``newton_iter=0``
    skips Newton.
    """
    f_mean = np.ascontiguousarray(f_mean, dtype=float)
    broken = np.ascontiguousarray(sysarr["broken"], dtype=np.bool_).copy()
    f_ref = max(1.0e4, float(np.abs(f_mean[:3]).max()), float(sysarr["l_pre"].sum()))
    scale = np.array([f_ref] * 3 + [f_ref * length_scale] * 3)
    q0 = np.array(x_ref if x_start is None else x_start, dtype=float)
    buf, dims, views = static_buffer(sysarr, Chs, x_ref, f_mean, eff_p, scale)
    eff_off = np.ascontiguousarray(eff_off, dtype=np.int64)
    out, f = views["out"], views["f"]
    if newton_iter > 0:
        w = np.zeros((6, 6)), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6)
        for shift in RETRY_SHIFTS:
            q = q0.copy()
            q[1] += shift
            _, r, _ = mod.static_newton(q, buf, dims, broken, eff_off, int(newton_iter), float(r_stop), *w)
            if r <= tol:
                return q, views["tens"].copy(), views["reac"].copy()
    from scipy.optimize import root  # the fallback only: a catalog job need not import scipy.optimize

    # the root finder calls the residual ~100 times: the compiled entry point of the
    # matching signature is called directly (the machine code of the dispatcher,
    # without its per-call type dispatch)
    residual = _entry_point(mod.static_residual, (q0, buf, dims, broken, eff_off))

    def resid(q):
        residual(np.ascontiguousarray(q, dtype=float), buf, dims, broken, eff_off)
        return out.copy()

    best = None
    for method in ("hybr", "lm"):
        sol = root(resid, q0, method=method, options={"xtol": 1e-13} if method == "hybr" else {"xtol": 1e-13, "ftol": 1e-14})
        r = np.abs(resid(sol.x)).max()
        if best is None or r < best[1]:
            best = (sol.x.copy(), r)
        if r <= tol:
            break
    q, r = best
    resid(q)
    if not r <= tol:
        raise EquilibriumError(f"no static equilibrium: scaled residual {r:.3g} > {tol:g} (generalised force {f.copy()})")
    return q, views["tens"].copy(), views["reac"].copy()
