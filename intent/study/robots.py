"""The robot scenarios of report 06 (paper, sec. 4.2): the waiter that learns over its days and
the transfer to the information robot, each with the controls, on the paper's protocol and
before arrival."""
from __future__ import annotations

import pandas as pd

from .. import evaluate as ev
from .before_arrival import PRESENCE_CONTROLS, anticipation_study
from .sequence_experiment import sequence_block, sequence_level_configs, view_blocks


def _robot_view(wdays, wpred, tpred, waiter, info, *, n_boot, seed, threshold) -> dict:
    """The headline blocks of :func:`robot_study` on the anticipation view (same keys)."""
    wseq = view_blocks(sequence_level_configs(wpred), waiter.labelled.sequences)
    tseq = view_blocks(sequence_level_configs(tpred), info.labelled.sequences, n_boot=n_boot,
                       seed=seed, threshold=threshold)
    by_day, ci = {}, {}
    for name, preds in wdays.items():
        if name in PRESENCE_CONTROLS:
            continue
        views = ev.anticipation_predictions(preds, waiter.labelled.sequences)
        by_day[name] = {int(d): float(ev.pooled_auroc(v)) for d, v in views.items()}
        if name == "lstm_f5" and n_boot:
            for d, v in views.items():
                c = ev.bootstrap_ci(v, "pooled_auroc", n_boot=n_boot, seed=seed)
                ci[str(d)] = [c["low"], c["high"]]
    m = tseq["lstm_f5"]
    return {"waiter_auroc_by_day": by_day.get("lstm_f5", {}),
            "waiter_controls": {k: v for k, v in by_day.items() if k != "lstm_f5"},
            "waiter_auroc_ci_by_day": ci, "waiter_sequence": wseq, "transfer_sequence": tseq,
            "transfer_controls": {k: v for k, v in tseq.items() if k != "lstm_f5"},
            "transfer_auroc": m["auroc"], "transfer_auroc_ci": m["auroc_ci"],
            "transfer_operating": m["operating"], "transfer_at_threshold": m.get("at_threshold"),
            "zero_by_construction": list(PRESENCE_CONTROLS), "view": "anticipation"}


def robot_study(waiter, info, model, feature_set: str, *, n_days: int, seed: int,
                n_boot: int, threshold: float) -> dict:
    """The robot experiments (sec. 4.2) with their controls.

    Waiter: :func:`intent.evaluate.waiter_days` for ``model`` on ``feature_set``, for the
    LSTM on f1 and for the controls; the pooled AUROC per day with a bootstrap interval; at
    sequence level, the last day's out-of-fold predictions of each. Transfer (waiter -> info):
    :func:`intent.evaluate.transfer` for the same set. Returns a dict with ``days`` (the
    model's waiter table), ``transfer`` (its TransferResult) and the headline blocks
    ``waiter_controls``, ``waiter_sequence``, ``waiter_auroc_ci_by_day``,
    ``transfer_controls``, ``transfer_sequence``, and the anticipation view of every
    configuration (:func:`anticipation_study`) on the waiter's last day and on the transfer:
    ``anticipation`` (``{"waiter": ..., "transfer": ...}``) and ``lead_time`` (records with
    ``scenario``); ``predictions``: the model's and the LSTM on f1's frames on the waiter's
    last day (``fold``: the day each sequence was held out on) and on the info robot.
    """
    configs = {"lstm_f5": (model, feature_set), "lstm_f1": (model, "f1"), **ev.CONTROLS}
    w, wseq, wci, tr, tseq, wpred, wdays = {}, {}, {}, {}, {}, {}, {}
    for name, (m, fs) in configs.items():
        days, preds = ev.waiter_days(waiter.labelled, m, fs, n_days=n_days, seed=seed,
                                     return_predictions=True)
        w[name] = days
        wdays[name] = preds
        last = wpred[name] = preds[max(preds)]
        wseq[name] = sequence_block(last, waiter.labelled.sequences, n_boot=0, seed=seed)[1]
        if name == "lstm_f5" and n_boot:
            for d, p in preds.items():
                ci = ev.bootstrap_ci(p, "pooled_auroc", n_boot=n_boot, seed=seed)
                wci[str(d)] = [ci["low"], ci["high"]]
        t = ev.transfer(waiter.labelled, info.labelled, m, fs, seed=seed, threshold=threshold)
        tr[name] = t
        tseq[name] = sequence_block(t.predictions, info.labelled.sequences,
                                    n_boot=n_boot if name == "lstm_f5" else 0, seed=seed,
                                    threshold=threshold)[1]
    by_day = {name: {int(r.day): float(r.pooled_auroc) for r in t.itertuples()}
              for name, t in w.items()}
    ant = {where: anticipation_study(
        preds, data.labelled.sequences,
        {n: (blocks[n]["operating"] or {}).get("threshold") for n in preds})
        for where, preds, data, blocks in (
            ("waiter", sequence_level_configs(wpred), waiter, wseq),
            ("transfer", sequence_level_configs({n: t.predictions for n, t in tr.items()}),
             info, tseq))}
    view = _robot_view(wdays, wpred, {n: t.predictions for n, t in tr.items()}, waiter, info,
                       n_boot=n_boot, seed=seed, threshold=threshold)
    return {"anticipation_view": view,
            "predictions": {"waiter": {n: held_out_day(wpred[n], waiter, n_days)
                                       for n in ("lstm_f5", "lstm_f1")},
                            "transfer": {n: tr[n].predictions for n in ("lstm_f5", "lstm_f1")}},
            "anticipation": {k: a["anticipation"] for k, a in ant.items()},
            "lead_time": [{**r, "scenario": k} for k, a in ant.items() for r in a["lead_time"]],
            "anticipation_rule": ant["waiter"]["anticipation_rule"],
            "days": w["lstm_f5"], "transfer": tr["lstm_f5"],
            "waiter_controls": {k: v for k, v in by_day.items() if k != "lstm_f5"},
            "waiter_sequence": wseq, "waiter_auroc_ci_by_day": wci,
            "transfer_controls": {k: v for k, v in tseq.items() if k != "lstm_f5"},
            "transfer_sequence": tseq, "transfer_operating": tseq["lstm_f5"]["operating"],
            "transfer_auroc_ci": tseq["lstm_f5"]["auroc_ci"]}


#: the paper's static models read as a robot meets people beside the LSTM (report 06)
STATIC_MODELS = ("lc", "rf", "mlp")


def held_out_day(last_day: pd.DataFrame, waiter, n_days: int) -> pd.DataFrame:
    """The waiter's last-day predictions with ``fold``: the day each sequence was held out on
    (:func:`intent.evaluate.day_groups`), as the stored thresholds read them."""
    groups = ev.day_groups(waiter.labelled, n_days)
    return last_day.assign(fold=groups.reindex(last_day["sequence_id"]).to_numpy())


def static_predictions(waiter, info, models: dict, feature_set: str, *, n_days: int,
                       seed: int) -> dict:
    """The paper's static models (``models``: name -> model spec, e.g. ``run.model("lc")``)
    on ``feature_set``, as :func:`robot_study` reads the LSTM: on the waiter's last day out of
    fold over the days (``fold``: the day each sequence was held out on) and trained on the
    whole waiter data for the info robot (transfer). Returns ``{"waiter": {name_fs: frame},
    "transfer": {name_fs: frame}}``, for :func:`intent.study.meeting.measure`."""
    out = {"waiter": {}, "transfer": {}}
    for name, m in models.items():
        _, preds = ev.waiter_days(waiter.labelled, m, feature_set, n_days=n_days, seed=seed,
                                  return_predictions=True)
        last = preds[max(preds)]
        key = f"{name}_{feature_set}"
        out["waiter"][key] = held_out_day(last, waiter, n_days)
        out["transfer"][key] = ev.transfer(waiter.labelled, info.labelled, m, feature_set,
                                           seed=seed).predictions
    return out


def robot_controls_table(study: dict) -> pd.DataFrame:
    """Waiter (last day, cross-validated) and transfer sequence AUROC of the model, the LSTM
    on distance alone and the controls, with the advance at each operating threshold."""
    rows = {}
    for name in study["waiter_sequence"]:
        ws, ts = study["waiter_sequence"][name], study["transfer_sequence"][name]
        rows[name] = {"waiter sequence AUROC": ws["auroc"],
                      "waiter advance (s)": (ws["operating"] or {}).get("advance_time_s"),
                      "transfer sequence AUROC": ts["auroc"],
                      "transfer advance (s)": (ts["operating"] or {}).get("advance_time_s"),
                      "transfer recall at 0.86": (ts.get("at_threshold") or {}).get("tpr"),
                      "transfer precision at 0.86": (ts.get("at_threshold") or {}).get(
                          "precision")}
    out = pd.DataFrame(rows).T.astype(float).round(3)
    refused = {name: "; ".join(f"{where}: {b['degenerate']}" for where, b in (
        ("waiter", study["waiter_sequence"][name]), ("transfer", study["transfer_sequence"][name]))
        if b.get("degenerate")) for name in rows}
    if any(refused.values()):
        out["refused at sequence level"] = pd.Series(refused)
    return out


__all__ = ["robot_study", "robot_controls_table"]
