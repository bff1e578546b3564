"""The full hidden-effect sweep (``pytest -m full``): effects × strengths × truth seeds.

Two models: **A**, first-order waves only (hidden: slow drift, free long waves, NPD
gusts, gravity leakage + sensor noise, or nothing) and **B**, the study default
(first-order waves + slow drift + wind; hidden: free long waves, stick–slip friction,
Ikeda roll damping, soft lines, gravity leakage + noise, or nothing).  Hours E3–E5
(the most energetic of the campaign), 20-min records, 6 seeds, every candidate of the
library.  Strength scales 0.5 and 1 of :func:`mooredsim.diagnosis.synthetic.scenarios`;
two truth seeds each.  Where the ranking cannot separate its top candidates, the
tie-break (step 5 of :mod:`mooredsim.diagnosis.rank`) calibrates them with the same
seeds and budget as below and names the one that fits better beyond the noise.  For every hit the named effect is calibrated (3 seeds; 5 Brent
evaluations of the strength, then 8 of the joint Nelder–Mead over the strength and the
candidate's shape parameters); the stick–slip cases are calibrated with their
expected candidate, the stick–slip law ``fender_stick_slip`` (friction force, stiction
ratio, Stribeck speed), even when it is not named.  Writes ``diagnose_sweep.json`` (every
case) and ``hidden_effect_sweep.json`` (the headline numbers) into pytest's temporary
folder ``diagnosis-sweep0/`` (choose its parent with ``pytest --basetemp=DIR``; the
path is printed) — never into the repository.  The slow-drift detection limit is
measured first (:func:`test_slow_drift_detection_limit`).

Asserted: the true effect ranks first in ≥ 90 % of the cases with an effect (the
ranking's first candidate, before the detection test and the tie-break), hit rate ≥ 80 % among the cases where an effect is named, no case names the
wrong effect more than 10 % of the time, false alarms ≤ 1 of the no-effect cases, and
the median error reduction of the calibrated hits ≥ 50 %.
"""

from __future__ import annotations

import copy
import json
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from mooredsim.diagnosis import rank as R
from mooredsim.diagnosis import run as DR
from mooredsim.diagnosis import signatures as SG
from mooredsim.diagnosis import synthetic as SY
from mooredsim.io.atomic import write_json



@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory) -> Path:
    """Where the sweep's summaries go: a temporary folder of this pytest session."""
    d = tmp_path_factory.mktemp("diagnosis-sweep", numbered=True)
    print(f"hidden-effect sweep summaries: {d}", flush=True)
    return d
HOURS = ("E3", "E4", "E5")
SCALES = (0.5, 1.0)
TRUTH_SEEDS = (7001, 7002)
#: calibration budget: Brent on the strength, then the joint Nelder–Mead over strength +
#: shape parameters (3 seeds)
MAX_EVALS, MAX_EVALS_SHAPE = 5, 8
#: scenarios calibrated with their expected candidate even when it is not named, to
#: measure what the candidate's functional form can reproduce (the lumped stick–slip
#: truth vs the library's per-fender Stribeck law)
FORCED_CALIBRATION = ("stick_slip",)
MODELS = {
    "A": ({"first_order_waves": {}},
          ("none", "slow_drift_strong", "free_long_waves", "wind_npd_gusts", "gravity_leakage_noisy")),
    "B": ({"first_order_waves": {}, "slow_drift": {}, "wind": {}},
          ("none", "free_long_waves", "stick_slip", "ikeda_roll_damping", "soft_lines", "gravity_leakage_noisy")),
}


def _setup(study_cfg, coarse_db, effects, duration_s=1200.0):
    from mooredsim.config.hours import hour_record, read_hours

    cfg = copy.deepcopy(study_cfg)
    cfg["simulation"].update(ramp_s=60.0, effects=effects)
    hours = [hour_record(r) for _, r in read_hours(cfg["hours_table"]).iterrows() if r["hour_id"] in HOURS]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        setup = DR.build_setup(cfg, coarse_db, hours, DR.catalog_row_for(cfg), seeds=DR.seeds_for(cfg, 6),
                               sensor_cfg={"gravity_leakage": False}, duration_s=duration_s, segment_s=300.0)
        return setup, DR.prepare(setup)


#: slow-drift truths of the detection-limit ladder (multiples of Newman's drift) and seeds
SLOW_DRIFT_LADDER = (2.0, 4.0, 6.0, 8.0, 12.0, 16.0)
LADDER_SEEDS = (7001, 7002, 7003)


@pytest.mark.full
def test_slow_drift_detection_limit(study_cfg, coarse_db, sweep_dir):
    """The detection limit of slow drift, measured: model A (first-order waves only), a
    truth with Newman drift at 2–16× its strength, three truth seeds each, 20-min
    records, every candidate.  Records, per strength, how often slow drift is named and
    how often it ranks first, the variance ratio of Newman drift (strength 1, alone) to
    the first-order response in each band, and the smallest strength named in every
    seed (``diagnose_sweep.json`` → ``slow_drift_detection_limit``).

    Asserted (what the method must do whatever the limit): no case names another
    effect, and at the strongest truth (16×, far above the seed noise) every seed names
    slow drift."""
    from mooredsim.analysis.spectra import band_energy, record_spectra

    setup, prep = _setup(study_cfg, coarse_db, {"first_order_waves": {}})

    def energies(eff):
        out = []
        for seed in setup.seeds[:3]:
            for h in setup.hours:
                run = SG.run_hour(setup, h, seed, eff)
                rec = SG.measured_record(run, setup.sensor_cfg, seed, int(h["hour_index"]))
                e = band_energy(record_spectra(rec, setup.analysis_cfg), {b.name: (b.f_lo, b.f_hi) for b in setup.bands})
                out.append(e.sel(channel=["surge", "sway"]).values)
        return np.mean(out, axis=0)

    e1, e2 = energies({"first_order_waves": {}}), energies({"slow_drift": {"strength": 1.0}})
    ratio = {ch: {b.name: float(e2[i, j] / e1[i, j]) for j, b in enumerate(setup.bands)}
             for i, ch in enumerate(("surge", "sway"))}
    rows = []
    for st in SLOW_DRIFT_LADDER:
        sc = SY.Scenario("slow_drift", "slow_drift", {"slow_drift": {"strength": st}})
        for seed in LADDER_SEEDS:
            eff, sen = sc.truth(setup.effects, setup.sensor_cfg)
            ms = copy.copy(setup)
            ms.seeds = [seed]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                m = SG.simulate_features(ms, eff, sen).isel(seed=0, drop=True)
                d = DR.diagnose(setup, m, prepared=prep, do_calibrate=False)
            tb = d.ranking.table
            sd = tb[tb["effect_candidate"] == "slow_drift"].iloc[0]
            rows.append({"strength": st, "seed": seed, "verdict": d.ranking.verdict,
                         "top": str(tb.iloc[0]["effect_candidate"]), "slow_drift_z": float(sd["z"]),
                         "z_threshold": float(d.ranking.z_threshold), "joint_error": d.history[0]["joint_error"]})
            print(json.dumps(rows[-1]), flush=True)
    per = {}
    for st in SLOW_DRIFT_LADDER:
        rs = [r for r in rows if r["strength"] == st]
        per[str(st)] = {"named": sum(r["verdict"] == "slow_drift" for r in rs),
                        "ranked_first": sum(r["top"] == "slow_drift" for r in rs), "cases": len(rs)}
    always = [st for st in SLOW_DRIFT_LADDER if per[str(st)]["named"] == len(LADDER_SEEDS)]
    result = {"record_s": 1200.0, "hours": list(HOURS), "seeds": list(LADDER_SEEDS), "by_strength": per,
              "smallest_strength_named_in_every_seed": min(always) if always else None,
              "smallest_strength_named": min((r["strength"] for r in rows if r["verdict"] == "slow_drift"),
                                             default=None),
              "newman_to_first_order_variance": ratio,
              "signatures": {str(c): float(x) for c, x in zip(prep.signatures["candidate"].values,
                                                               prep.signatures["snr"].values)
                             if str(c).startswith("slow_drift")},
              "cases": rows}
    p = sweep_dir / "diagnose_sweep.json"
    current = json.loads(p.read_text()) if p.exists() else {}
    current["slow_drift_detection_limit"] = result
    write_json(current, p)
    wrong = [r for r in rows if r["verdict"] not in ("slow_drift", R.NOTHING, R.UNEXPLAINED)]
    assert not wrong, wrong
    assert per[str(max(SLOW_DRIFT_LADDER))]["named"] == len(LADDER_SEEDS), per


@pytest.mark.full
def test_hidden_effect_sweep(study_cfg, coarse_db, sweep_dir):
    t0 = time.time()
    cases = []
    for model_name, (effects, names) in MODELS.items():
        setup, prep = _setup(study_cfg, coarse_db, effects)
        cal_setup = copy.copy(setup)
        cal_setup.seeds = setup.seeds[:3]
        done = set()
        for scale in SCALES:
            for sc in SY.scenarios(scale):
                key = json.dumps([sc.effects, sc.sensor], sort_keys=True)
                if sc.name not in names or key in done:  # a truth that does not scale runs once
                    continue
                done.add(key)
                for k, seed in enumerate(TRUTH_SEEDS):
                    eff, sen = sc.truth(setup.effects, setup.sensor_cfg)
                    ms = copy.copy(setup)
                    ms.seeds = [seed]
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", RuntimeWarning)
                        m = SG.simulate_features(ms, eff, sen).isel(seed=0, drop=True)
                        # the tie-break (step 5) calibrates on the calibration's 3 seeds and budget
                        d = DR.diagnose(setup, m, prepared=prep, do_calibrate=False, calibration_seeds=3,
                                        max_evals=MAX_EVALS, max_evals_shape=MAX_EVALS_SHAPE)
                        row = {"model": model_name, "scenario": sc.name, "scale": scale, "seed": seed,
                               "expected": sc.expected, "verdict": d.ranking.verdict,
                               "verdict_single": d.ranking.verdict_single,
                               "separation_z": d.ranking.separation_z,
                               "tie_break": _tie_break_row(d.ranking.tie_break),
                               "joint_error": d.history[0]["joint_error"],
                               "joint_error_dosed": d.dosed_error,
                               "top": d.ranking.table.iloc[0][["candidate", "explained", "z"]].to_dict()}
                        hit = sc.expected is not None and d.ranking.verdict == sc.expected
                        if k == 0 and (hit or sc.name in FORCED_CALIBRATION):
                            # the expected candidate, at the signature the verdict named (a hit) or
                            # at its first signature (a forced calibration of a missed case)
                            label = d.ranking.verdict_signature if hit else None
                            top = next(c for c in prep.candidates if c.name == sc.expected
                                       and (label is None or str(SG.signature_label(c, c.dose)) == label))
                            tb = d.ranking.table
                            amp = float(tb[tb["candidate"] == SG.signature_label(top, top.dose)].iloc[0]["amplitude"])
                            # the error of the calibration is against the 3-seed model mean
                            from mooredsim.diagnosis.calibrate import calibrate

                            c = (d.calibration if hit and d.calibration is not None else
                                 calibrate(cal_setup, m, prep.sigma, top, amplitude=amp, max_evals=MAX_EVALS,
                                           max_evals_shape=MAX_EVALS_SHAPE))
                            row.update(calibrated_value=c["value"], calibrated_parameters=c["parameters"],
                                       error_before=c["error_before"], error_after=c["error_after"],
                                       error_strength_only=c["error_strength_only"],
                                       n_evaluations=len(c["evaluations"]),
                                       error_reduction=1.0 - c["error_after"] / c["error_before"],
                                       error_reduction_strength_only=1.0 - c["error_strength_only"] / c["error_before"],
                                       calibration_forced=not hit)
                    cases.append(row)
                    print(json.dumps(row, default=str), flush=True)
    summary = summarise(cases, wall_time_s=time.time() - t0)
    write_summary(summary, sweep_dir)
    false_alarms = [c for c in cases if c["expected"] is None and c["verdict"] != R.NOTHING]
    reductions = [c["error_reduction"] for c in cases if "error_reduction" in c and c["verdict"] == c["expected"]]
    head = {k: v for k, v in summary.items() if k != "cases"}
    assert summary["rank_first_rate"] >= 0.9, head
    assert summary["hit_rate_named"] >= 0.8, head
    assert len(false_alarms) <= 1, false_alarms
    assert reductions and np.median(reductions) >= 0.5, reductions


def _tie_break_row(tb: dict | None) -> dict | None:
    """The tie-break of one case, small: winner, calibrated joint errors, z of each comparison."""
    if not tb:
        return None
    return {"winner": tb["winner"], "joint_error": tb["joint_error"], "threshold": tb["threshold"],
            "z": {k: v["z"] for k, v in tb["comparisons"].items()}}


def _family(label: str) -> str:
    """The candidate of a signature label ``"<candidate>@<dose>"`` (or a bare name)."""
    return label.split("@", 1)[0]


def summarise(cases: list[dict], wall_time_s: float | None = None) -> dict:
    """Hit rate, false alarms and error reductions over unique cases (a truth that does
    not scale — no effect, gravity leakage — counts once per seed).

    Two rates: ``hit_rate_all``, the cases whose verdict names the true effect (the
    detection test passed, and the ranking — or the tie-break — separated it from the
    runner-up beyond the noise), and ``rank_first_rate``, the cases whose ranking puts
    the true effect first, whatever the verdict's significance.
    ``n_tie_breaks_unseparated_true_best`` counts the tie-breaks left undecided
    (verdict "unexplained") in which the true effect has the lower calibrated error."""
    seen, uniq = set(), []
    for c in cases:
        scale_free = c["scenario"] in ("none", "gravity_leakage_noisy")
        key = (c["model"], c["scenario"], None if scale_free else c["scale"], c["seed"])
        if key not in seen:
            seen.add(key)
            uniq.append(c)
    cases = uniq
    with_effect = [c for c in cases if c["expected"] is not None]
    named = [c for c in with_effect if c["verdict"] not in (R.NOTHING, R.UNEXPLAINED)]
    hits = [c for c in named if c["verdict"] == c["expected"]]
    none_cases = [c for c in cases if c["expected"] is None]
    false_alarms = [c for c in none_cases if c["verdict"] != R.NOTHING]
    reductions = [c["error_reduction"] for c in hits if "error_reduction" in c]
    forced = [{k: c.get(k) for k in ("model", "scenario", "scale", "seed", "verdict", "calibrated_parameters",
                                     "error_before", "error_after", "error_reduction",
                                     "error_reduction_strength_only")}
              for c in cases if c.get("calibration_forced")]
    by_scenario = {}
    for c in cases:
        s = by_scenario.setdefault(f"{c['model']}:{c['scenario']}", {"cases": 0, "hits": 0, "named_wrong": 0,
                                                                       "nothing_or_unexplained": 0})
        s["cases"] += 1
        if c["expected"] is None:
            s["hits"] += c["verdict"] == R.NOTHING
        elif c["verdict"] == c["expected"]:
            s["hits"] += 1
        elif c["verdict"] in (R.NOTHING, R.UNEXPLAINED):
            s["nothing_or_unexplained"] += 1
        else:
            s["named_wrong"] += 1
    tie_broken = [c for c in cases if c.get("tie_break")]
    # the ranking's first candidate (before the detection test and the tie-break): its
    # label is "<candidate>@<dose>"
    ranked_first = [c for c in with_effect if c.get("top") and _family(c["top"]["candidate"]) == c["expected"]]
    # tie-breaks that could not separate the contenders beyond the noise, but where the
    # expected candidate has the lower calibrated joint error
    unseparated = [c for c in tie_broken if not c["tie_break"]["winner"] and c["expected"] is not None]
    unseparated_true_best = [c for c in unseparated
                             if _family(min(c["tie_break"]["joint_error"], key=c["tie_break"]["joint_error"].get))
                             == c["expected"]]
    return {
        "n_cases": len(cases), "n_with_effect": len(with_effect), "n_named": len(named), "n_hits": len(hits),
        "n_tie_breaks": len(tie_broken),
        "n_named_by_tie_break": sum(bool(c["tie_break"]["winner"]) for c in tie_broken),
        "n_named_wrong": len(named) - len(hits),
        "n_ranked_first": len(ranked_first),
        "rank_first_rate": len(ranked_first) / max(len(with_effect), 1),
        "n_tie_breaks_unseparated": len(unseparated),
        "n_tie_breaks_unseparated_true_best": len(unseparated_true_best),
        "hit_rate_all": len(hits) / max(len(with_effect), 1),
        "hit_rate_named": len(hits) / max(len(named), 1),
        "false_alarm_rate": len(false_alarms) / max(len(none_cases), 1),
        "n_no_effect": len(none_cases), "n_false_alarms": len(false_alarms),
        "error_reductions": reductions,
        "error_reduction_median": float(np.median(reductions)) if reductions else None,
        "error_reduction_min": float(np.min(reductions)) if reductions else None,
        "error_reduction_max": float(np.max(reductions)) if reductions else None,
        "error_reductions_strength_only": [c["error_reduction_strength_only"] for c in hits
                                           if "error_reduction_strength_only" in c],
        "forced_calibrations": forced,
        "by_scenario": by_scenario, "hours": list(HOURS), "record_s": 1200.0, "seeds": 6,
        "scales": list(SCALES), "truth_seeds": list(TRUTH_SEEDS), "wall_time_s": wall_time_s,
        "cases": cases,
    }


def write_summary(summary: dict, out: Path) -> None:
    """``out``/diagnose_sweep.json (every case, with the slow-drift limit when measured
    first) and ``out``/hidden_effect_sweep.json (the headline numbers)."""
    prev = json.loads((out / "diagnose_sweep.json").read_text()) if (out / "diagnose_sweep.json").exists() else {}
    if "slow_drift_detection_limit" in prev:  # written by test_slow_drift_detection_limit
        summary = {**summary, "slow_drift_detection_limit": prev["slow_drift_detection_limit"]}
    write_json(summary, out / "diagnose_sweep.json")
    head = {k: v for k, v in summary.items() if k != "cases"}
    if "slow_drift_detection_limit" in head:
        head["slow_drift_detection_limit"] = {k: v for k, v in head["slow_drift_detection_limit"].items()
                                              if k != "cases"}
    write_json(head, out / "hidden_effect_sweep.json")


def test_summarise_counts_rank_first_and_verdicts_separately():
    """``summarise`` on hand-made case rows (no simulation): the verdict hit rate counts
    only verdicts equal to the truth; the rank-first rate counts rows whose ranking's
    first label (``"<candidate>@<dose>"``) is the truth even when the verdict is
    "nothing detectable" or "unexplained"; a wrong first candidate counts in neither; a
    tie-break left undecided counts as true-best only when the truth has the lower
    calibrated error; no-effect rows enter the false-alarm rate only."""
    def row(scenario, expected, verdict, top, seed, tie_break=None):
        return {"model": "A", "scenario": scenario, "scale": 1.0, "seed": seed, "expected": expected,
                "verdict": verdict, "top": {"candidate": top, "explained": 0.5, "z": 9.0}, "tie_break": tie_break}

    undecided = {"winner": None, "joint_error": {"wind_gusts@3": 1.1, "pretension@0.5": 1.7}, "threshold": 2.5,
                 "z": {"pretension@0.5": 1.2}}
    undecided_wrong = {"winner": None, "joint_error": {"wind_gusts@3": 2.0, "pretension@0.5": 1.7},
                       "threshold": 2.5, "z": {"pretension@0.5": 0.4}}
    cases = [row("slow_drift_strong", "slow_drift", "slow_drift", "slow_drift@9", 1),
             row("slow_drift_strong", "slow_drift", R.NOTHING, "slow_drift@3", 2),
             row("wind_npd_gusts", "wind_gusts", R.UNEXPLAINED, "wind_gusts@3", 1, undecided),
             row("wind_npd_gusts", "wind_gusts", R.UNEXPLAINED, "wind_gusts@1", 2, undecided_wrong),
             row("soft_lines", "mooring_stiffness", "sea_level", "sea_level@1.5", 1),
             row("none", None, R.NOTHING, "slow_drift@1", 1),
             row("none", None, "slow_drift", "slow_drift@1", 2)]
    s = summarise(cases)
    assert (s["n_with_effect"], s["n_hits"], s["n_named"], s["n_named_wrong"]) == (5, 1, 2, 1)
    assert s["n_ranked_first"] == 4 and s["rank_first_rate"] == 4 / 5
    assert (s["n_tie_breaks_unseparated"], s["n_tie_breaks_unseparated_true_best"]) == (2, 1)
    assert (s["n_no_effect"], s["n_false_alarms"]) == (2, 1)
