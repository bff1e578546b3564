"""State and system effects, and the user-effect mechanism (codegen)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

from mooredsim.effects import registry
from mooredsim.effects.base import EffectContext
from mooredsim.effects.current import current_force, current_velocity_E
from mooredsim.effects.current import pack as current_pack
from mooredsim.effects.roll_damping import coefficients, roll_damping_force
from mooredsim.solver import codegen
from mooredsim.solver.radiation import closed_form_database
from mooredsim.solver.run import make_forcing, prepare_forcing, prepare_model, run_system, system_arrays
from test_solver_support import ship_system

DOCS = Path(__file__).resolve().parents[1] / "docs" / "adding-an-effect.md"
CFG = {"ship": {"lpp_m": 159.0, "draught_m": 6.4, "beam_m": 26.4}, "constants": {"rho_kg_m3": 1025.0},
       "berth": {"orientation_deg": 0.0}}


@pytest.fixture(scope="module")
def db():
    return closed_form_database(coupling=0.0)


def _ctx(db, hour=None, cfg=CFG):
    return EffectContext(hydro=db, hour=hour or {}, config=cfg, time=np.zeros(1), seed=1, hour_index=0)


def test_roll_damping_moment_formula(db):
    """M_roll = −(B₁ φ̇ + B₂|φ̇|φ̇), B₁ = 2ζ√((I+A∞)C) + b1, B₂ = b2 + b̂₂ ρ∇B² (1e-12)."""
    p = {"linear_fraction_critical": 0.05, "b1_N_m_s": 1.0e6, "b2_N_m_s2": 2.0e8, "b2_nondim": 0.01}
    b1, b2 = coefficients(db, CFG, p)
    I44 = db.inertia_matrix.values[3, 3] + db.added_mass_inf.values[3, 3]
    C44 = db.hydrostatic_stiffness.values[3, 3]
    assert b1 == pytest.approx(2 * 0.05 * np.sqrt(I44 * C44) + 1.0e6, rel=1e-12)
    assert b2 == pytest.approx(2.0e8 + 0.01 * db.inertia_matrix.values[0, 0] * 26.4 ** 2, rel=1e-12)
    out = np.zeros(6)
    roll_damping_force(0.0, np.zeros(6), np.array([0, 0, 0, -0.02, 0, 0]), np.array([b1, b2]), out)
    assert out[3] == pytest.approx(-(b1 * -0.02 + b2 * 0.02 * -0.02), rel=1e-12)
    assert np.all(out[[0, 1, 2, 4, 5]] == 0)


def test_roll_damping_adds_the_expected_decrement(db):
    """Roll free decay with ζ₁ = 5 %: the log decrement grows by 2π·0.05/√(1−ζ²) over
    the radiation-only decay, within 10 %."""
    from test_solver import _measure_decay

    eff = registry.get("quadratic_roll_damping")
    model = prepare_model(db, 0.2, "state_space")
    n = 1000
    dec = []
    for effects in ([], [(eff, eff.resolve({"linear_fraction_critical": 0.05}))]):
        fo = make_forcing(model, np.zeros((2 * n + 1, 6)), ramp_s=0.0, duration_s=200.0,
                          state_effects=effects, ctx=_ctx(db))
        ds = run_system(fo, ship_system(n_lines=0, n_fenders=0), initial_offset=[0, 0, 0, 0.05, 0, 0])
        dec.append(_measure_decay(ds.time.values, ds.motion.values[:, 3] - ds.equilibrium.values[3])[1])
    expected = 2 * np.pi * 0.05 / np.sqrt(1 - 0.05 ** 2)
    assert abs((dec[1] - dec[0]) / expected - 1) < 0.10, dec


def test_current_drag_direction_and_magnitude():
    """1 m/s going north (x_E): F_x = ½ρLT C_X0 (1e-12), no sway/yaw; going east
    (−y_E): F_y = −½ρLT C_Y0; a ship moving with the current feels nothing; flow from
    ahead-starboard gives the destabilising (positive) Munk moment."""
    ctx = EffectContext(hydro=None, hour={"current_speed_ms": 1.0, "current_dir_deg": 0.0}, config=CFG,
                        time=np.zeros(1), seed=0, hour_index=0)
    q = 0.5 * 1025.0 * 159.0 * 6.4
    p = current_pack(ctx, {"cx0": 0.05, "cy0": 0.9, "cn0": 0.05})
    out = np.zeros(6)
    current_force(0.0, np.zeros(6), np.zeros(6), p, out)
    assert out[0] == pytest.approx(q * 0.05, rel=1e-12) and abs(out[1]) < 1e-9 * q and abs(out[5]) < 1e-6 * q
    ctx.hour["current_dir_deg"] = 90.0
    p = current_pack(ctx, {"cx0": 0.05, "cy0": 0.9, "cn0": 0.05})
    out[:] = 0
    current_force(0.0, np.zeros(6), np.zeros(6), p, out)
    assert out[1] == pytest.approx(-q * 0.9, rel=1e-12)
    out[:] = 0
    current_force(0.0, np.zeros(6), np.array([p[0], p[1], 0, 0, 0, 0]), p, out)
    assert np.all(out == 0)
    # relative flow going aft and to port (coming from ahead-starboard)
    out[:] = 0
    current_force(0.0, np.zeros(6), np.array([1.0, -0.3, 0, 0, 0, 0]), np.array([0, 0, q, 159.0, 0.05, 0.9, 0.05]), out)
    assert out[5] > 0
    assert np.allclose(current_velocity_E(2.0, 270.0), [0.0, 2.0], atol=1e-12)  # going west = +y_E


def test_system_effects_change_the_system_as_documented():
    """fender_friction sets μ; mooring_stiffness_error scales the curves; pretension_error
    scales the pretensions (rest tensions follow, 1e-9); sea_level_offset raises the ship."""
    s = ship_system(mu=0.1)
    fr = registry.get("fender_friction")
    s1 = fr.apply(s, None, fr.resolve({"mu": 0.4, "per_fender": {"F02": 0.25}}))
    assert s1.fender_mu.tolist() == [0.4, 0.25, 0.4, 0.4, 0.4] and s.fender_mu[0] == 0.1
    hy = registry.get("fender_hysteresis")
    s1h = hy.apply(s, None, hy.resolve({"fraction": 0.15, "per_fender": {"F04": 0.05}}))
    assert s1h.fender_hysteresis.tolist() == [0.15, 0.15, 0.15, 0.05, 0.15]
    assert s1h.fender_mu.tolist() == s.fender_mu.tolist()
    with pytest.raises(ValueError, match=r"fender_hysteresis.per_fender: unknown fenders \['F9'\]"):
        hy.apply(s, None, hy.resolve({"per_fender": {"F9": 0.1}}))
    st = registry.get("mooring_stiffness_error")
    s2 = st.apply(s, None, {"factor": 1.3})
    assert np.allclose(s2.line_tension, 1.3 * s.line_tension) and np.array_equal(s2.line_mbl, s.line_mbl)
    pe = registry.get("pretension_error")
    s3 = pe.apply(s, None, {"factor": 1.5})
    from test_mooring_forces import _lines

    sa = system_arrays(s3)
    assert np.allclose(_lines(sa, sa["x_ref"])[1], 1.5 * s.line_pretension, rtol=1e-9)
    with pytest.raises(ValueError, match="pretension_error.*MBL"):
        pe.apply(s, None, {"factor": 100.0})
    sl = registry.get("sea_level_offset")
    s4 = sl.apply(s, None, {"offset_m": 0.7})
    assert s4.cog_rest_E[2] == pytest.approx(s.cog_rest_E[2] + 0.7)
    assert np.array_equal(s4.line_bollard_E, s.line_bollard_E) and np.array_equal(s4.fender_pos_E, s.fender_pos_E)
    assert s4.meta["system_effects"][-1]["effect"] == "sea_level_offset"


def test_effect_parameters_are_validated_with_the_key_named():
    """A bad parameter raises EffectError naming simulation.effects.<effect>.<key>."""
    with pytest.raises(registry.EffectError, match=r"simulation\.effects\.quadratic_roll_damping\.linear_fraction_critical"):
        registry.resolve({"quadratic_roll_damping": {"linear_fraction_critical": -1}})
    with pytest.raises(registry.EffectError, match=r"simulation\.effects\.pretension_error"):
        registry.resolve({"pretension_error": {"factor": "high"}})


def test_non_numba_force_function_is_refused():
    """A state effect whose force_func is a plain Python function is refused by name."""
    from mooredsim.effects.base import StateEffect

    bad = StateEffect(name="plain", version="1", description="", schema={}, force_func=lambda *a: None,
                      pack=lambda c, p: np.zeros(0))
    with pytest.raises(TypeError, match="'plain'.*numba"):
        codegen.integrator_module([bad])


def test_docs_user_effect_example_runs(db, tmp_path, monkeypatch):
    """The worked example of docs/adding-an-effect.md, registered through
    simulation.user_effect_modules: the kernel sum includes it (yaw moment −bψ̇ exactly),
    the cached kernel file exists, and a moored run with it damps yaw faster."""
    code = re.findall(r"```python\n(.*?)```", DOCS.read_text(), re.S)[0]
    (tmp_path / "my_effects_doc.py").write_text(code)
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = {"simulation": {"dt_s": 0.2, "ramp_s": 0.0, "duration_s": 120.0, "radiation": "state_space",
                          "user_effect_modules": ["my_effects_doc"],
                          "effects": {"linear_yaw_damping": {"b_N_m_s": 2.0e9}}}, **CFG}
    try:
        fo = prepare_forcing(cfg, db, {}, 0, 11)
        assert [e.name for e, _ in fo.state_effects] == ["linear_yaw_damping"]
        mod = codegen.integrator_module([e for e, _ in fo.state_effects])
        assert mod.EFFECTS == ("linear_yaw_damping",)
        assert Path(mod.__file__).parent == codegen._cache_dir()
        out = np.zeros(6)
        mod.effects_force(0.0, np.zeros(6), np.array([0, 0, 0, 0, 0, 0.01]), fo.eff_p, fo.eff_off, out)
        assert out[5] == pytest.approx(-2.0e9 * 0.01, rel=1e-14)
        s = ship_system(fender_gap=2.0, pretension=6.0e4)
        push = np.tile([0.0, 5.0e5, 0, 0, 0, 0], (fo.force.shape[0], 1))
        base = make_forcing(fo.model, push, ramp_s=0.0, duration_s=120.0)
        damped = make_forcing(fo.model, push, ramp_s=0.0, duration_s=120.0, state_effects=fo.state_effects, ctx=fo.ctx)
        off = [0, 0, 0, 0, 0, 0.01]
        y0 = run_system(base, s, initial_offset=off)
        y1 = run_system(damped, s, initial_offset=off)
        amp = [np.abs(d.motion.values[-300:, 5] - d.equilibrium.values[5]).max() for d in (y0, y1)]
        assert amp[1] < 0.5 * amp[0], amp
    finally:
        registry._REGISTRY.pop("linear_yaw_damping", None)
        sys.modules.pop("my_effects_doc", None)


def test_integrator_module_is_memoised_per_effect_objects(monkeypatch):
    """The same effect objects give the same module without re-hashing the sources (the
    memo), and an effect object with the same name but another force function — a
    re-registered or reloaded user effect — gives another module (codegen.integrator_module)."""
    import dataclasses
    import inspect

    from mooredsim.effects.current import current_force as other_force

    roll = registry.get("quadratic_roll_damping")
    first = codegen.integrator_module([roll])

    def no_source(*a, **k):
        raise AssertionError("sources re-hashed on a memoised call")

    with monkeypatch.context() as m:
        m.setattr(inspect, "getsource", no_source)
        assert codegen.integrator_module([roll]) is first
    renamed = dataclasses.replace(roll, force_func=other_force)
    second = codegen.integrator_module([renamed])
    assert second is not first
    assert codegen.integrator_module([renamed]) is second
