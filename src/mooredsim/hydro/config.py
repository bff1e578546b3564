"""Configuration helpers of the hydro stage."""

from __future__ import annotations

import copy

#: mesh and frequency grid of the cheap database used by tests (< 30 s on 2 cores)
#: (uniform spacing and the lid at every frequency: the graded 24-station mesh has 1.5× longer
#: panels amidships, a lower mesh limit (1.09 against 1.27 rad/s) and noisier fits; the
#: default mesh's settings are checked by their own tests)
COARSE = {"mesh": {"panels_length": 24, "panels_girth": 5, "spacing": "uniform", "lid_panels_length": None,
                   "lid_panels_width": None},
          "n_omega": 40, "wave_direction_step_deg": 30.0, "lid_omega_fraction": 0.0}


def coarse_config(cfg: dict) -> dict:
    """A deep copy of ``cfg`` whose ``hydro`` section asks for a coarse mesh and 40 frequencies.

    The physics (hull, mass properties, depth, retardation, state space) are unchanged;
    only ``hydro.mesh`` (panels, spacing, lid panels), ``hydro.n_omega``,
    ``hydro.wave_direction_step_deg`` and ``hydro.lid_omega_fraction`` are overridden.
    """
    out = copy.deepcopy(cfg)
    h = out["hydro"]
    h["mesh"] = {**h["mesh"], **COARSE["mesh"]}
    for key in ("n_omega", "wave_direction_step_deg", "lid_omega_fraction"):
        h[key] = COARSE[key]
    return out
