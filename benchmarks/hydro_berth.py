"""Cost of the panel-model sweep per berth model (the "Berth models" table of docs/hydro.md).

    OMP_NUM_THREADS=2 python benchmarks/hydro_berth.py config/config.yaml [omega ...]
    MODES=caissons OMP_NUM_THREADS=2 python benchmarks/hydro_berth.py config/config.yaml 0.8

Solves the default mesh at a few frequencies (default 0.8 rad/s without the lid and
1.5 rad/s with it, all 24 directions) in each berth model — open water, image wall,
caissons (with the configured damping lid) — and prints wall and CPU seconds per frequency
and the extrapolation to the configured sweep (its frequencies below / above the lid
threshold counted separately), plus the machine (CPU model, cores, load average).
"""

import os
import sys
import time

import numpy as np

from mooredsim.config import load_config
from mooredsim.hydro.berth import build_berth_model, solve_berth_sweep
from mooredsim.hydro.database import sweep_options
from mooredsim.hydro.hull import build_ship_body
from mooredsim.hydro.quay import image_body
from mooredsim.hydro.sweep import solve_sweep

cfg = load_config(sys.argv[1])
omegas = [float(a) for a in sys.argv[2:]] or [0.8, 1.5]
h, c, ship = cfg["hydro"], cfg["constants"], cfg["ship"]
depth = float(cfg["berth"]["depth_lwl_m"]) + float(h["sea_level_m"])
beta = np.deg2rad(np.arange(0.0, 360.0 - 1e-9, float(h["wave_direction_step_deg"])))
grid = np.linspace(h["omega_min_rad_s"], h["omega_max_rad_s"], h["n_omega"])
sb = build_ship_body(ship, h, c)
omega_lid, _ = sweep_options(h, sb, c["g_m_s2"])
model = build_berth_model(cfg, sb, depth)
cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
print(f"CPU {cpu}, {os.cpu_count()} cores, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}, "
      f"load average {os.getloadavg()}")
print(f"hull {sb.n_panels} + lid {sb.n_lid_panels}; caissons {model.n_caisson_panels} + lids "
      f"{model.n_caisson_lid_panels}; damping lid {model.n_patch_panels} (epsilon {model.epsilon}); "
      f"lid from {omega_lid:.3f} rad/s; sweep {int((grid < omega_lid).sum())} + {int((grid >= omega_lid).sum())} "
      f"frequencies")
kw = dict(water_depth=depth, rho=c["rho_kg_m3"], g=c["g_m_s2"])
wall = float(h["quay_wall"]["gap_m"])
runs = {
    "open_water": lambda w: solve_sweep(sb.body if w >= omega_lid else sb.body_no_lid, [w], beta, kochin=True, **kw),
    "image_wall": lambda w: solve_sweep(image_body(sb.body if w >= omega_lid else sb.body_no_lid,
                                                   ship["beam_m"] / 2 + wall, with_lid=w >= omega_lid),
                                        [w], beta, kochin=False, **kw),
    "caissons": lambda w: solve_berth_sweep(model, [w], beta, omega_lid=omega_lid, **kw),
}
for name in os.environ.get("MODES", ",".join(runs)).split(","):
    run = runs[name]
    per = {}
    for w in omegas:
        t0, c0 = time.perf_counter(), time.process_time()
        run(w)
        per[w] = (time.perf_counter() - t0, time.process_time() - c0)
    low = [v for w, v in per.items() if w < omega_lid] or list(per.values())
    high = [v for w, v in per.items() if w >= omega_lid] or list(per.values())
    est = [int((grid < omega_lid).sum()) * np.mean([v[i] for v in low]) +
           int((grid >= omega_lid).sum()) * np.mean([v[i] for v in high]) for i in (0, 1)]
    print(f"{name:11s} " + "  ".join(f"omega {w:.2f}: {v[0]:.1f} s wall, {v[1]:.1f} s CPU" for w, v in per.items())
          + f"  -> sweep of {len(grid)}: {est[0] / 60:.1f} min wall, {est[1] / 60:.1f} min CPU", flush=True)
