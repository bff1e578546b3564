"""Figures of the diagnosis: residual heat map, candidate ranking, skill history.

Matplotlib, Agg backend; axes labelled with units; written through
:func:`mooredsim.io.atomic.atomic_path`.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mooredsim.io.atomic import atomic_path  # noqa: E402


def _save(fig, path):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_residual_map(rmap, path, *, bands=None, vmax: float = 6.0):
    """Heat map of z (channel × band) per hour, noise-floor units, diverging colours.

    Positive (red): the measurement has more energy than the model (model too low).
    """
    hours = [str(h) for h in rmap["hour"].values]
    n = len(hours)
    ncol = min(n, 4)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.4 * nrow), squeeze=False)
    labels = [str(b) for b in rmap["band"].values]
    if bands:
        edges = {b.name: (b.f_lo, b.f_hi) for b in bands}
        labels = [f"{b}\n{edges[b][0]:.3f}–{edges[b][1]:.3f} Hz" if b in edges else b for b in labels]
    im = None
    ev = [str(e) for e in rmap["event"].values] if "event" in rmap.coords else [""] * n
    for k, h in enumerate(hours):
        ax = axes[k // ncol][k % ncol]
        z = rmap["z"].sel(hour=h).transpose("channel", "band").values
        im = ax.imshow(z, cmap="RdBu_r", vmin=-vmax, vmax=vmax, aspect="auto")
        ax.set_xticks(range(len(labels)), labels, rotation=60, ha="right", fontsize=6)
        ax.set_yticks(range(rmap.sizes["channel"]), [str(c) for c in rmap["channel"].values], fontsize=7)
        ax.set_title(f"hour {h}" + (f" (event {ev[k]})" if ev[k] else ""), fontsize=8)
        for i in range(z.shape[0]):
            for j in range(z.shape[1]):
                if np.isfinite(z[i, j]) and abs(z[i, j]) >= 3:
                    ax.text(j, i, f"{z[i, j]:.0f}", ha="center", va="center", fontsize=5)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    if im is not None:
        cb = fig.colorbar(im, ax=axes, shrink=0.8)
        cb.set_label("residual z (measured − model) / noise floor [-]")
    fig.suptitle("Where the model fails: band × channel residual in noise-floor units", fontsize=9)
    _save(fig, path)


def plot_ranking(ranking, path):
    """Ranked bar chart: share of ‖r‖² each candidate explains, z against the threshold."""
    t = ranking.table
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 0.35 * len(t) + 1.5), sharey=True)
    y = np.arange(len(t))[::-1]
    colors = ["tab:red" if d else "tab:gray" for d in t["detected"]]
    a1.barh(y, 100 * t["explained"], color=colors)
    a1.set_yticks(y, t["candidate"])
    a1.set_xlabel("share of the residual ‖r‖² explained [%]")
    a2.barh(y, t["z"], color=colors)
    a2.axvline(ranking.z_threshold, color="k", ls="--", label=f"detection threshold z = {ranking.z_threshold:.1f}")
    a2.axvspan(-ranking.z_threshold, ranking.z_threshold, color="0.9", zorder=0, label="null band")
    a2.set_xlabel("projection z (noise-floor units) [-]")
    a2.legend(fontsize=7, loc="lower right")
    tb = getattr(ranking, "tie_break", None)
    how = ""
    if tb:
        errs = ", ".join(f"{str(k).split('@')[0]} {v:.2f}" for k, v in tb["joint_error"].items())
        how = f" (tie-break by calibration; calibrated joint errors {errs})"
    fig.suptitle(f"Which effect is missing: verdict = {ranking.verdict}{how}", fontsize=9)
    _save(fig, path)


def plot_history(history, path):
    """Joint error per model version with the noise floor drawn."""
    df = history.sort_values("order")
    fig, ax = plt.subplots(figsize=(max(4.5, 1.3 * len(df) + 2), 3.4))
    x = np.arange(len(df))
    ax.plot(x, df["joint_error"].astype(float), "o-", color="tab:blue", label="joint error (mean z²)")
    floor = df["noise_floor"].astype(float).to_numpy()
    ax.plot(x, floor, "--", color="k", label="noise floor (seed-to-seed)")
    ax.set_xticks(x, [str(s) for s in df["label"]], rotation=20, ha="right", fontsize=7)
    ax.set_ylabel("joint error, mean z² [-]")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    ax.set_title("Skill history across model versions", fontsize=9)
    _save(fig, path)
