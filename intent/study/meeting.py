"""Anticipation as a robot meets people: the records of :mod:`intent.evaluate.amoc` for a
place's predictors (the paper's models, out of fold or transferred) beside the six
anticipation controls of :mod:`intent.evaluate.forecasts`, with the tables and figures of the
reports.

A *measurement* (:func:`measure`) is a dict: ``records`` (the list a report writes under
``headline["anticipation"]``), ``curves`` (predictor -> horizon -> the AMOC frame, for the
figure), ``leads`` (predictor -> the leads in seconds of the people detected at 2 s at the
10 % false-alarm threshold) and ``maxima`` (predictor -> its window maxima on the 2 s matched
windows, :func:`intent.evaluate.amoc.window_maxima`, for paired comparisons).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..evaluate import amoc
from ..evaluate.amoc import window_maxima
from ..evaluate.forecasts import ANTICIPATION_CONTROLS, entry_position_scores, forecast_scores

#: the horizon of the headline figures and of the lead distribution, seconds
HEADLINE_HORIZON_S = 2.0
#: the horizons of the records' table in the reports, seconds
TABLE_HORIZONS_S = (0.0, 2.0, 3.0)


def _fold_of(preds: dict, lab) -> pd.Series | None:
    """Sequence id -> fold of the first cross-validated frame of ``preds`` (None without)."""
    for p in preds.values():
        if "fold" in p.columns:
            return p.groupby("sequence_id", sort=True)["fold"].first()
    return None


def control_scores(lab, *, fold: pd.Series | None, n_folds: int = 5, seed: int = 0) -> dict:
    """The six controls' per-sample scores on ``lab`` (a :class:`intent.LabelledData`):
    name -> ``(setting, scores, stored=False)``; ``entry_position`` is fitted out of fold on
    ``fold`` (sequence id -> fold; default :func:`intent.evaluate.fold_assignment`)."""
    s = lab.samples
    out = {k: ("untrained", v, False) for k, v in forecast_scores(s, seed=seed).items()}
    if fold is None:
        fold = ev.fold_assignment(lab, n_folds, seed)
    out["entry_position"] = ("in_place", entry_position_scores(s, lab.sequences, fold), False)
    return {k: out[k] for k in ANTICIPATION_CONTROLS}


def _check_rows(name: str, p: pd.DataFrame, samples: pd.DataFrame, base: pd.DataFrame) -> None:
    """``p`` must score the rows of ``samples`` in their order (and, with folds, on the first
    frame's folds): a frame of other rows would be read against other people."""
    if len(p) != len(samples):
        raise ValueError(f"measure: the predictions of {name} have {len(p)} rows for "
                         f"{len(samples)} samples")
    if not (np.array_equal(p["sequence_id"].to_numpy(), samples["sequence_id"].to_numpy())
            and np.allclose(p["t"].to_numpy(float), samples["t"].to_numpy(float), atol=1e-6)):
        raise ValueError(f"measure: the predictions of {name} are not in the samples' row order "
                         "(sequence_id, t): score lab.samples as they are")
    if "fold" in p.columns and "fold" in base.columns and not np.array_equal(
            p["fold"].to_numpy(), base["fold"].to_numpy()):
        raise ValueError(f"measure: the predictions of {name} use other folds than the first "
                         "frame's: their stored thresholds would mix fold assignments")


def measure(lab, preds: dict, *, place: str, source: str, setting: str = "in_place",
            n_boot: int = 200, seed: int = 0, n_folds: int = 5,
            horizons=amoc.HORIZONS_S) -> dict:
    """The measurement of ``preds`` (name -> predictions frame of ``lab``'s samples, row
    order; a tuple key ``(model, feature set)`` is named ``model_feature set``) and the six
    controls on ``lab``'s people. ``setting`` is that of ``preds`` (``in_place``: out of fold,
    also read at the thresholds stored from the other folds; ``transfer``: trained elsewhere).
    """
    base = next(iter(preds.values())) if preds else ev.predictions_frame(
        lab, np.zeros(len(lab.samples)))
    scores = control_scores(lab, fold=_fold_of(preds, lab), n_folds=n_folds, seed=seed)
    for key, p in preds.items():
        name = "_".join(map(str, key)) if isinstance(key, tuple) else str(key)
        _check_rows(name, p, lab.samples, base)
        scores[name] = (setting, p["proba"].to_numpy(float),
                        setting == "in_place" and "fold" in p.columns)
    hours = amoc.recording_hours(lab.samples)
    records = amoc.anticipation_records(scores, base, lab.sequences, place=place,
                                        source=source, horizons=horizons, n_boot=n_boot,
                                        seed=seed, hours=hours)
    people = amoc.People(base, lab.sequences)
    windows = amoc.matched_windows(people, HEADLINE_HORIZON_S,
                                   seed=amoc.window_seed(seed, HEADLINE_HORIZON_S))
    curves, leads, maxima = {}, {}, {}
    for name, (_, s, _) in scores.items():
        if name == "random":
            s = np.random.default_rng([seed, 7919]).random(len(base))
        s = people.scores(pd.DataFrame({"s": np.asarray(s, float)}), "s")
        curves[name] = {float(h): amoc.amoc_curve(people, s, float(h)) for h in horizons}
        maxima[name] = window_maxima(people, s, windows)
        th = amoc.budget_threshold(people.whole_max(s)[people.label == 0])
        if th is not None:
            lead = amoc._alarm_leads(people, s, th)
            ok = (people.label == 1) & (lead >= HEADLINE_HORIZON_S - 1e-6)
            leads[name] = lead[ok]
    return {"records": records, "curves": curves, "leads": leads, "maxima": maxima,
            "place": place, "hours": hours}


def records_table(m: dict, horizons=TABLE_HORIZONS_S) -> pd.DataFrame:
    """The measurement's records at ``horizons``: one row per predictor and horizon with the
    matched AUROC and its interval, the share detected at 10 % false alarms, the median lead,
    the false alarms per hour at that threshold and, for the trained models, the share
    detected and the false alarms per passer-by at the thresholds stored from the other folds;
    ``enough`` False (fewer than 10 interacting people in the windows) decides nothing."""
    rows = []
    for r in m["records"]:
        if r["horizon_s"] not in horizons:
            continue
        st = r.get("at_stored") or {}
        ci = r.get("auroc_ci") or [None, None]
        rows.append({"predictor": r["predictor"], "setting": r["setting"],
                     "h (s)": r["horizon_s"], "matched AUROC": r["auroc_matched"],
                     "CI low": ci[0], "CI high": ci[1],
                     "detected at 10% FA": r["detected_at_fa10"],
                     "median lead (s)": r["median_lead_s"],
                     "FA per hour": r["false_alarms_per_hour_at_fa10"],
                     "detected at stored": st.get("detected"),
                     "FA share at stored": st.get("false_alarm_share"),
                     "interacting / passers": f"{r['n_interacting']} / {r['n_passers']}",
                     "enough": r["enough"]})
    out = pd.DataFrame(rows)
    if not len(out):
        return out
    num = [c for c in out.columns if out[c].dtype.kind == "f"]
    out[num] = out[num].round(3)
    return out.set_index(["h (s)", "predictor"]).sort_index(level=0, sort_remaining=False)


def best_untrained(records: list, horizon_s: float = HEADLINE_HORIZON_S) -> dict | None:
    """The training-free control with the highest matched AUROC at ``horizon_s`` (random left
    out), or None."""
    c = [r for r in records if r["horizon_s"] == horizon_s and r["predictor"] != "random"
         and r["predictor"] in ANTICIPATION_CONTROLS and r["auroc_matched"] is not None]
    return max(c, key=lambda r: r["auroc_matched"]) if c else None


def summary(records: list, model: str, horizon_s: float = HEADLINE_HORIZON_S) -> dict:
    """The headline figures of ``model`` at ``horizon_s`` beside random and the best control."""
    at = {r["predictor"]: r for r in records if r["horizon_s"] == horizon_s}
    best = best_untrained(records, horizon_s)
    pick = ("auroc_matched", "detected_at_fa10", "median_lead_s", "n_interacting", "enough")
    return {"horizon_s": horizon_s,
            "model": {k: (at.get(model) or {}).get(k) for k in pick} | {"predictor": model},
            "random": {k: (at.get("random") or {}).get(k) for k in pick},
            "best_control": ({k: best.get(k) for k in pick} | {"predictor": best["predictor"]})
            if best else None}


def findings_markdown(records: list, models: dict, horizons=(2.0, 3.0)) -> str:
    """A markdown table of the headline figures per place and horizon: the model's
    (``models``: place -> predictor; places without one are skipped) matched AUROC with its
    interval and share detected at 10 % false alarms, beside random's and the best
    training-free control's, with the people in the windows."""
    def f(v, nd=2):
        return "-" if v is None else f"{v:.{nd}f}"

    lines = ["| place | h (s) | model | matched AUROC [95% CI] | detected at 10% FA | random "
             "| best control | interacting / passers-by |", "|---|---|---|---|---|---|---|---|"]
    for place, model in models.items():
        recs = [r for r in records if r["place"] == place]
        for h in horizons:
            at = {r["predictor"]: r for r in recs if r["horizon_s"] == h}
            m, rnd, best = at.get(model), at.get("random"), best_untrained(recs, h)
            if m is None:
                continue
            ci = m.get("auroc_ci")
            enough = "" if m["enough"] else " (too few: no verdict)"
            lines.append(
                f"| {place} ({m['source']}) | {h:g} | {model} ({m['setting']}) | "
                f"{f(m['auroc_matched'])}"
                f"{f' [{ci[0]:.2f}, {ci[1]:.2f}]' if ci else ''} | {f(m['detected_at_fa10'])} | "
                f"{f((rnd or {}).get('auroc_matched'))} / {f((rnd or {}).get('detected_at_fa10'))} | "
                + (f"{best['predictor']} {f(best['auroc_matched'])} / "
                   f"{f(best['detected_at_fa10'])}" if best else "-")
                + f" | {m['n_interacting']} / {m['n_passers']}{enough} |")
    return "\n".join(lines)


__all__ = ["findings_markdown", "HEADLINE_HORIZON_S", "TABLE_HORIZONS_S", "control_scores", "measure",
           "records_table", "best_untrained", "summary"]
