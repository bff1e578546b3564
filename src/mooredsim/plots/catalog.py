"""Scatter figures of the catalog calibration (paper, Figs. 6, 7 and 8).

Each figure has three panels of the evaluation indexes, as in the paper: (a) joint BHA
against joint CORR, (b) joint CORR against joint nRMSE, (c) joint BHA against joint
nRMSE.  BHA and CORR are dimensionless in [0, 1]; nRMSE is the RMSE of the unit-area
spectra, in 1/Hz (``docs/metrics.md``).

- Fig. 6: every catalog configuration on the first hour of the calibration event (blue)
  and the sub-catalog members (green).
- Fig. 7: the optimum on every berthing hour, one colour per event; the validation
  event is drawn with filled markers.
- Fig. 8: the baseline optimum and the comparison scenarios (unimodal JONSWAP;
  excessively elastic mooring with the JONSWAP) on events B and E; the hours where the
  elastic mooring beats the JONSWAP in BHA and CORR
  (:func:`mooredsim.catalog.scenarios.outstanding_hours`) are red filled, as in the paper.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

from mooredsim.io.atomic import atomic_path  # noqa: E402

PANELS = (("joint_corr", "joint_bha"), ("joint_nrmse", "joint_corr"), ("joint_nrmse", "joint_bha"))
LABELS = {"joint_bha": "joint BHA (-)", "joint_corr": "joint CORR (-)", "joint_nrmse": "joint nRMSE (1/Hz)"}


def _axes(title: str):
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 4.3), constrained_layout=True)
    for ax, (x, y), tag in zip(axes, PANELS, "abc"):
        ax.set_xlabel(LABELS[x])
        ax.set_ylabel(LABELS[y])
        ax.set_title(f"({tag})", loc="left")
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    return fig, axes


def fig6_figure(skill: xr.Dataset, hour: str, members) -> plt.Figure:
    """Fig. 6: all configurations (blue) and the sub-catalog (green) on one hour."""
    h = skill.sel(hour=hour)
    ids = h["config"].values
    sel = np.isin(ids, np.asarray(list(members), dtype=int))
    fig, axes = _axes(f"Catalog scores, hour {hour}: {len(ids)} configurations, "
                      f"{int(sel.sum())} in the sub-catalog")
    for ax, (x, y) in zip(axes, PANELS):
        ax.scatter(h[x].values, h[y].values, s=10, c="tab:blue", alpha=0.6, label="catalog")
        ax.scatter(h[x].values[sel], h[y].values[sel], s=14, c="tab:green", label="sub-catalog")
    axes[0].legend(loc="lower right")
    return fig


def fig7_figure(table: pd.DataFrame, validation_event: str, optimum_id: int) -> plt.Figure:
    """Fig. 7: the optimum on every hour, coloured by event (validation filled)."""
    fig, axes = _axes(f"Optimum configuration {optimum_id}: every berthing hour "
                      f"(validation event {validation_event} filled)")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (ev, g) in enumerate(table.groupby("event")):
        filled = str(ev) == validation_event
        for ax, (x, y) in zip(axes, PANELS):
            ax.scatter(g[x], g[y], s=36, marker="o", label=f"event {ev}",
                       facecolors=colours[k % len(colours)] if filled else "none",
                       edgecolors=colours[k % len(colours)])
    axes[0].legend(loc="lower right")
    return fig


def fig8_figure(scores: xr.Dataset, scenarios: dict, highlight=()) -> plt.Figure:
    """Fig. 8: scenarios (markers) on the hours of each event (colours); the scenario
    markers of the hours in ``highlight`` are drawn red filled (the paper's "2 h of
    event B stand out")."""
    fig, axes = _axes("Comparison scenarios: 0 optimum, 1 unimodal JONSWAP, 2 elastic mooring + JONSWAP")
    highlight = [str(h) for h in highlight]
    markers = {0: "o", 1: "s", 2: "^"}
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    events = list(dict.fromkeys(scores["event"].values.astype(str)))
    for k, ev in enumerate(events):
        hours = [h for h, e in zip(scores["hour"].values, scores["event"].values) if str(e) == ev]
        for s, name in scenarios.items():
            if s not in set(int(c) for c in scores["config"].values):
                continue
            c = scores.sel(config=s, hour=hours)
            for ax, (x, y) in zip(axes, PANELS):
                ax.scatter(c[x].values, c[y].values, s=36, marker=markers.get(s, "o"),
                           facecolors="none", edgecolors=colours[k % len(colours)],
                           label=f"{ev}: {s} {name}")
                red = [h for h in hours if str(h) in highlight]
                if red:
                    r = scores.sel(config=s, hour=red)
                    ax.scatter(r[x].values, r[y].values, s=44, marker=markers.get(s, "o"), facecolors="red",
                               edgecolors="darkred", zorder=3,
                               label=f"{ev}: {s} {name}, hours standing out" if ax is axes[0] else None)
    axes[0].legend(loc="lower right", fontsize=8)
    return fig


def save_figure(fig: plt.Figure, path) -> None:
    """Save a figure as PNG atomically and close it."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def fig6_file(skill_nc, subcatalog_csv, event: str, out_path, *, log_path=None) -> None:
    """Workflow entry of ``select_fig6``: Fig. 6 on the first hour of ``event``."""
    from mooredsim.catalog.skill import load_skill
    from mooredsim.io.logs import setup_logging

    setup_logging(log_path)
    skill = load_skill(skill_nc)
    hours = [h for h, e in zip(skill["hour"].values, skill["event"].values) if str(e) == event]
    if not hours:
        raise ValueError(f"Fig. 6: event {event!r} has no hour in {skill_nc}")
    members = pd.read_csv(subcatalog_csv)["config_id"].astype(int).tolist()
    save_figure(fig6_figure(skill, str(hours[0]), members), out_path)
