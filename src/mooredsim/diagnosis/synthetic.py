"""Hidden-effect test campaigns: a synthetic truth with one effect the model lacks.

A *scenario* is the model's effects plus one hidden effect (or none), with a functional
form or parameters that differ from the candidate's own: stick–slip friction lumped at
one contact point (stiction ratio 2, Stribeck speed 5 mm/s, v_reg 1 mm/s) where the
candidate ``fender_stick_slip`` spreads it over the five fenders (ratio 1.5, 1 cm/s,
2 mm/s by default), free long waves where the candidate is bound
long waves, an NPD (DNV-RP-C205) gust spectrum where the candidate uses Davenport's, Ikeda-type
quadratic plus linear roll damping where the candidate varies the linear part, a
softer line stiffness where the candidate's dose is stiffer, slow drift 8–16× Newman's
(the detection limit at the study's sea states is ~10×), gravity leakage plus sensor noise.  ``expected`` names the candidate of
:data:`mooredsim.diagnosis.signatures.LIBRARY` that a good diagnosis should name
(``None``: "nothing detectable").

Truth-only effects registered here (never part of the candidate library):

``stick_slip_friction`` (StateEffect)
    Stribeck friction with stiction on the fender faces, lumped at one contact point on
    the starboard side (``y_B = −B/2``; ``contact_x_m``, ``contact_z_m`` from the CoG —
    by default the reaction-weighted mean position of the five fenders, aft of midship
    where the SPC fender F05 carries most of the reaction):
    ``F = −N [μ_d + (μ_s − μ_d) exp(−(v/v_s)²)] tanh(v/v_reg)`` per tangential
    component (x and z), with a small regularisation ``v_reg`` (1 mm/s) so that the ship sticks
    (Olsson, Åström, Canudas de Wit, Gäfvert & Lischinsky 1998, "Friction models and
    friction compensation", Eur. J. Control 4(3), Eq. 7; van der Molen et al. 2016 for
    fender friction limiting surge).  ``N`` is the total normal fender reaction (N).

The truth is read only here (campaign synthesis); the diagnosis reads the campaign
folder written by :func:`write_synthetic_campaign` and never this module's scenarios.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numba
import numpy as np
import pandas as pd

from mooredsim import versions
from mooredsim.effects.base import StateEffect
from mooredsim.effects.registry import register

STICK_SLIP_DEFAULTS = {"normal_force_N": 3.0e5, "mu_static": 0.6, "mu_dynamic": 0.3,
                       "stribeck_velocity_ms": 0.005, "v_reg_ms": 0.001, "contact_x_m": -50.0,
                       "contact_z_m": -2.0}


def _stick_pack(ctx, params):
    p = {**STICK_SLIP_DEFAULTS, **(params or {})}
    half_beam = 0.5 * float(ctx.config["ship"]["beam_m"])
    return np.array([p["normal_force_N"], p["mu_static"], p["mu_dynamic"], p["stribeck_velocity_ms"],
                     p["v_reg_ms"], half_beam, p["contact_z_m"], p["contact_x_m"]], float)


@numba.njit(cache=True)
def stick_slip_force(t, pos, vel, p, out):
    """Stribeck friction at one fender contact point; p = (N, μs, μd, vs, vreg, b, c, a).

    The contact point is r = (a, −b, c) from the CoG (starboard side); its tangential
    velocities are ``v_x + c θ̇ + b ψ̇`` and ``v_z − b φ̇ − a θ̇`` (ω × r, small angles),
    and the friction force F = (F_x, 0, F_z) there adds the moments
    r × F = (−b F_z, c F_x − a F_z, b F_x).
    """
    b = p[5]
    c = p[6]
    a = p[7]
    vx = vel[0] + c * vel[4] + b * vel[5]
    vz = vel[2] - b * vel[3] - a * vel[4]
    mux = p[2] + (p[1] - p[2]) * np.exp(-(vx / p[3]) ** 2)
    muz = p[2] + (p[1] - p[2]) * np.exp(-(vz / p[3]) ** 2)
    fx = -p[0] * mux * np.tanh(vx / p[4])
    fz = -p[0] * muz * np.tanh(vz / p[4])
    out[0] += fx
    out[2] += fz
    out[3] += -b * fz
    out[4] += c * fx - a * fz
    out[5] += b * fx


STICK_SLIP = register(StateEffect(
    name="stick_slip_friction", version=f"diagnosis{versions.DIAGNOSIS}-1",
    description="truth-only Stribeck friction with stiction on the fender faces (surge, heave)",
    schema={"type": "object", "properties": {
        "normal_force_N": {"type": "number", "minimum": 0},
        "mu_static": {"type": "number", "minimum": 0, "maximum": 2},
        "mu_dynamic": {"type": "number", "minimum": 0, "maximum": 2},
        "stribeck_velocity_ms": {"type": "number", "exclusiveMinimum": 0},
        "v_reg_ms": {"type": "number", "exclusiveMinimum": 0},
        "contact_x_m": {"type": "number"},
        "contact_z_m": {"type": "number"}}, "additionalProperties": False},
    defaults=dict(STICK_SLIP_DEFAULTS), force_func=stick_slip_force, pack=_stick_pack), replace=True)


@dataclass(frozen=True)
class Scenario:
    """A synthetic truth: ``effects`` added to the model's, a sensor change, and the
    candidate the diagnosis should name (``expected``; None = nothing detectable)."""

    name: str
    expected: str | None
    effects: dict = field(default_factory=dict)
    sensor: dict = field(default_factory=dict)

    def truth(self, model_effects: dict, model_sensor: dict) -> tuple[dict, dict]:
        eff = copy.deepcopy(dict(model_effects))
        eff.update(copy.deepcopy(self.effects))
        sen = copy.deepcopy(dict(model_sensor))
        sen.update(self.sensor)
        return eff, sen


def scenarios(scale: float = 1.0) -> list[Scenario]:
    """The hidden-effect scenarios (``scale`` multiplies the strengths of the first set;
    the full sweep uses several)."""
    s = float(scale)
    return [
        Scenario("none", None),
        # Newman drift at the study's in-port sea states is ~0.3 % of the first-order
        # low-frequency surge variance; the measured detection limit with 20-min
        # records is ~10× (docs/diagnosis.md), so the sweep's truths are 8× and 16×
        Scenario("slow_drift_strong", "slow_drift", {"slow_drift": {"strength": 16.0 * s}}),
        Scenario("free_long_waves", "infragravity",
                 {"free_long_waves": {"hm0_m": 0.08 * s, "tp_s": 80.0, "spread_deg": 20.0}}),
        Scenario("wind_npd_gusts", "wind_gusts",
                 {"wind": {"strength": 3.0 * s, "gusts": True, "spectrum": "npd"}}),
        # named by the library's stick–slip candidate fender_stick_slip (a
        # Stribeck law at each fender, shared by rated reaction, other defaults), not by
        # the smoothed-Coulomb fender_friction, whose form cannot stick
        Scenario("stick_slip", "fender_stick_slip",
                 {"stick_slip_friction": {"normal_force_N": 3.0e5 * s}}),
        Scenario("ikeda_roll_damping", "roll_damping",
                 {"quadratic_roll_damping": {"linear_fraction_critical": 0.15 * s, "b2_nondim": 0.05}}),
        Scenario("soft_lines", "mooring_stiffness", {"mooring_stiffness_error": {"factor": max(0.25, 1.0 - 0.6 * s)}}),
        Scenario("gravity_leakage_noisy", "gravity_leakage", {},
                 {"gravity_leakage": True, "noise_density": {"acc_x": 2e-4, "acc_y": 2e-4, "acc_z": 2e-4}}),
    ]


def write_synthetic_campaign(folder, setup, scenario: Scenario, seed: int, *, fmt: str = "netcdf") -> dict:
    """Run the truth of ``scenario`` for every hour of ``setup`` with ``seed`` (a seed not
    among the model's), pass it through the truth's sensor chain and write a campaign
    folder (:func:`mooredsim.campaign.write.write_campaign`).  Returns the manifest."""
    from mooredsim.campaign.write import write_campaign
    from mooredsim.conventions import HOUR_COLUMNS

    from .signatures import measured_record, run_hour

    if int(seed) in {int(s) for s in setup.seeds}:
        raise ValueError(f"synthetic campaign seed {seed} is one of the model's seeds {setup.seeds}")
    eff, sen = scenario.truth(setup.effects, setup.sensor_cfg)
    records, rows = {}, []
    for hour in setup.hours:
        run = run_hour(setup, hour, seed, eff)
        records[str(hour["hour_id"])] = measured_record(run, sen, seed, int(hour["hour_index"]))
        rows.append(_hour_row(hour))
    forcing = pd.DataFrame(rows)
    for c in HOUR_COLUMNS:
        if c not in forcing:
            forcing[c] = np.nan
    cfg = setup.cfg
    s = cfg["ship"]["sensor_ship_m"]
    manifest = {
        "format_version": 1,
        "ship": {"name": str(cfg["ship"]["name"])},
        "berth": {"name": "Berth 3, Las Palmas (synthetic)"},
        "sensor": {"position_ship_m": {"x": float(s["x"]), "y": float(s["y"]), "z": float(s["z"])}},
        "time_zone": "UTC",
        "provenance": "synthetic campaign written by mooredsim.diagnosis.synthetic (model runs through the IMU sensor model)",
    }
    return write_campaign(folder, manifest, forcing, records, fmt=fmt)


def _hour_row(hour: dict) -> dict:
    row = {k: hour.get(k) for k in ("hour_id", "event", "hour_index", "start_time", "plan",
                                     "wind_speed_ms", "wind_dir_deg", "sea_level_m")}
    for p, part in enumerate(hour.get("partitions", []), start=1):
        for k, u in (("hm0", "_m"), ("tp", "_s"), ("dm", "_deg"), ("spread", "_deg"), ("gamma", ""), ("shape", "")):
            row[f"{k}_{p}{u}"] = part[f"{k}{u}"] if f"{k}{u}" in part else part.get(k)
    return row
