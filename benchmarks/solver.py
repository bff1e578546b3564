"""Speed of the time-domain solver: one 3-h run (54,000 steps of 0.2 s).

Prints ``name=value`` lines:

Times are CPU times of this process (``time.process_time``; the machine is shared, so
wall time mostly measures the other jobs), plus ``wall_ms_per_run`` for reference.

``ms_per_run``            median CPU time of ``run_system`` (equilibrium + kernel +
                          outputs) with the default integrator (``verlet``) for a 3-h run,
                          9 lines, 5 fenders, state-space radiation, excitation =
                          first-order waves + slow drift + wind (summed once, not timed:
                          it is shared by every configuration of an hour);
``ms_per_run_rk4``        the same with ``simulation.integrator: rk4`` (same run, same
                          process), and ``speedup_vs_rk4`` their ratio;
``ms_per_run_batched``    median per-run CPU time of ``simulate_batch`` on ``batch_size``
                          catalog-like configurations sharing that forcing (the study
                          case's catalog rows 0, 100, 300, 600, else variants of the test
                          system), as a catalog job runs its configurations of one
                          (hour, seed); ``ms_per_run_unbatched`` the same systems one by one
                          through ``run_system`` (same process, alternating rounds, the
                          order swapped every round);
``ms_kernel``             the same, integrator call only (``ms_kernel_rk4`` for RK4), the
                          sensor acceleration of the recorded rows included (the kernel
                          computes it at each recorded step);
``ms_kernel_no_memory``   integrator without radiation memory (lines + fenders + scheme);
``ms_kernel_lines_only``  integrator without memory and fenders (the differences give the
                          cost of the memory and of the fenders; ``parts_completed=1``
                          when both ran the whole record); ``_rk4`` suffixes for RK4;
``ms_forcing``            preparing that excitation once (per hour and seed);
``ratio_vs_convolution``  run time with direct-convolution memory (verlet) / ``ms_per_run``;
``ratio_vs_numpy``        a plain NumPy/SciPy implementation of the same equations and the
                          same scheme (velocity Verlet with the exact radiation-state step,
                          same forces, written with array operations and
                          ``scipy.spatial.transform``-free NumPy) on a 60-s record (after
                          a warm-up call; its per-run set-up counted once, its steps
                          scaled to 3 h), / ``ms_per_run``.

The hydrodynamic database is ``--hydro PATH`` (a database of mooredsim.hydro) or, by
default, the closed-form database of :mod:`mooredsim.solver.radiation`.  The mooring
system is the study case's (``mooredsim.mooring.layout.build_system`` on the first
catalog row) when the configuration and database allow, else the test system of
``tests/test_solver_support.py``.  Run on one core: ``taskset -c 0 python benchmarks/solver.py``.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _case(hydro_path, cfg_path):
    from mooredsim.config.hours import hour_record, selected_hours
    from mooredsim.config.validate import load_config
    from mooredsim.solver.run import prepare_forcing

    cfg = load_config(cfg_path)
    cfg["simulation"]["effects"] = {"first_order_waves": {}, "slow_drift": {}, "wind": {}}
    if hydro_path:
        from mooredsim.hydro.database import load_database

        hydro = load_database(hydro_path)
    else:
        from mooredsim.solver.radiation import closed_form_database

        hydro = closed_form_database(coupling=0.2)
    rec = hour_record(selected_hours(cfg).iloc[0])
    t0 = time.process_time()
    forcing = prepare_forcing(cfg, hydro, rec, 0, 11)
    t_forcing = time.process_time() - t0
    system = None
    if "cog_ship_frame" in hydro.attrs:
        from mooredsim.catalog.design import build_catalog
        from mooredsim.mooring.layout import build_system

        row = build_catalog(cfg).iloc[0].to_dict()
        system = build_system(cfg, rec["plan"], row, rec["sea_level_m"], np.asarray(hydro.attrs["cog_ship_frame"]))
    if system is None or system.n_lines != 9 or system.n_fenders != 5:
        sys.path.insert(0, str(ROOT / "tests"))
        from test_solver_support import ship_system

        system = ship_system(hysteresis=0.1, mu=0.2)
    return cfg, hydro, forcing, system, t_forcing


def _batch_systems(cfg, hydro, system, size=4):
    """``size`` catalog-like configurations for one forcing: the study case's catalog rows
    0, 100, 300, 600 (same plan and hour as the benchmark's system) when the database
    allows, else the test system with other pretensions, hystereses and frictions."""
    if "cog_ship_frame" in hydro.attrs:
        from mooredsim.catalog.design import build_catalog
        from mooredsim.config.hours import hour_record, selected_hours
        from mooredsim.mooring.layout import build_system

        rec = hour_record(selected_hours(cfg).iloc[0])
        cat = build_catalog(cfg)
        rows = [min(i, len(cat) - 1) for i in (0, 100, 300, 600)][:size]
        out = [build_system(cfg, rec["plan"], cat.iloc[i].to_dict(), rec["sea_level_m"],
                            np.asarray(hydro.attrs["cog_ship_frame"])) for i in rows]
        if all(s.n_lines == system.n_lines and s.n_fenders == system.n_fenders for s in out):
            return out
    sys.path.insert(0, str(ROOT / "tests"))
    from test_solver_support import ship_system

    return [ship_system(pretension=p, hysteresis=h, mu=m)
            for p, h, m in ((4.0e4, 0.1, 0.2), (6.0e4, 0.0, 0.2), (4.0e4, 0.2, 0.0), (8.0e4, 0.1, 0.3))][:size]


def _numpy_run(forcing, system, n_steps, scheme="verlet", clock=None):
    """Plain NumPy implementation of the same equations (state-space memory), for the
    speed ratio: ``scheme="verlet"`` the default integrator (velocity Verlet, radiation
    states by their exact first-order-hold step, dense block-diagonal matrices), or
    ``"rk4"``.  ``clock`` (a list, verlet): the CPU time at the end of the per-run
    set-up (the radiation maps) is appended to it."""
    from mooredsim.solver.radiation import foh_discretisation
    from mooredsim.solver.run import system_arrays

    m, rad = forcing.model, forcing.model.radiation
    sa = system_arrays(system)
    F = forcing.ramped()
    nz = rad.n_z
    Abig = np.zeros((nz, nz))
    Bbig = np.zeros((nz, 6))
    Cbig = np.zeros((6, nz))
    for k in range(len(rad.ss_order)):
        o, r = rad.ss_off[k], rad.ss_order[k]
        Abig[o:o + r, o:o + r] = rad.ss_A[k, :r, :r]
        Bbig[o:o + r, rad.ss_rad[k]] = rad.ss_B[k, :r]
        Cbig[rad.ss_infl[k], o:o + r] += rad.ss_C[k, :r]
    fair, boll, L0 = sa["fair_B"], sa["boll_E"], sa["L0"]
    fpos = sa["f_pos"]

    def rot(q):
        cf, sf, ct, st, cp, sp = np.cos(q[3]), np.sin(q[3]), np.cos(q[4]), np.sin(q[4]), np.cos(q[5]), np.sin(q[5])
        R = np.array([[cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
                      [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
                      [-st, ct * sf, ct * cf]])
        Tm = np.array([[cp * ct, -sp, 0.0], [sp * ct, cp, 0.0], [-st, 0.0, 1.0]])
        return R, Tm

    def deriv(k, x, v, z):
        R, Tm = rot(x)
        f = F[k] - m.Chs @ (x - sa["x_ref"]) - Cbig @ z
        r = fair @ R.T
        d = boll - (x[:3] + r)
        L = np.linalg.norm(d, axis=1)
        eps = L / L0 - 1
        T = np.array([np.interp(e, sa["l_strain"][i], sa["l_tension"][i]) if e > 0 else 0.0 for i, e in enumerate(eps)])
        Fl = (T / L)[:, None] * d
        f[:3] += Fl.sum(0)
        f[3:] += Tm.T @ np.cross(r, Fl).sum(0)
        p = (fpos - x[:3]) @ R
        cB = np.stack([p[:, 0], np.full(len(p), -sa["half_beam"]), p[:, 2]], axis=1)
        rc = cB @ R.T
        delta = fpos[:, 1] - (x[1] + rc[:, 1])
        w = Tm @ v[3:]
        vc = v[:3] + np.cross(w, rc)
        R0 = np.array([np.interp(dd, sa["f_defl"][j], sa["f_reac"][j]) if dd > 0 else 0.0 for j, dd in enumerate(delta)])
        Rn = R0 * (1 - sa["f_h"] * 0.5 * (1 - np.tanh(-vc[:, 1] / sa["v_reg"])))
        vt = np.hypot(vc[:, 0], vc[:, 2]) + 1e-300
        g = sa["f_mu"] * Rn * np.tanh(vt / sa["v_reg"]) / vt
        Ff = np.stack([-g * vc[:, 0], Rn, -g * vc[:, 2]], axis=1)
        f[:3] += Ff.sum(0)
        f[3:] += Tm.T @ np.cross(rc, Ff).sum(0)
        return m.Minv @ f, Abig @ z + Bbig @ v

    x = sa["x_ref"].copy()
    v = np.zeros(6)
    z = np.zeros(nz)
    dt = forcing.dt
    if scheme == "verlet":
        Phi = np.zeros((nz, nz))
        G0 = np.zeros((nz, 6))
        G1 = np.zeros((nz, 6))
        for k in range(len(rad.ss_order)):
            o, r = rad.ss_off[k], rad.ss_order[k]
            P, g0, g1 = foh_discretisation(rad.ss_A[k, :r, :r], rad.ss_B[k, :r], dt)
            Phi[o:o + r, o:o + r] = P
            G0[o:o + r, rad.ss_rad[k]] = g0
            G1[o:o + r, rad.ss_rad[k]] = g1
        if clock is not None:
            clock.append(time.process_time())  # end of the per-run set-up
        a, _ = deriv(0, x, v, z)
        vs = v
        for n in range(n_steps):
            x = x + dt * v + 0.5 * dt * dt * a
            z = Phi @ (z + G1 @ (v - vs)) + G0 @ v
            vs = v + dt * a
            z = z + G1 @ vs
            a_new, _ = deriv(2 * n + 2, x, vs, z)
            v = v + 0.5 * dt * (a + a_new)
            a = a_new
        return x
    for n in range(n_steps):
        a1, dz1 = deriv(2 * n, x, v, z)
        a2, dz2 = deriv(2 * n + 1, x + dt / 2 * v, v + dt / 2 * a1, z + dt / 2 * dz1)
        v2 = v + dt / 2 * a1
        a3, dz3 = deriv(2 * n + 1, x + dt / 2 * v2, v + dt / 2 * a2, z + dt / 2 * dz2)
        v3 = v + dt / 2 * a2
        a4, dz4 = deriv(2 * n + 2, x + dt * v3, v + dt * a3, z + dt * dz3)
        v4 = v + dt * a3
        x = x + dt / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        z = z + dt / 6 * (dz1 + 2 * dz2 + 2 * dz3 + dz4)
    return x


def _kernel_ms(mod, forcing, system, x_eq, repeat, memory=True, fenders=True, integrator=None):
    """Median CPU ms of the integrator call alone (``integrator``: default the model's);
    ``memory=False`` drops the radiation memory (kernel mode 2), ``fenders=False`` the
    fenders.  Returns (ms, (status, last step))."""
    from mooredsim.solver.run import integrate, system_arrays

    n = forcing.n_steps
    F = forcing.ramped()
    jf = slice(None) if fenders else slice(0, 0)
    kt = []
    for _ in range(repeat):
        sa = system_arrays(system)
        nf = sa["f_pos"][jf].shape[0]
        outs = [np.zeros((n + 1, 6)) for _ in range(2)] + [None, np.zeros((n + 1, sa["n_lines"])), np.zeros((n + 1, nf))]
        k0 = int(round(forcing.ramp_s / forcing.dt))
        t0 = time.process_time()
        status = integrate(mod, forcing.model, F, sa, x_eq, np.zeros(6), forcing.eff_p, forcing.eff_off, 50.0, 0.5,
                           *outs, np.full(sa["n_lines"], np.nan), out_acc=np.zeros((n + 1 - k0, 3)), k_sensor=k0,
                           integrator=integrator, rad_mode=None if memory else 2, fenders=jf)
        kt.append(time.process_time() - t0)
    return 1e3 * statistics.median(kt), status


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hydro", default=None, help="hydrodynamic database (netCDF); default closed-form")
    ap.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)

    from mooredsim.solver import codegen
    from mooredsim.solver.run import make_forcing, prepare_model, run_system, simulate_batch

    cfg, hydro, forcing, system, t_forcing = _case(args.hydro, args.config)
    forcing = dataclasses.replace(forcing, model=dataclasses.replace(forcing.model, integrator="verlet"))
    forcing_rk4 = dataclasses.replace(forcing, model=dataclasses.replace(forcing.model, integrator="rk4"))
    n = forcing.n_steps

    def run_ms(fo):
        run_system(fo, system)  # compile / load the cached kernel
        times, walls = [], []
        for _ in range(args.repeat):
            t0, w0 = time.process_time(), time.perf_counter()
            ds = run_system(fo, system)
            times.append(time.process_time() - t0)
            walls.append(time.perf_counter() - w0)
        return 1e3 * statistics.median(times), 1e3 * statistics.median(walls), ds

    ms, wall, ds = run_ms(forcing)
    ms_rk4, _, ds_rk4 = run_ms(forcing_rk4)

    # several configurations of one forcing: simulate_batch against run_system one by one
    batch = _batch_systems(cfg, hydro, system)
    simulate_batch(forcing, batch)  # compile / load the cached kernels
    tb, tu = [], []

    def one_by_one():
        for s_ in batch:
            run_system(forcing, s_)

    for r in range(2 * max(1, args.repeat // 2) + 1):
        # alternate which goes first (the first of a pair measured ≈ 2 ms lower when both
        # were the same loop over run_system)
        pair = ((tb, lambda: simulate_batch(forcing, batch)), (tu, one_by_one))
        for acc, fn in (pair if r % 2 == 0 else pair[::-1]):
            t0 = time.process_time()
            fn()
            acc.append((time.process_time() - t0) / len(batch))
    ms_batched, ms_unbatched = 1e3 * statistics.median(tb), 1e3 * statistics.median(tu)

    # kernel only, and by part (radiation memory off; fenders off too), both integrators
    mod = codegen.integrator_module([])
    x_eq = ds.equilibrium.values.copy()
    kern = {}
    for integ in ("verlet", "rk4"):
        kern[integ] = (_kernel_ms(mod, forcing, system, x_eq, args.repeat, integrator=integ),
                       _kernel_ms(mod, forcing, system, x_eq, args.repeat, memory=False, integrator=integ),
                       _kernel_ms(mod, forcing, system, x_eq, args.repeat, memory=False, fenders=False,
                                  integrator=integ))

    conv_model = prepare_model(hydro, forcing.dt, "convolution", cfg.get("hydro", {}).get("retardation", {}).get("memory_s"),
                               integrator="verlet")
    conv = make_forcing(conv_model, forcing.force, ramp_s=forcing.ramp_s, duration_s=forcing.duration_s)
    run_system(conv, system)
    ct = []
    for _ in range(max(1, args.repeat // 2)):
        t0 = time.process_time()
        run_system(conv, system)
        ct.append(time.process_time() - t0)

    # the NumPy run: warmed up once (numpy's and scipy's first calls), then its per-run
    # set-up counted once and its 300 steps (60 s) scaled to the 3-h record
    n_np = 300
    _numpy_run(forcing, system, 10, scheme="verlet")
    clock = []
    t0 = time.process_time()
    _numpy_run(forcing, system, n_np, scheme="verlet", clock=clock)
    t1 = time.process_time()
    t_np = (clock[0] - t0) + (t1 - clock[0]) * n / n_np

    print(f"ms_per_run={ms:.1f}")
    print(f"wall_ms_per_run={wall:.1f}")
    print(f"ms_per_run_rk4={ms_rk4:.1f}")
    print(f"speedup_vs_rk4={ms_rk4 / ms:.2f}")
    print(f"ms_per_run_batched={ms_batched:.1f}")
    print(f"ms_per_run_unbatched={ms_unbatched:.1f}")
    print(f"batch_size={len(batch)}")
    for integ, suffix in (("verlet", ""), ("rk4", "_rk4")):
        (k, _), (k1, st1), (k2, st2) = kern[integ]
        print(f"ms_kernel{suffix}={k:.1f}")
        print(f"ms_kernel_no_memory{suffix}={k1:.1f}")
        print(f"ms_kernel_lines_only{suffix}={k2:.1f}")
        print(f"parts_completed{suffix}={int(st1[0] == 0 and st2[0] == 0)}")
    print(f"ms_forcing={1e3 * t_forcing:.1f}")
    print(f"ratio_vs_convolution={statistics.median(ct) * 1e3 / ms:.2f}")
    print(f"ratio_vs_numpy={t_np * 1e3 / ms:.0f}")
    print(f"n_steps={n}")
    print(f"n_lines={system.n_lines}")
    print(f"n_fenders={system.n_fenders}")
    rad = forcing.model.radiation
    print(f"ss_states={rad.n_z}")
    print(f"kernel_states={rad.nz_kernel}")
    print(f"modal_pairs={rad.md_f.shape[0]}")
    print(f"modal_reals={rad.mr_f.shape[0]}")
    print(f"conv_lags={conv_model.radiation.G.shape[1]}")
    print(f"failed={int(ds.attrs['failed'])}")
    print(f"failed_rk4={int(ds_rk4.attrs['failed'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
