"""What was found, in words: the residual map and the ranking as sentences.

The sentences name the channels, the band (with its frequencies), the factor by which
the model's energy is off (``exp`` of the mean log ratio, measured / model), the hours
and events where it holds, and what the top candidate explains — e.g.
"surge and sway energy in the infragravity band (0.0017–0.0085 Hz) is 4.1× too low in
the model in every hour of event E; slow_drift explains 80 % of the residual (z = 12.3,
threshold 3.1)".  A cell counts when its |z| exceeds ``z_cell`` (default 3).  Where the
ranking could not separate its top candidates and the tie-break calibrated them (step 5
of :mod:`mooredsim.diagnosis.rank`), the words give each calibrated joint error and
whether the calibrations told them apart.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .rank import NOTHING, UNEXPLAINED, Ranking


def _join(items: list[str]) -> str:
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def _where(hours_hit: list[str], events: dict[str, list[str]]) -> str:
    """'in every hour of event E', 'in every hour of events A and E', or 'in 3 of 5 hours'."""
    full = [e for e, hs in events.items() if hs and set(hs) <= set(hours_hit)]
    covered = set(h for e in full for h in events[e])
    total = sum(len(hs) for hs in events.values())
    if full and covered == set(hours_hit):
        if len(full) == len(events):
            return "in every hour" if len(events) == 1 and list(events)[0] == "" else (
                "in every hour of " + ("event " if len(full) == 1 else "events ") + _join(full))
        return "in every hour of " + ("event " if len(full) == 1 else "events ") + _join(full)
    return f"in {len(hours_hit)} of {total} hours"


def instrument_sentence(rmap: xr.Dataset, instrument: dict | None = None, *, z_cell: float = 3.0) -> str:
    """What the instrument explains: the channel × band cells whose measured energy
    (median over hours) is within the instrument's noise (``above_instrument_z`` <
    ``z_cell``), and where the noise figures come from (``instrument``: the ``source``
    mapping of :func:`mooredsim.campaign.instrument.instrument_noise`)."""
    parts = []
    if "above_instrument_z" in rmap:
        med = rmap["above_instrument_z"].median("hour")
        for b in rmap["band"].values:
            chans = [str(c) for c in rmap["channel"].values if float(med.sel(channel=c, band=b)) < z_cell]
            if chans:
                parts.append(f"{_join(chans)} in the {b} band")
    src = ""
    if instrument:
        by = {}
        for ch, where in (instrument.get("noise_density") or {}).items():
            by.setdefault(where, []).append(ch)
        if by:
            src = " (noise density from " + "; ".join(f"{w}: {_join(chs)}" for w, chs in by.items()) + ")"
    if not parts:
        return f"The model carries the instrument's noise{src}." if src else ""
    return (f"The model carries the instrument's noise{src}; the measured energy of {_join(parts)} is within "
            "that noise and is not taken as evidence about the physics.")


def describe_residual(rmap: xr.Dataset, bands=None, *, z_cell: float = 3.0, max_sentences: int = 4) -> list[str]:
    """Sentences about the strongest consistent residuals of a residual map.

    ``rmap`` from :func:`mooredsim.diagnosis.residuals.residual_map`; ``bands`` (list of
    :class:`~mooredsim.diagnosis.bands.Band`) adds the band frequencies.  Cells are
    grouped by band and sign; a group is reported if at least one channel has
    ``|median z over hours| ≥ z_cell``, strongest first.
    """
    z = rmap["z"]
    if "above_instrument_z" in rmap:
        # a cell whose measured energy does not stand above the instrument's own noise
        # by the margin a residual needs is what the instrument explains: never said of
        # the physics (listed by :func:`instrument_sentence`)
        z = z.where(rmap["above_instrument_z"] >= z_cell, 0.0)
    lr = rmap["log_ratio"]
    hours = [str(h) for h in rmap["hour"].values]
    ev = [str(e) for e in rmap["event"].values] if "event" in rmap.coords else [""] * len(hours)
    events: dict[str, list[str]] = {}
    for h, e in zip(hours, ev):
        events.setdefault(e, []).append(h)
    edges = {b.name: (b.f_lo, b.f_hi) for b in (bands or [])}
    groups = []
    for b in rmap["band"].values:
        med = z.sel(band=b).median("hour")
        for sign in (1, -1):
            chans = [str(c) for c in rmap["channel"].values if sign * float(med.sel(channel=c)) >= z_cell]
            if not chans:
                continue
            zz = z.sel(band=b, channel=chans)
            hit = [h for h in hours if np.all(sign * zz.sel(hour=h).values >= 2.0)]
            if not hit:
                hit = [h for h in hours if np.any(sign * zz.sel(hour=h).values >= z_cell)]
            ratio = float(np.exp(lr.sel(band=b, channel=chans).mean()))
            strength = float(np.abs(zz.median("hour")).sum())
            groups.append((strength, str(b), sign, chans, hit, ratio))
    groups.sort(key=lambda g: -g[0])
    out = []
    for strength, b, sign, chans, hit, ratio in groups[:max_sentences]:
        band_txt = f"the {b} band"
        if b in edges:
            band_txt += f" ({edges[b][0]:.3g}–{edges[b][1]:.3g} Hz)"
        factor = ratio if sign > 0 else 1.0 / ratio
        how = "too low" if sign > 0 else "too high"
        out.append(f"{_join(chans)} energy in {band_txt} is {factor:.1f}× {how} in the model "
                   f"{_where(hit, events)}")
    if "z_targeted" in rmap:
        med = rmap["z_targeted"].median("hour")
        for name in rmap["targeted"].values:
            v = float(med.sel(targeted=name))
            if abs(v) >= z_cell:
                out.append(f"the targeted feature {name} is {'above' if v > 0 else 'below'} the model by "
                           f"{abs(v):.1f} noise-floor units")
    return out


def _base(label: str) -> str:
    return str(label).split("@", 1)[0]


def describe_tie_break(ranking: Ranking) -> str:
    """The tie-break in one clause ('' when it did not run)."""
    tb = ranking.tie_break
    if not tb:
        return ""
    err = tb.get("joint_error") or {}
    cal = tb.get("calibrated") or {}
    errs = ", ".join(f"{_base(lab)} {cal.get(lab, {}).get('error_after', err.get(lab, float('nan'))):.2f}"
                     for lab in sorted(err, key=lambda k: err[k]))
    before = next((c["error_before"] for c in cal.values() if "error_before" in c), None)
    how = "calibrated"
    if tb.get("stage") == "strength":  # the diagnosis-5 screen: strength only, on its own seeds
        how = f"with the strength calibrated on {len(tb.get('seeds') or [])} seeds"
    head = (f"{how}, the joint errors (baseline {before:.2f}) are {errs}" if before is not None
            else f"{how}, the joint errors are {errs}")
    zs = "; ".join(f"{_base(lab)} z = {c['z']:.1f}" for lab, c in (tb.get("comparisons") or {}).items())
    if tb.get("winner"):
        return (f"{head}: {_base(tb['winner'])} fits better than the others beyond the noise "
                f"({zs}, threshold {tb['threshold']:.1f})")
    return (f"{head}: the calibrated fits are not separated either ({zs} ≤ {tb['threshold']:.1f}); "
            f"remaining candidates: {_join([_base(lab) for lab in err])}")


def describe_ranking(ranking: Ranking) -> str:
    """One sentence: the named effect and what it explains, or why none is named."""
    t = ranking.table
    tbk = describe_tie_break(ranking)
    if ranking.verdict == NOTHING:
        return (f"nothing detectable: the residual (‖r‖² = {ranking.residual_norm2:.0f} over "
                f"{ranking.n_features} features) is within the noise floor (threshold "
                f"{ranking.global_threshold:.0f}) and no candidate clears z > {ranking.z_threshold:.1f}")
    if ranking.verdict == UNEXPLAINED and ranking.ambiguous and ranking.confirm:
        a, b = ranking.ambiguous
        return (f"something is missing that no candidate explains: {a} and {b} both clear the detection "
                f"test (z > {ranking.z_threshold:.1f}) and the runner-up's share of the residual in the linear "
                f"ranking is at least {ranking.confirm_share:.0%} of the top's (separation z = "
                f"{ranking.separation_z:.1f}), too close for a first-order fit to rank; "
                + (f"{tbk}; " if tbk else "")
                + "the missing effect may have a form the library lacks")
    if ranking.verdict == UNEXPLAINED and ranking.ambiguous:
        a, b = ranking.ambiguous
        return (f"something is missing that no candidate explains: {a} and {b} both clear the detection "
                f"test (z > {ranking.z_threshold:.1f}) but neither explains the residual better than the other "
                f"beyond its noise (separation z = {ranking.separation_z:.1f} ≤ {ranking.separation_threshold:.1f}); "
                + (f"{tbk}; " if tbk else "")
                + "the missing effect may have a form the library lacks")
    if ranking.verdict == UNEXPLAINED:
        best = t.iloc[0]
        return (f"something is missing that no candidate explains: ‖r‖² = {ranking.residual_norm2:.0f} "
                f"exceeds the noise threshold {ranking.global_threshold:.0f}, but the best candidate "
                f"({best['candidate']}, z = {best['z']:.1f}) does not clear z > {ranking.z_threshold:.1f}")
    name_col = "effect_candidate" if "effect_candidate" in t else "candidate"
    top = t.iloc[0]
    msg = (f"{top[name_col]} explains {100 * top['explained']:.0f} % of the residual "
           f"(z = {top['z']:.1f}, threshold {ranking.z_threshold:.1f}; signature {top['candidate']})")
    others = t[(t["detected"]) & (t[name_col] != top[name_col])].drop_duplicates(name_col)
    if tbk and ranking.confirm:
        shares = {str(r.candidate): r.explained for r in t.itertuples()}
        parts = [f"{_base(c)} {100 * shares.get(c, float('nan')):.0f} %" for c in ranking.contenders]
        return (f"{ranking.verdict} is named by the tie-break: the linear ranking puts {_join(parts)} of the "
                f"residual (separation z = {ranking.separation_z:.1f}); with the runner-up's share at least "
                f"{ranking.confirm_share:.0%} of the top's, the first-order fits cannot rank them; {tbk}")
    if tbk and ranking.ambiguous:
        a, b = ranking.ambiguous
        msg = (f"{ranking.verdict} is named by the tie-break: {_base(a)} and {_base(b)} both clear the detection "
               f"test (z > {ranking.z_threshold:.1f}) and the ranking does not separate them (separation z = "
               f"{ranking.separation_z:.1f} ≤ {ranking.separation_threshold:.1f}); {tbk}")
        return msg
    if len(others):
        msg += "; also above the threshold: " + ", ".join(
            f"{getattr(r, name_col)} ({100 * r.explained:.0f} %)" for r in others.itertuples())
    return msg


def summary_text(rmap: xr.Dataset, ranking: Ranking, bands=None, calibration: dict | None = None,
                 instrument: dict | None = None) -> str:
    """The diagnosis in a few sentences (residual, verdict, calibration; the instrument's
    share first when the model carries its noise, ``instrument`` as in
    :func:`instrument_sentence`)."""
    parts = describe_residual(rmap, bands)
    lines = []
    ins = instrument_sentence(rmap, instrument)
    if ins:
        lines.append(ins)
    if parts:
        lines.append("; ".join(parts) + ".")
    else:
        lines.append("No channel and band is off by more than the noise floor in a consistent way.")
    lines.append(describe_ranking(ranking)[0].upper() + describe_ranking(ranking)[1:] + ".")
    if calibration and calibration.get("parameter") is None:
        lines.append(
            f"With {calibration['candidate']} the joint error falls from {calibration['error_before']:.2f} to "
            f"{calibration['error_after']:.2f} (noise floor ≈ {calibration.get('noise_floor', 1.0):.2f}).")
    elif calibration:
        pb = calibration.get("parameter_bounds") or {calibration["parameter"]: calibration["bounds"]}
        params = calibration.get("parameters") or {calibration["parameter"]: calibration["value"]}
        what = ", ".join(f"{k} = {v:.3g} (bounds {pb[k][0]:.3g}–{pb[k][1]:.3g})" for k, v in params.items())
        lines.append(
            f"Calibrated {calibration['candidate']}: {what}; the joint error falls "
            f"from {calibration['error_before']:.2f} to {calibration['error_after']:.2f} "
            f"(noise floor ≈ {calibration.get('noise_floor', 1.0):.2f}).")
        s1 = calibration.get("error_strength_only")
        if len(params) > 1 and s1 is not None:
            lines.append(f"With the strength alone ({calibration['parameter']}) it fell to {s1:.2f}.")
    return "\n".join(lines)
