"""Run the time-domain model: forcing once per (hour, seed), then any number of systems.

``prepare_forcing(cfg, hydro, hour_record, hour_index, seed) -> Forcing`` sums the
excitation effects on the dt/2 grid, packs the state effects and keeps the system
effects; ``run_system(forcing, system) -> xr.Dataset`` applies the system effects, finds
the static equilibrium and integrates; ``simulate_batch`` runs several systems with one
forcing; ``run_case`` is the one-call entry of the workflow.

Time line: the record starts at t = 0 at rest in the static equilibrium under the mean
loads; the fluctuating part of the excitation is multiplied by a cosine ramp
``r(t) = ½(1 − cos(π t / ramp_s))`` over ``ramp_s``; the outputs start at ``ramp_s``
(the ramp is discarded) and their ``time`` coordinate is measured from there.

Output Dataset (SI): ``motion`` (time, dof) CoG position in E and Euler angles;
``velocity`` (time, dof); ``acceleration_sensor`` (time, axis) kinematic acceleration of
the sensor point along the body axes (gravity removed at rest: a ship at rest reads 0;
the campaign sensor model adds the gravity leak through roll and pitch);
``line_tension`` (time, line); ``fender_reaction`` (time, fender); ``line_broken_time``
(line, NaN if intact, s on the output time axis, negative if during the ramp);
``equilibrium`` (dof); attrs ``failed`` (bool), ``failure_reason`` (str).

With ``record="maxima"`` (the catalog jobs: their stores keep maxima, not histories) a
run keeps ``motion``, ``acceleration_sensor``, ``line_broken_time`` and ``equilibrium``
as above, no ``velocity``, and instead of the tension and reaction histories their
maxima over the output record, ``line_tension_max`` (line) and ``fender_reaction_max``
(fender), formed by the integrator step by step (NaN for a run with no recorded step);
the same numbers as ``numpy.nanmax`` of the histories (tested), with ≈ 70 % less memory
written per run.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from mooredsim.effects import registry
from mooredsim.effects.base import EffectContext
from mooredsim.mooring.fenders import check_fenders
from mooredsim.mooring.lines import unstretched_lengths

from . import codegen
from .equilibrium import EquilibriumError, solve_equilibrium
from .kernel import column_mean, ramp_excitation, sensor_acceleration_body
from .radiation import DOFS, Radiation, build_radiation, dof_matrix, state_space_fit_error

_log = logging.getLogger("mooredsim.solver")
#: warn when a state-space fit departs from K(t) by more than this relative RMS; the
#: hydro stage's target R² ≥ 0.99 allows up to 0.10 (tests: state space and convolution
#: then agree within 2 % RMS in the motions)
SS_FIT_WARN = 0.105

STATUS = {0: "", 1: "diverged (offset beyond the divergence limit)", 2: "non-finite state (NaN/inf)",
          3: "all mooring lines broken"}


@dataclass
class Model:
    """Hydrodynamic matrices for the kernel (from the database)."""

    Minv: np.ndarray  # (6, 6) inverse of M + A∞
    Mtot: np.ndarray  # (6, 6) M + A∞
    Chs: np.ndarray  # (6, 6) hydrostatic stiffness about the CoG
    radiation: Radiation
    dt: float
    integrator: str = "verlet"  # "verlet" (default) or "rk4" (reference), simulation.integrator


INTEGRATORS = ("verlet", "rk4")


def prepare_model(hydro: xr.Dataset, dt: float, radiation: str = "state_space", memory_s: float | None = None,
                  integrator: str = "verlet") -> Model:
    """Invert ``M + A∞`` once and build the radiation arrays for ``radiation``;
    ``integrator`` (``simulation.integrator``) is ``"verlet"`` (one force evaluation per
    step, second order, the default) or ``"rk4"`` (classic RK4, the reference)."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"simulation.integrator: expected one of {INTEGRATORS}, got {integrator!r}")
    for v in ("inertia_matrix", "added_mass_inf", "hydrostatic_stiffness"):
        if v not in hydro:
            raise ValueError(f"hydro database: {v} missing")
    M = dof_matrix(hydro["inertia_matrix"], "inertia_matrix") + dof_matrix(hydro["added_mass_inf"], "added_mass_inf")
    if np.min(np.linalg.eigvalsh(0.5 * (M + M.T))) <= 0:
        raise ValueError("hydro database: inertia_matrix + added_mass_inf is not positive definite")
    C = dof_matrix(hydro["hydrostatic_stiffness"], "hydrostatic_stiffness")
    if not dt > 0:
        raise ValueError(f"simulation.dt_s must be > 0, got {dt}")
    # a database with a frequency-domain fit report (mooredsim.hydro.vectorfit) is judged
    # by it on load: its realisation follows A(ω), B(ω), not the tapered, truncated K(t)
    if radiation == "state_space" and "retardation_kernel" in hydro and "ss_impedance_error" not in hydro:
        err = state_space_fit_error(hydro)
        bad = err.values > SS_FIT_WARN
        if bad.any():
            worst = ", ".join(f"{n} {e:.0%}" for n, e in zip(err.coupling_name.values[bad], err.values[bad]))
            _log.warning("state-space radiation departs from the retardation kernel by more than %.0f %% "
                         "(relative RMS of the impulse response): %s; consider simulation.radiation: "
                         "convolution", 100 * SS_FIT_WARN, worst)
    return Model(np.linalg.inv(M), M, C, build_radiation(hydro, dt, radiation, memory_s), float(dt), integrator)


@dataclass
class Forcing:
    """Excitation on the dt/2 grid plus the resolved state and system effects."""

    model: Model
    force: np.ndarray  # (2 n_steps + 1, 6) N, N·m, unramped, on t = k dt/2
    dt: float
    ramp_s: float
    duration_s: float
    state_effects: list = field(default_factory=list)  # [(StateEffect, params)]
    system_effects: list = field(default_factory=list)  # [(SystemEffect, params)]
    ctx: EffectContext | None = None
    eff_p: np.ndarray = field(default_factory=lambda: np.zeros(0))
    eff_off: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    # mean and ramped excitation, computed once per forcing and shared by every system
    # run with it (run_system); keyed on the identity of ``force`` (not copied by
    # dataclasses.replace)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def n_steps(self) -> int:
        return (self.force.shape[0] - 1) // 2

    @property
    def mean(self) -> np.ndarray:
        """Mean excitation over the output record (after the ramp), N / N·m."""
        k0 = int(round(2 * self.ramp_s / self.dt))
        if not 0 <= k0 < self.force.shape[0]:
            raise ValueError(f"forcing: ramp of {self.ramp_s} s leaves no excitation record to average")
        return column_mean(np.ascontiguousarray(self.force, dtype=np.float64), k0)

    def _shared(self):
        """``(mean, ramped)`` of the unmodified ``force`` array, computed once (the
        arrays are shared between runs: read, never written)."""
        key = (self.ramp_s, self.dt)
        hit = self._cache.get(key)
        if hit is None or hit[0] is not self.force:
            m = self.mean
            hit = (self.force, m, self.ramped(m))
            self._cache.clear()
            self._cache[key] = hit
        return hit[1], hit[2]

    def ramped(self, mean: np.ndarray | None = None) -> np.ndarray:
        """Excitation with its fluctuating part ramped in (``mean`` defaults to :attr:`mean`)."""
        mean = self.mean if mean is None else np.ascontiguousarray(mean, dtype=float)
        out = np.empty_like(self.force)
        ramp_excitation(self.force, mean, 0.5 * self.dt, float(self.ramp_s), out)
        return out


def time_grid(dt: float, ramp_s: float, duration_s: float) -> np.ndarray:
    """The dt/2 excitation grid covering ramp + duration (s)."""
    n_steps = int(round((ramp_s + duration_s) / dt))
    if abs(n_steps * dt - (ramp_s + duration_s)) > 1e-6 * dt * max(1, n_steps):
        raise ValueError(f"simulation: ramp_s + duration_s = {ramp_s + duration_s} s is not a multiple of dt_s = {dt}")
    return np.arange(2 * n_steps + 1) * (0.5 * dt)


def pack_state_effects(state_effects, ctx):
    """Concatenate the packed parameters of the state effects: ``(eff_p, eff_off)``."""
    parts = []
    for eff, params in state_effects:
        p = np.ascontiguousarray(eff.pack(ctx, params), dtype=float).ravel()
        if not np.all(np.isfinite(p)):
            raise ValueError(f"simulation.effects.{eff.name}: packed parameters are not finite")
        parts.append(p)
    off = np.zeros(len(parts) + 1, np.int64)
    for i, p in enumerate(parts):
        off[i + 1] = off[i] + p.size
    eff_p = np.concatenate(parts) if parts else np.zeros(0)
    return eff_p, off


def make_forcing(model: Model, force: np.ndarray, *, ramp_s: float, duration_s: float,
                 state_effects=(), system_effects=(), ctx=None) -> Forcing:
    """A :class:`Forcing` from an excitation array already on the dt/2 grid."""
    force = np.ascontiguousarray(force, dtype=float)
    n = int(round((ramp_s + duration_s) / model.dt))
    if force.shape != (2 * n + 1, 6):
        raise ValueError(f"excitation: expected shape {(2 * n + 1, 6)} on the dt/2 grid, got {force.shape}")
    if not np.all(np.isfinite(force)):
        raise ValueError("excitation: contains NaN or inf")
    eff_p, eff_off = pack_state_effects(state_effects, ctx)
    return Forcing(model, force, model.dt, float(ramp_s), float(duration_s), list(state_effects),
                   list(system_effects), ctx, eff_p, eff_off)


def prepare_forcing(cfg: dict, hydro: xr.Dataset, hour_record: dict, hour_index: int, seed: int) -> Forcing:
    """Resolve ``simulation.effects`` and sum the excitation effects once for (hour, seed)."""
    sim = cfg["simulation"]
    dt = float(sim["dt_s"])
    ramp = float(sim.get("ramp_s", 0.0))
    dur = float(sim["duration_s"])
    model = prepare_model(hydro, dt, sim.get("radiation", "state_space"),
                          cfg.get("hydro", {}).get("retardation", {}).get("memory_s"), sim.get("integrator", "verlet"))
    t = time_grid(dt, ramp, dur)
    ctx = EffectContext(hydro=hydro, hour=hour_record, config=cfg, time=t, seed=int(seed), hour_index=int(hour_index))
    resolved = registry.resolve(sim.get("effects", {}), sim.get("user_effect_modules", ()))
    force = np.zeros((t.size, 6))
    st, sy = [], []
    for eff, params in resolved:
        if eff.kind == "excitation":
            f = np.asarray(eff.excitation(ctx, params), dtype=float)
            if f.shape != force.shape:
                raise ValueError(f"simulation.effects.{eff.name}: excitation has shape {f.shape}, expected {force.shape}")
            force += f
        elif eff.kind == "state":
            st.append((eff, params))
        else:
            sy.append((eff, params))
    return make_forcing(model, force, ramp_s=ramp, duration_s=dur, state_effects=st, system_effects=sy, ctx=ctx)


def system_arrays(system) -> dict:
    """Validated float64/bool arrays of a :class:`MooringSystem` for the kernels."""
    check_fenders(system)
    nl, nf = system.n_lines, system.n_fenders
    out = {
        "n_lines": nl, "n_fenders": nf,
        "fair_B": np.ascontiguousarray(np.asarray(system.line_fairlead_B, float).reshape(nl, 3)),
        "boll_E": np.ascontiguousarray(np.asarray(system.line_bollard_E, float).reshape(nl, 3)),
        "L0": unstretched_lengths(system) if nl else np.zeros(0),
        "l_strain": np.ascontiguousarray(np.asarray(system.line_strain, float).reshape(nl, -1) if nl else np.zeros((0, 2))),
        "l_tension": np.ascontiguousarray(np.asarray(system.line_tension, float).reshape(nl, -1) if nl else np.zeros((0, 2))),
        "mbl": np.asarray(system.line_mbl, float).reshape(nl),
        "l_pre": np.asarray(system.line_pretension, float).reshape(nl),
        "broken": np.zeros(nl, np.bool_),
        "f_pos": np.ascontiguousarray(np.asarray(system.fender_pos_E, float).reshape(nf, 3)),
        "half_beam": float(system.half_beam),
        "f_defl": np.ascontiguousarray(np.asarray(system.fender_deflection, float).reshape(nf, -1) if nf else np.zeros((0, 2))),
        "f_reac": np.ascontiguousarray(np.asarray(system.fender_reaction, float).reshape(nf, -1) if nf else np.zeros((0, 2))),
        "f_h": np.asarray(system.fender_hysteresis, float).reshape(nf),
        "f_mu": np.asarray(system.fender_mu, float).reshape(nf),
        "v_reg": float(system.fender_v_reg),
        "x_ref": np.concatenate([np.asarray(system.cog_rest_E, float), np.zeros(3)]),
    }
    return out


#: what a run records (:func:`run_system`): every output per step, or (the catalog's
#: stores) motions and sensor acceleration per step with tension and reaction maxima
RECORDS = ("history", "maxima")


def output_block(rows: int, n_lines: int, n_fenders: int, sensor_rows: int, *, fill_nan: bool = False,
                 v_rows: int | None = None, load_rows: int | None = None):
    """The output arrays of one run: ``(x, v)`` (rows, 6), tensions (rows, n_lines),
    reactions (rows, n_fenders) and the sensor acceleration (sensor_rows, 3), all
    C-contiguous float64 views of **one** block; uninitialised (the integrator writes
    every row up to its last recorded step), or NaN with ``fill_nan``.  The integrator
    computes the sensor acceleration at each recorded step, so no CoG acceleration
    history is kept.  ``v_rows`` (default ``rows``; 0: no velocity history) and
    ``load_rows`` (default ``rows``; 1: the tension and reaction maxima of
    ``record="maxima"``, then NaN-initialised whatever ``fill_nan``) size the velocity
    and load arrays.

    Why one block: a 3-h run's returned outputs are ≈ 13 MB of fresh memory whenever the
    previous runs' Datasets are still alive (``simulate_batch`` returns them all; a caller
    that keeps the last result), and separate arrays of 1.3–4.0 MB each are below numpy's
    4 MiB threshold for ``madvise(MADV_HUGEPAGE)``, so the kernel maps them 4-KiB page by
    page (≈ 1,500–2,800 minor faults per run, measured).  One block above the threshold is
    eligible for transparent huge pages where the system allows them
    (``/sys/kernel/mm/transparent_hugepage/enabled``: ``always`` or ``madvise``).  The
    views keep the block alive as long as any of them is referenced.
    """
    v_rows = rows if v_rows is None else int(v_rows)
    load_rows = rows if load_rows is None else int(load_rows)
    widths = ((rows, 6), (v_rows, 6), (load_rows, n_lines), (load_rows, n_fenders), (sensor_rows, 3))
    total = sum(r * w for r, w in widths)
    block = np.full(total, np.nan) if fill_nan else np.empty(total)
    out, o = [], 0
    for r, w in widths:
        out.append(block[o:o + r * w].reshape(r, w))
        o += r * w
    if load_rows != rows:
        out[2].fill(np.nan)
        out[3].fill(np.nan)
    return tuple(out)


#: ``out_a`` / ``out_acc`` of a run that records no CoG / sensor acceleration (the kernel skips them)
_NO_ROWS_6 = np.zeros((0, 6))
_NO_ROWS_3 = np.zeros((0, 3))


def sensor_acceleration(x, v, a, sensor_B, out=None) -> np.ndarray:
    """Kinematic acceleration of the body point ``sensor_B`` (m, from the CoG) in body axes.

    ``a_P = a_G + α × r + ω × (ω × r)``, ``r = R s_B``, ``ω = T η̇``,
    ``α = T η̈ + Ṫ η̇``; returned as ``Rᵀ a_P`` (m/s², time × 3), into ``out`` (C-contiguous
    (time, 3) float64) when given (:func:`mooredsim.solver.kernel.sensor_acceleration_body`
    on validated arrays; a run computes the same numbers inside its integrator).
    """
    x = np.ascontiguousarray(x, dtype=float)
    v = np.ascontiguousarray(v, dtype=float)
    a = np.ascontiguousarray(a, dtype=float)
    if out is None:
        out = np.empty((x.shape[0], 3))
    elif out.shape != (x.shape[0], 3) or out.dtype != np.float64 or not out.flags.c_contiguous:
        raise ValueError(f"sensor_acceleration: out must be C-contiguous float64 of shape {(x.shape[0], 3)}, "
                         f"got {out.dtype} {out.shape}")
    sensor_acceleration_body(x, v, a, np.ascontiguousarray(sensor_B, dtype=float).reshape(3), out)
    return out


def integrate(mod, model: Model, F_exc, sa, x0, v0, eff_p, eff_off, max_trans, max_rot,
              out_x, out_v, out_a, out_T, out_R, broken_time, *, out_acc=None, sensor_B=(0.0, 0.0, 0.0),
              k_sensor: int = 0, integrator: str | None = None, rad_mode: int | None = None, fenders=slice(None)):
    """Call the generated integrator of ``mod`` for ``model.integrator`` (or
    ``integrator``): ``F_exc`` ramped excitation on the dt/2 grid, ``sa`` from
    :func:`system_arrays`, outputs filled in place: ``out_a`` the CoG acceleration (pass
    ``None`` or a (0, 6) array to skip it), ``out_acc`` (rows, 3) the acceleration of the
    body point ``sensor_B`` (m from the CoG, body axes) from recorded step ``k_sensor``
    on (``None``: none).  ``rad_mode`` overrides the radiation mode (2: no memory) and
    ``fenders`` selects fenders (benchmark parts).  Returns ``(status, last recorded step)``."""
    rad = model.radiation
    mode = rad.mode if rad_mode is None else int(rad_mode)
    fa = [np.ascontiguousarray(sa[k][fenders]) for k in ("f_pos", "f_defl", "f_reac", "f_h", "f_mu")]
    out_a = _NO_ROWS_6 if out_a is None else out_a
    out_acc = _NO_ROWS_3 if out_acc is None else out_acc
    common_sys = (sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"], sa["l_tension"], sa["mbl"], sa["broken"],
                  fa[0], sa["half_beam"], fa[1], fa[2], fa[3], fa[4], sa["v_reg"], eff_p, eff_off,
                  float(max_trans), float(max_rot), out_x, out_v, out_a, out_T, out_R, broken_time,
                  out_acc, np.ascontiguousarray(sensor_B, dtype=float).reshape(3), int(k_sensor))
    n = out_x.shape[0] - 1
    which = model.integrator if integrator is None else integrator
    nz = (rad.nz_verlet if which == "verlet" else rad.nz_kernel) if mode == 0 else 0
    if which == "verlet":
        return mod.integrate_verlet(
            n, model.dt, F_exc, model.Minv, model.Chs, sa["x_ref"], x0, v0, mode, rad.G, rad.gs,
            rad.vm_cf, rad.vm_rad, rad.vm_seg, rad.vm_H, rad.dn_Phi, rad.dn_Gp, rad.dn_C, rad.dn_order, rad.dn_rad,
            rad.dn_infl, rad.vm_dn_off, nz, *common_sys)
    if which == "rk4":
        return mod.integrate(
            n, model.dt, F_exc, model.Minv, model.Chs, sa["x_ref"], x0, v0, mode, rad.G, rad.gs,
            rad.md_f, rad.md_io, rad.mr_f, rad.mr_io, rad.md_D, rad.dn_A, rad.dn_B, rad.dn_C, rad.dn_D,
            rad.dn_order, rad.dn_rad, rad.dn_infl, rad.dn_off, nz, *common_sys)
    raise ValueError(f"simulation.integrator: expected one of {INTEGRATORS}, got {which!r}")


#: (name, dims, attrs) of the data variables of a run's output Dataset, in order
_OUTPUT_VARS = (
    ("motion", ("time", "dof"), {"units": "m, m, m, rad, rad, rad",
                                 "long_name": "CoG position in E and Tait-Bryan angles"}),
    ("velocity", ("time", "dof"), {"units": "m/s, m/s, m/s, rad/s, rad/s, rad/s"}),
    ("acceleration_sensor", ("time", "axis"), {"units": "m/s2",
                                               "long_name": "sensor acceleration, body axes, gravity removed"}),
    ("line_tension", ("time", "line"), {"units": "N"}),
    ("fender_reaction", ("time", "fender"), {"units": "N"}),
    ("line_broken_time", ("line",), {"units": "s"}),
    ("equilibrium", ("dof",), {"units": "m, m, m, rad, rad, rad"}),
)


#: the same for ``record="maxima"``
_MAXIMA_VARS = (
    _OUTPUT_VARS[0], _OUTPUT_VARS[2],
    ("line_tension_max", ("line",), {"units": "N", "long_name": "maximum line tension over the record"}),
    ("fender_reaction_max", ("fender",), {"units": "N", "long_name": "maximum fender reaction over the record"}),
    _OUTPUT_VARS[5], _OUTPUT_VARS[6],
)


@functools.lru_cache(maxsize=32)
def _output_template(n_time: int, dt: float, line_names: tuple, fender_names: tuple,
                     record: str = "history") -> xr.Dataset:
    """An output Dataset with the coordinates (``time = k dt``, s, k < ``n_time``; dof,
    axis, line, fender) and the variables' dims and attrs, its data read-only NaN
    views (``np.broadcast_to``, no memory) that each run replaces, built once per (time grid, names): the
    coordinate indexes (pandas) are shared, read-only, by every run with that key."""
    t = np.arange(n_time) * dt
    t.flags.writeable = False
    nl, nf = len(line_names), len(fender_names)
    sizes = {"time": n_time, "dof": len(DOFS), "axis": 3, "line": nl, "fender": nf}
    data = {name: (dims, np.broadcast_to(np.nan, tuple(sizes[d] for d in dims)), attrs)
            for name, dims, attrs in (_MAXIMA_VARS if record == "maxima" else _OUTPUT_VARS)}
    return xr.Dataset(data, coords={"time": ("time", t, {"units": "s"}), "dof": list(DOFS), "axis": ["x", "y", "z"],
                                    "line": list(line_names), "fender": list(fender_names)})


def _filled_template(record: str, dt, arrays, line_names, fender_names, attrs) -> xr.Dataset:
    """A shallow copy of the cached template of ``record`` (:func:`_output_template`, its
    rows those of the first array, the motion) holding ``arrays`` in the order of its
    variables (``_OUTPUT_VARS`` or ``_MAXIMA_VARS``), without copy; ``attrs`` as its attrs."""
    variables = _MAXIMA_VARS if record == "maxima" else _OUTPUT_VARS
    if len(arrays) != len(variables):
        raise ValueError(f"{len(arrays)} arrays for the {len(variables)} variables of a {record!r} run")
    tmpl = _output_template(int(arrays[0].shape[0]), float(dt), tuple(line_names), tuple(fender_names), record)
    ds = tmpl.copy(deep=False)
    vs = ds.variables
    for (name, _, _), arr in zip(variables, arrays):
        vs[name].data = arr
    ds.attrs = attrs
    return ds


def output_dataset(dt, motion, velocity, acceleration_sensor, line_tension, fender_reaction, line_broken_time,
                   equilibrium, line_names, fender_names, attrs) -> xr.Dataset:
    """The output Dataset of a run (module docstring), the arrays taken without copy.

    ``time = k dt`` (s) for the rows of ``motion``; the coordinates and the variables'
    attrs come from a template cached per (rows, ``dt``, line and fender names)
    (:func:`_output_template`), so a run builds no pandas index; the content equals that
    of ``xr.Dataset({...}, coords={...}, attrs=attrs)`` (``xr.testing.assert_identical``,
    tests/test_solver_support.py).  ``attrs`` is used as the Dataset's attrs dict; each
    variable gets its own copy of its attrs.
    """
    return _filled_template("history", dt, (motion, velocity, acceleration_sensor, line_tension, fender_reaction,
                                            line_broken_time, equilibrium), line_names, fender_names, attrs)


def maxima_dataset(dt, motion, acceleration_sensor, line_tension_max, fender_reaction_max, line_broken_time,
                   equilibrium, line_names, fender_names, attrs) -> xr.Dataset:
    """The output Dataset of a ``record="maxima"`` run (module docstring), as
    :func:`output_dataset`."""
    return _filled_template("maxima", dt, (motion, acceleration_sensor, line_tension_max, fender_reaction_max,
                                           line_broken_time, equilibrium), line_names, fender_names, attrs)


def run_system(forcing: Forcing, system, *, sensor_B=(0.0, 0.0, 0.0), initial_offset=None,
               max_offset_m: float = 50.0, max_angle_rad: float = 0.5, apply_system_effects: bool = True,
               record: str = "history", arrays: dict | None = None) -> xr.Dataset:
    """Integrate one mooring system under ``forcing``; never raises for a failed run.

    ``sensor_B`` (3,) sensor point in the body frame from the CoG, m.  ``initial_offset``
    (6,) is added to the equilibrium at t = 0 (free-decay tests; default none).
    ``record``: ``"history"`` (default) or ``"maxima"`` (module docstring; the motions,
    sensor acceleration, breakage times and maxima are the numbers of the history run).
    A run that diverges (``max_offset_m`` from the equilibrium, ``max_angle_rad``),
    goes non-finite, loses all its lines or has no static equilibrium is returned with
    ``failed=True`` and its ``failure_reason``; the samples after the failure are NaN.
    ``arrays`` (optional): :func:`system_arrays` of ``system``, computed by the caller
    once for the runs of one system (a catalog job runs each with three seeds); ignored
    when a system effect of ``forcing`` changes the system.  The run gets its own
    breakage flags (the only array the kernel writes).
    """
    if record not in RECORDS:
        raise ValueError(f"run_system: record must be one of {RECORDS}, got {record!r}")
    maxima = record == "maxima"
    if apply_system_effects and forcing.system_effects:
        for eff, params in forcing.system_effects:
            system = eff.apply(system, forcing.ctx, params)
        arrays = None
    mod = codegen.integrator_module([e for e, _ in forcing.state_effects])
    m = forcing.model
    rad = m.radiation
    if arrays is None:
        sa = system_arrays(system)
    else:
        sa = dict(arrays)
        sa["broken"] = np.zeros(sa["n_lines"], np.bool_)
    nl, nf = sa["n_lines"], sa["n_fenders"]
    n = forcing.n_steps
    dt = forcing.dt
    failed, reason = False, ""
    f_mean, F_ramped = forcing._shared()
    try:
        x_eq, _, _ = solve_equilibrium(mod, sa, m.Chs, sa["x_ref"], f_mean, forcing.eff_p, forcing.eff_off)
    except EquilibriumError as err:
        failed, reason = True, str(err)
        x_eq = np.full(6, np.nan)
    # the integrator writes every row up to the last recorded step; rows after a
    # failure are set to NaN below
    k0 = int(round(forcing.ramp_s / dt))
    # maxima: no velocity history unless the convolution reads it back
    out_x, out_v, out_T, out_R, acc = output_block(
        n + 1, nl, nf, n + 1 - k0, fill_nan=failed,
        v_rows=0 if maxima and rad.mode != 1 else None, load_rows=1 if maxima else None)
    broken_time = np.full(nl, np.nan)
    if not failed:
        x0 = x_eq.copy()
        if initial_offset is not None:
            x0 = x0 + np.asarray(initial_offset, float)
        # the sensor acceleration of the recorded rows k ≥ k0 is computed by the kernel
        status, last = integrate(mod, m, F_ramped, sa, x0, np.zeros(6), forcing.eff_p, forcing.eff_off,
                                 float(max_offset_m), float(max_angle_rad), out_x, out_v, None, out_T, out_R,
                                 broken_time, out_acc=acc, sensor_B=sensor_B, k_sensor=k0)
        if status != 0:
            failed, reason = True, f"{STATUS[int(status)]} at t = {last * dt - forcing.ramp_s:.1f} s"
            for arr in ((out_x, out_v) if maxima else (out_x, out_v, out_T, out_R)):
                arr[last + 1:] = np.nan
            acc[max(0, last + 1 - k0):] = np.nan
    attrs = {"failed": bool(failed), "failure_reason": reason, "dt_s": dt, "ramp_s": forcing.ramp_s,
             "radiation": {0: "state_space", 1: "convolution", 2: "none"}[rad.mode],
             "integrator": m.integrator,
             "state_effects": ",".join(e.name for e, _ in forcing.state_effects),
             "sensor_B_m": np.asarray(sensor_B, float)}
    if maxima:
        return maxima_dataset(dt, out_x[k0:], acc, out_T[0], out_R[0], broken_time - forcing.ramp_s,
                              x_eq, system.line_names, system.fender_names, attrs)
    return output_dataset(dt, out_x[k0:], out_v[k0:], acc, out_T[k0:], out_R[k0:], broken_time - forcing.ramp_s,
                          x_eq, system.line_names, system.fender_names, attrs)


def simulate_batch(forcing: Forcing, systems, **kwargs) -> list[xr.Dataset]:
    """Run several mooring systems with the same forcing; a failed run does not stop the batch."""
    return [run_system(forcing, s, **kwargs) for s in systems]


def sensor_point_B(cfg: dict, cog_ship_frame) -> np.ndarray:
    """Sensor position from the CoG in body axes (m).

    ``ship.sensor_ship_m`` (x from midship, y from the centreline to port, z from the
    baseline) minus the CoG in the same ship frame (``hydro.attrs["cog_ship_frame"]``).
    """
    try:
        s = cfg["ship"]["sensor_ship_m"]
    except KeyError:
        raise KeyError("ship.sensor_ship_m: sensor position in the ship frame is missing") from None
    return np.array([s["x"], s["y"], s["z"]], float) - np.asarray(cog_ship_frame, float)


def run_case(cfg: dict, hydro: xr.Dataset, plan, catalog_row, hour_record: dict, hour_index: int, seed: int,
             *, sea_level_m: float | None = None, forcing: Forcing | None = None) -> xr.Dataset:
    """One (configuration, hour, seed) run: forcing, layout, system effects, integration.

    The CoG in the ship frame comes from the database (``hydro.attrs["cog_ship_frame"]``);
    the sea level from ``sea_level_m`` or the hour record's ``sea_level_m``.  Pass a
    ``forcing`` from :func:`prepare_forcing` to reuse it across configurations.
    """
    from mooredsim.mooring.layout import build_system

    if "cog_ship_frame" not in hydro.attrs:
        raise KeyError("hydro database: attrs['cog_ship_frame'] (CoG in the ship frame) is missing")
    cog_ship = np.asarray(hydro.attrs["cog_ship_frame"], float)
    if forcing is None:
        forcing = prepare_forcing(cfg, hydro, hour_record, hour_index, seed)
    sl = float(hour_record.get("sea_level_m", 0.0) if sea_level_m is None else sea_level_m)
    system = build_system(cfg, plan, catalog_row, sl, cog_ship)
    ds = run_system(forcing, system, sensor_B=sensor_point_B(cfg, cog_ship))
    ds.attrs.update({"seed": int(seed), "hour_index": int(hour_index), "sea_level_m": sl, "plan": str(plan)})
    return ds


def replace_system(system, **changes):
    """A copy of a :class:`MooringSystem` with some fields replaced (arrays copied)."""
    return dataclasses.replace(system, **changes)
