"""Builders shared by the solver tests: a ship-like mooring system; and the tests of the
run's support code (the output Dataset).

Geometry loosely follows the study case (docs/conventions.md): berth line y_E = 0,
ship CoG at rest half a beam off it, lines from deck fairleads to pier bollards behind
the fender line, SPC-type fender curves (ShibataFenderTeam normalised curve,
catalogue and guideline ranges).  Values are round numbers, not the calibrated study case.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from mooredsim.mooring.system import MooringSystem

HALF_BEAM = 13.2
COG_REST = np.array([0.0, HALF_BEAM + 0.05, 4.0])
SPC_DEFL = np.array([0.0, 0.10, 0.20, 0.35, 0.50, 0.60, 0.70, 0.72, 0.74]) * 1.6
SPC_REAC = np.array([0.0, 0.48, 0.79, 1.00, 0.84, 0.68, 1.00, 1.32, 1.65]) * 1.2e6
STRAIN = np.array([0.0, 0.05, 0.10, 0.15, 0.20])
TENSION_FRAC = np.array([0.0, 0.12, 0.32, 0.62, 1.0])


def ship_system(*, n_lines=9, n_fenders=5, mbl=6.0e5, pretension=4.0e4, hysteresis=0.0, mu=0.0,
                fender_gap=0.05, cog_rest=COG_REST, linear_lines=False) -> MooringSystem:
    """9 lines (head, breasts, springs, stern) and 5 fenders by default.

    ``linear_lines``: a straight strain→tension curve (MBL at 20 % strain) instead of the
    stiffening one, so that the only line nonlinearity is geometric (RAO tests).
    """
    # fairlead x (body, from CoG), bollard x (earth) per line: a typical ferry plan
    fx = np.array([80.0, 75.0, 60.0, 40.0, 10.0, -40.0, -60.0, -75.0, -78.0])[:n_lines]
    bx = np.array([120.0, 95.0, 62.0, 10.0, 45.0, -10.0, -62.0, -95.0, -120.0])[:n_lines]
    fair = np.stack([fx, np.full(n_lines, -HALF_BEAM + 0.5), np.full(n_lines, 5.5)], axis=1)
    boll = np.stack([bx, np.full(n_lines, -3.0), np.full(n_lines, 2.5)], axis=1)
    cog = np.array(cog_rest, float)
    fpos = np.stack([np.array([-60.0, -30.0, 0.0, 30.0, 60.0])[:n_fenders],
                     np.full(n_fenders, -fender_gap + (cog[1] - HALF_BEAM)),
                     np.full(n_fenders, 2.0)], axis=1)
    # fender faces at the berth line shifted so the gap at rest is fender_gap
    fpos[:, 1] = cog[1] - HALF_BEAM - fender_gap
    return MooringSystem(
        cog_rest_E=cog, half_beam=HALF_BEAM,
        line_names=[f"L{i + 1}" for i in range(n_lines)],
        line_fairlead_B=fair, line_bollard_E=boll,
        line_strain=np.tile(np.array([0.0, 0.2]) if linear_lines else STRAIN, (n_lines, 1)),
        line_tension=np.tile(np.array([0.0, mbl]) if linear_lines else TENSION_FRAC * mbl, (n_lines, 1)),
        line_mbl=np.full(n_lines, mbl), line_pretension=np.full(n_lines, pretension),
        line_diameter=np.full(n_lines, 0.064),
        fender_names=[f"F0{j + 1}" for j in range(n_fenders)], fender_type=["spc"] * n_fenders,
        fender_pos_E=fpos, fender_deflection=np.tile(SPC_DEFL, (n_fenders, 1)),
        fender_reaction=np.tile(SPC_REAC, (n_fenders, 1)),
        fender_hysteresis=np.full(n_fenders, hysteresis), fender_mu=np.full(n_fenders, mu),
    )


def _reference_output_dataset(dt, motion, velocity, acc, tension, reaction, broken, x_eq, names, fnames, attrs):
    """The output Dataset as ``run_system`` built it directly, without the cached
    template, kept as the reference."""
    from mooredsim.solver.radiation import DOFS

    t = np.arange(motion.shape[0]) * dt
    return xr.Dataset(
        {
            "motion": (("time", "dof"), motion, {"units": "m, m, m, rad, rad, rad",
                                                 "long_name": "CoG position in E and Tait-Bryan angles"}),
            "velocity": (("time", "dof"), velocity, {"units": "m/s, m/s, m/s, rad/s, rad/s, rad/s"}),
            "acceleration_sensor": (("time", "axis"), acc, {"units": "m/s2",
                                                            "long_name": "sensor acceleration, body axes, gravity removed"}),
            "line_tension": (("time", "line"), tension, {"units": "N"}),
            "fender_reaction": (("time", "fender"), reaction, {"units": "N"}),
            "line_broken_time": (("line",), broken, {"units": "s"}),
            "equilibrium": (("dof",), x_eq, {"units": "m, m, m, rad, rad, rad"}),
        },
        coords={"time": ("time", t, {"units": "s"}), "dof": list(DOFS), "axis": ["x", "y", "z"],
                "line": list(names), "fender": list(fnames)},
        attrs=attrs,
    )


def _output_arrays(rng, n, nl, nf):
    return (rng.normal(size=(n, 6)), rng.normal(size=(n, 6)), rng.normal(size=(n, 3)), rng.normal(size=(n, nl)),
            rng.normal(size=(n, nf)), np.where(rng.random(nl) < 0.5, np.nan, rng.normal(size=nl)), rng.normal(size=6))


def test_output_dataset_from_cached_template_is_identical_to_direct_construction():
    """Property: ``run.output_dataset`` (coordinates from a cached template) gives the
    same Dataset as the direct ``xr.Dataset`` construction — variables, dims, coords,
    indexes, attrs, dtypes (``xr.testing.assert_identical``, exact) — for several time
    grids and name sets hitting and missing the cache, takes the arrays without copy, and
    the runs sharing a template share no mutable attrs."""
    from mooredsim.solver.run import output_dataset

    rng = np.random.default_rng(3)
    cases = [(0.2, 101, ["L1", "L2", "L3"], ["F01", "F02"]), (0.1, 57, ["H1"], ["F01", "F02", "F03"]),
             (0.2, 101, ["L1", "L2", "L3"], ["F01", "F02"]), (0.2, 101, ["A", "B", "C"], ["F01", "F02"]),
             (0.2, 40, [], ["F01"])]
    seen = []
    for dt, n, names, fnames in cases:
        arrays = _output_arrays(rng, n, len(names), len(fnames))
        attrs = {"failed": bool(rng.random() < 0.5), "failure_reason": "", "dt_s": dt, "ramp_s": 300.0,
                 "radiation": "state_space", "integrator": "verlet", "state_effects": "",
                 "sensor_B_m": rng.normal(size=3)}
        ref = _reference_output_dataset(dt, *arrays, names, fnames, dict(attrs))
        ds = output_dataset(dt, *arrays, names, fnames, dict(attrs))
        xr.testing.assert_identical(ds, ref)
        for name, arr in zip(("motion", "velocity", "acceleration_sensor", "line_tension", "fender_reaction",
                              "line_broken_time", "equilibrium"), arrays):
            assert ds[name].values is arr, name
        seen.append(ds)
    # the first and third case share a template: attrs edited on one run stay there
    seen[0]["motion"].attrs["units"] = "changed"
    seen[0].attrs["failed"] = "changed"
    seen[0]["time"].attrs["units"] = "changed"
    assert seen[2]["motion"].attrs["units"] == "m, m, m, rad, rad, rad"
    assert seen[2].attrs["failed"] != "changed"
    assert seen[2]["time"].attrs["units"] == "s"


def _reference_equilibrium(mod, sa, Chs, x_ref, f_mean, eff_p, eff_off, length_scale=10.0):
    """The equilibrium as solved before ``static_residual``: MINPACK hybr on
    ``total_force / scale`` through the numba dispatcher (allocating tables per call)."""
    from scipy.optimize import root

    R, Tm = np.zeros((3, 3)), np.zeros((3, 3))
    tens, reac, f = np.zeros(sa["n_lines"]), np.zeros(sa["n_fenders"]), np.zeros(6)
    f_ref = max(1.0e4, float(np.abs(f_mean[:3]).max()), float(sa["l_pre"].sum()))
    scale = np.array([f_ref] * 3 + [f_ref * length_scale] * 3)
    args = (np.zeros(6), f_mean.reshape(1, 6), 0, Chs, x_ref, sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"],
            sa["l_tension"], sa["broken"].copy(), sa["f_pos"], sa["half_beam"], sa["f_defl"], sa["f_reac"], sa["f_h"],
            sa["f_mu"], sa["v_reg"], eff_p, eff_off, R, Tm, tens, reac, f)

    def resid(q):
        mod.total_force(0.0, np.ascontiguousarray(q, dtype=float), *args)
        return f / scale

    q = root(resid, np.array(x_ref, dtype=float), method="hybr", options={"xtol": 1e-13}).x
    resid(q)
    return q, tens.copy(), reac.copy()


def test_equilibrium_through_static_residual_equals_total_force_solve_bit_for_bit():
    """Property: ``solve_equilibrium`` (generated ``static_residual``: tables precomputed,
    compiled entry point, scaling inside) returns exactly (tolerance 0) the equilibrium,
    tensions and reactions of hybr on ``total_force / scale`` through the dispatcher,
    under mean loads that push the ship onto its fenders (lines and fenders active),
    off them, and with state effects (current drag, which loads the ship at rest, and
    quadratic roll damping)."""
    from mooredsim.effects import registry
    from mooredsim.solver import codegen
    from mooredsim.solver.equilibrium import solve_equilibrium
    from mooredsim.solver.radiation import closed_form_database
    from mooredsim.solver.run import prepare_model, system_arrays

    model = prepare_model(closed_form_database(coupling=0.2), 0.2, "none")
    sa = system_arrays(ship_system(hysteresis=0.1, mu=0.2))
    current, roll = registry.get("current"), registry.get("quadratic_roll_damping")
    # current 0.8 m/s from the quay side: (Vc_x, Vc_y, ½ρLT, L, C_X0, C_Y0, C_N0); roll (B1, B2)
    p_cur = np.array([0.3, -0.8, 0.5 * 1025.0 * 140.0 * 6.4, 140.0, 0.05, 0.9, 0.05])
    n_contact = 0
    for effects, eff_p, eff_off in (([], np.zeros(0), np.zeros(1, np.int64)),
                                    ([current, roll], np.concatenate([p_cur, [1.0e7, 3.0e8]]),
                                     np.array([0, 7, 9], np.int64))):
        mod = codegen.integrator_module(effects)
        for f_mean in (np.array([2.0e5, -6.0e5, 0.0, 1.0e6, 0.0, -3.0e6]),
                       np.array([-1.0e5, 3.0e5, 0.0, -2.0e5, 0.0, 1.0e6])):
            fast = solve_equilibrium(mod, sa, model.Chs, sa["x_ref"], f_mean, eff_p, eff_off, newton_iter=0)
            ref = _reference_equilibrium(mod, sa, model.Chs, sa["x_ref"], f_mean, eff_p, eff_off)
            assert np.max(fast[1]) > 0.0  # lines loaded
            n_contact += int(np.max(fast[2]) > 0.0)
            for a, b in zip(fast, ref):
                np.testing.assert_array_equal(a, b)
            # the default path (compiled Newton) finds the same root to rounding
            newton = solve_equilibrium(mod, sa, model.Chs, sa["x_ref"], f_mean, eff_p, eff_off)
            np.testing.assert_allclose(newton[0], ref[0], rtol=0, atol=1e-9)
            np.testing.assert_allclose(newton[1], ref[1], rtol=1e-7, atol=1e-3)
            np.testing.assert_allclose(newton[2], ref[2], rtol=1e-7, atol=1e-3)
    assert 1 <= n_contact <= 3  # fenders loaded in some solves and free in others


def test_newton_equilibrium_converges_to_the_rounding_floor_and_falls_back_where_singular():
    """Property: the compiled Newton's scaled residual is at the rounding floor (≤ 1e-12,
    against the 1e-9 acceptance), in a handful of iterations, from the rest position,
    under loads that bring fenders into contact and lines close to slack; a system no
    line or fender holds in surge (all lines broken, no fender) has a singular Jacobian,
    so Newton reports status 1 and ``solve_equilibrium`` falls back on MINPACK, which
    fails too: EquilibriumError."""
    import pytest

    from mooredsim.solver import codegen
    from mooredsim.solver.equilibrium import EquilibriumError, solve_equilibrium, static_buffer
    from mooredsim.solver.radiation import closed_form_database
    from mooredsim.solver.run import prepare_model, system_arrays

    mod = codegen.integrator_module([])
    model = prepare_model(closed_form_database(coupling=0.2), 0.2, "none")
    rng = np.random.default_rng(3)
    sa = system_arrays(ship_system(hysteresis=0.1, mu=0.2))
    iters = []
    for k in range(12):
        f_mean = np.concatenate([rng.uniform(-4e5, 4e5, 2), [0.0], rng.uniform(-2e6, 2e6, 1), [0.0],
                                 rng.uniform(-4e6, 4e6, 1)])
        scale = np.array([max(1.0e4, np.abs(f_mean[:3]).max(), sa["l_pre"].sum())] * 3 + [0.0] * 3)
        scale[3:] = scale[0] * 10.0
        buf, dims, views = static_buffer(sa, model.Chs, sa["x_ref"], f_mean, np.zeros(0), scale)
        q = sa["x_ref"].copy()
        w = np.zeros((6, 6)), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6)
        it, r, status = mod.static_newton(q, buf, dims, sa["broken"].copy(), np.zeros(1, np.int64), 50, 1e-13, *w)
        assert status == 0 and r <= 1e-12, (k, it, r, status)
        assert np.array_equal(views["out"], views["f"] / scale)  # the buffer holds the returned state's residual
        iters.append(it)
        q2, _, _ = solve_equilibrium(mod, sa, model.Chs, sa["x_ref"], f_mean, np.zeros(0), np.zeros(1, np.int64))
        assert np.array_equal(q2, q)
    assert max(iters) <= 30 and min(iters) >= 2, iters
    loose = ship_system(n_lines=9, n_fenders=0)
    sl = system_arrays(loose)
    sl["broken"][:] = True
    push = np.array([1e5, 0, 0, 0, 0, 0.0])
    buf, dims, _ = static_buffer(sl, model.Chs, sl["x_ref"], push, np.zeros(0), np.full(6, 1e5))
    w = np.zeros((6, 6)), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6)
    _, _, status = mod.static_newton(sl["x_ref"].copy(), buf, dims, sl["broken"].copy(), np.zeros(1, np.int64),
                                     50, 1e-13, *w)
    assert status == 1
    with pytest.raises(EquilibriumError):
        solve_equilibrium(mod, sl, model.Chs, sl["x_ref"], push, np.zeros(0), np.zeros(1, np.int64))


def test_sensor_acceleration_wrapper_equals_reference_kernel_bit_for_bit():
    """Property: ``run.sensor_acceleration`` (validation of the arrays, then the kernel)
    gives exactly (tolerance 0) the numbers of ``kernel.sensor_acceleration_body`` (the
    reference of the integrators' in-step sensor acceleration) on a random state history with small angles
    (the Taylor branch of ``sincos``, |x| ≤ 0.02 rad), large angles (libm, up to ±1.5
    rad), angles at the branch boundary, and NaN rows (a failed run's tail)."""
    from mooredsim.solver.kernel import SINCOS_TAYLOR_MAX, sensor_acceleration_body
    from mooredsim.solver.run import sensor_acceleration

    rng = np.random.default_rng(17)
    n = 4000
    x = rng.normal(size=(n, 6)) * np.array([2.0, 2.0, 0.5, 0.01, 0.01, 0.01])
    x[n // 2:, 3:] = rng.uniform(-1.5, 1.5, size=(n - n // 2, 3))
    x[:40, 3:] = SINCOS_TAYLOR_MAX * rng.choice([-1.0, 1.0], size=(40, 3)) * (1 + rng.choice([-1, 0, 1], size=(40, 3)) * 1e-15)
    v = rng.normal(size=(n, 6)) * 0.05
    a = rng.normal(size=(n, 6)) * 0.05
    x[-7:] = np.nan
    s_B = np.array([-60.0, 11.0, 14.0])
    ref = np.empty((n, 3))
    sensor_acceleration_body(x, v, a, s_B, ref)
    got = sensor_acceleration(x, v, a, s_B)
    np.testing.assert_array_equal(got, ref)
    assert np.isnan(got[-7:]).all() and np.isfinite(got[:-7]).all()
    assert np.abs(got[:-7]).max() > 0.1  # the rotational terms are exercised


def test_output_block_views_are_disjoint_contiguous_and_one_allocation():
    """``run.output_block`` (the five output arrays of a run as views of one float64
    block, so that a 3-h run's ≈ 13 MB are one allocation above numpy's 4 MiB huge-page
    threshold): each array has its shape, is C-contiguous (the kernel's array type) and
    float64; the five views tile the block without overlap (each filled with its own
    value, every other keeps its values; their total size equals the block's);
    ``fill_nan`` gives NaN everywhere.  A run's Dataset variables share that one base
    block, and the record equals the one computed with separately allocated outputs
    exactly (tolerance 0: the kernel writes the same numbers whatever the memory)."""
    from mooredsim.solver.run import output_block, prepare_model, make_forcing, run_system
    from mooredsim.solver.radiation import closed_form_database

    rows, nl, nf, ns = 57, 9, 5, 41
    views = output_block(rows, nl, nf, ns)
    shapes = [(rows, 6), (rows, 6), (rows, nl), (rows, nf), (ns, 3)]
    assert [v.shape for v in views] == shapes
    assert all(v.flags.c_contiguous and v.dtype == np.float64 for v in views)
    base = views[0].base
    assert all(v.base is base for v in views) and base.size == sum(r * w for r, w in shapes)
    for k, v in enumerate(views):
        v[...] = float(k)
    for k, v in enumerate(views):
        assert np.all(v == float(k)), k
    assert all(np.isnan(v).all() for v in output_block(rows, nl, nf, ns, fill_nan=True))
    # the block of a record="maxima" run: no velocity rows, one NaN row of load maxima
    mx = output_block(rows, nl, nf, ns, v_rows=0, load_rows=1)
    assert [v.shape for v in mx] == [(rows, 6), (0, 6), (1, nl), (1, nf), (ns, 3)]
    assert np.isnan(mx[2]).all() and np.isnan(mx[3]).all() and mx[0].base is mx[4].base

    db = closed_form_database(coupling=0.2)
    model = prepare_model(db, 0.2, "state_space")
    t = np.arange(2 * int(round((60.0 + 20.0) / 0.2)) + 1) * 0.1
    F = np.zeros((t.size, 6))
    F[:, 1] = 2.0e5 * np.sin(2 * np.pi * t / 9.0)
    F[:, 5] = 1.0e6 * np.cos(2 * np.pi * t / 11.0)
    forcing = make_forcing(model, F, ramp_s=20.0, duration_s=60.0)
    ds = run_system(forcing, ship_system(hysteresis=0.1, mu=0.2), sensor_B=(10.0, 2.0, 5.0))
    bases = {id(np.asarray(ds[v].values).base) for v in
             ("motion", "velocity", "acceleration_sensor", "line_tension", "fender_reaction")}
    assert len(bases) == 1, bases

    # the same run with separately allocated outputs
    import mooredsim.solver.run as run_mod

    def separate(rows_, nl_, nf_, ns_, *, fill_nan=False, v_rows=None, load_rows=None):
        assert v_rows is None and load_rows is None  # a history run
        mk = (lambda s: np.full(s, np.nan)) if fill_nan else np.empty
        return mk((rows_, 6)), mk((rows_, 6)), mk((rows_, nl_)), mk((rows_, nf_)), mk((ns_, 3))

    orig = run_mod.output_block
    run_mod.output_block = separate
    try:
        ds_sep = run_system(forcing, ship_system(hysteresis=0.1, mu=0.2), sensor_B=(10.0, 2.0, 5.0))
    finally:
        run_mod.output_block = orig
    assert not ds.attrs["failed"]
    xr.testing.assert_identical(ds, ds_sep)


def test_kernel_sensor_acceleration_equals_separate_pass_bit_for_bit():
    """Property: the sensor acceleration that the generated integrators compute at each
    recorded step (``out_acc``, rows from ``k_sensor`` on) equals exactly (tolerance 0)
    the separate pass ``run.sensor_acceleration`` over the recorded position, velocity
    and CoG acceleration of the same run (the reference, itself bit-identical to
    ``kernel.sensor_acceleration_body``), for both integrators, a sensor 60 m aft, 11 m
    to port and 14 m up; and ``run_system``'s ``acceleration_sensor`` is that array, NaN
    after the last step of a run that diverges (offset limit 0.05 m)."""
    from mooredsim.solver import codegen
    from mooredsim.solver.radiation import closed_form_database
    from mooredsim.solver.run import (integrate, make_forcing, prepare_model, run_system, sensor_acceleration,
                                      solve_equilibrium, system_arrays)

    db = closed_form_database(coupling=0.2)
    s_B = np.array([-60.0, 11.0, 14.0])
    for integrator in ("verlet", "rk4"):
        model = prepare_model(db, 0.2, "state_space", integrator=integrator)
        t = np.arange(2 * int(round((60.0 + 20.0) / 0.2)) + 1) * 0.1
        F = np.zeros((t.size, 6))
        F[:, 1] = 2.0e5 * np.sin(2 * np.pi * t / 9.0)
        F[:, 3] = 3.0e6 * np.sin(2 * np.pi * t / 13.0)
        F[:, 5] = 1.0e6 * np.cos(2 * np.pi * t / 11.0)
        forcing = make_forcing(model, F, ramp_s=20.0, duration_s=60.0)
        system = ship_system(hysteresis=0.1, mu=0.2)
        mod = codegen.integrator_module([])
        sa = system_arrays(system)
        f_mean, F_ramped = forcing._shared()
        x_eq, _, _ = solve_equilibrium(mod, sa, model.Chs, sa["x_ref"], f_mean, forcing.eff_p, forcing.eff_off)
        n, k0 = forcing.n_steps, int(round(forcing.ramp_s / forcing.dt))
        out_x, out_v, out_a = (np.full((n + 1, 6), np.nan) for _ in range(3))
        out_T, out_R = np.zeros((n + 1, sa["n_lines"])), np.zeros((n + 1, sa["n_fenders"]))
        acc = np.full((n + 1 - k0, 3), np.nan)
        status, last = integrate(mod, model, F_ramped, sa, x_eq, np.zeros(6), forcing.eff_p, forcing.eff_off,
                                 50.0, 0.5, out_x, out_v, out_a, out_T, out_R, np.full(sa["n_lines"], np.nan),
                                 out_acc=acc, sensor_B=s_B, k_sensor=k0)
        assert (status, last) == (0, n), integrator
        ref = sensor_acceleration(out_x[k0:], out_v[k0:], out_a[k0:], s_B)
        np.testing.assert_array_equal(acc, ref)
        assert np.abs(out_x[k0:, 3:]).max() > 1e-3  # the rotational terms are exercised
        ds = run_system(forcing, system, sensor_B=s_B)
        np.testing.assert_array_equal(ds.acceleration_sensor.values, acc)
        bad = run_system(forcing, system, sensor_B=s_B, max_offset_m=0.05)
        assert bad.attrs["failed"] and "diverged" in bad.attrs["failure_reason"], bad.attrs
        a_bad = bad.acceleration_sensor.values
        ok = np.isfinite(bad.motion.values).all(axis=1)
        assert 0 < ok.sum() < ok.size
        np.testing.assert_array_equal(np.isfinite(a_bad).all(axis=1), ok)
        np.testing.assert_array_equal(a_bad[ok], acc[ok])


def test_column_mean_equals_numpy_axis0_mean_bit_for_bit_and_forcing_mean_uses_it():
    """The excitation's record mean (Forcing.mean) by one numba pass: numpy's numbers."""
    import pytest

    from mooredsim.solver.kernel import column_mean

    rng = np.random.default_rng(7)
    for n, k0 in ((111001, 3000), (5, 0), (1001, 1000), (20000, 1)):
        # columns of very different scale and offset (forces in N, moments in N·m)
        a = rng.standard_normal((n, 6)) * 10.0 ** rng.uniform(-3, 7, 6) + rng.uniform(-1e6, 1e6, 6)
        got = column_mean(a, k0)
        assert np.array_equal(got, a[k0:].mean(axis=0)), (n, k0)
    a = rng.standard_normal((111001, 6)) * 1e5 + 3e6
    from mooredsim.solver.run import Forcing

    f = Forcing(model=None, force=a[:1001], dt=0.2, ramp_s=10.0, duration_s=100.0)
    assert np.array_equal(f.mean, a[100:1001].mean(axis=0))
    with pytest.raises(ValueError, match="ramp"):
        _ = Forcing(model=None, force=a[:100], dt=0.2, ramp_s=10.0, duration_s=100.0).mean


def test_equilibrium_with_the_hull_on_the_fender_faces_at_rest_is_found_by_a_shifted_start():
    """Property: with the hull exactly on the fender faces at rest (gap 0, a kink of the
    force), Newton from the rest position stalls for this load (scaled residual 0.77;
    so did MINPACK on 79 runs of the default catalog), and ``solve_equilibrium`` then
    finds the equilibrium from the rest position shifted 1 cm in sway
    (``RETRY_SHIFTS``): residual ≤ 1e-9, fenders loaded, the same root as Newton from
    that start to the last bit."""
    from mooredsim.solver import codegen
    from mooredsim.solver.equilibrium import RETRY_SHIFTS, solve_equilibrium, static_buffer
    from mooredsim.solver.radiation import closed_form_database
    from mooredsim.solver.run import prepare_model, system_arrays

    mod = codegen.integrator_module([])
    model = prepare_model(closed_form_database(coupling=0.2), 0.2, "none")
    sa = system_arrays(ship_system(fender_gap=0.0, pretension=4.0e4, hysteresis=0.1))
    f_mean = np.array([31567.0, 56355.0, 0.0, 696582.0, 0.0, -2127159.0])
    f_ref = max(1.0e4, float(np.abs(f_mean[:3]).max()), float(sa["l_pre"].sum()))
    scale = np.array([f_ref] * 3 + [f_ref * 10.0] * 3)
    w = np.zeros((6, 6)), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6)

    def newton_from(shift):
        buf, dims, views = static_buffer(sa, model.Chs, sa["x_ref"], f_mean, np.zeros(0), scale)
        q = sa["x_ref"].copy()
        q[1] += shift
        _, r, _ = mod.static_newton(q, buf, dims, sa["broken"].copy(), np.zeros(1, np.int64), 50, 1e-13, *w)
        return q, r

    assert RETRY_SHIFTS[0] == 0.0 and newton_from(0.0)[1] > 0.1  # the kink stalls the rest start
    q, T, R = solve_equilibrium(mod, sa, model.Chs, sa["x_ref"], f_mean, np.zeros(0), np.zeros(1, np.int64))
    q_shift, r_shift = newton_from(RETRY_SHIFTS[1])
    assert r_shift <= 1e-12
    np.testing.assert_array_equal(q, q_shift)
    assert np.max(R) > 0.0 and np.max(T) > 0.0
