"""Headline builders: a notebook's results -> the plain dict its last cell writes (``summary``
is what the index page shows next to the link; the claims read the other keys, see
:data:`intent.study.claims.HEADLINE_KEYS`)."""
from __future__ import annotations

import numpy as np

from .. import evaluate
from ..evaluate.forecasts import ANTICIPATION_CONTROLS
from . import paper, plots
from .data import StudyData


def headline_data(data: StudyData) -> dict:
    seqs = data.labelled.sequences
    dur = (seqs["t_end"] - seqs["t_start"]).to_numpy(float)
    h = {"n_sequences": int(len(seqs)), "n_positive": int(seqs["label"].sum()),
         "fraction_positive": float(seqs["label"].mean()) if len(seqs) else None,
         "n_samples": int(len(data.labelled.samples)),
         "hours": float(dur.sum() / 3600.0), "median_duration_s": float(np.median(dur))
         if len(dur) else None, "n_days": data.n_days, "simulated": data.simulated,
         "has_head_yaw": data.has_head_yaw, "has_truth": data.has_truth}
    if data.simulated:
        from .worlds import assumptions_headline
        h["assumptions"] = assumptions_headline()
    h["summary"] = {"sequences": h["n_sequences"], "interacting": h["n_positive"],
                    "tracked hours": round(h["hours"], 2)}
    return h


def headline_labeling(data: StudyData, label_quality: dict | None = None,
                      length_cue=None, sensitivity=None) -> dict:
    """Headline of 01-labeling: label counts and, on simulated data, agreement with truth and
    the self-labels' precision and recall beside two control labellers
    (:func:`intent.study.label_quality`)."""
    seqs = data.labelled.sequences
    h = {"n_sequences": int(len(seqs)), "n_positive": int(seqs["label"].sum()),
         "labeller": data.labeller, "report": data.labelled.report,
         "label_quality": label_quality or {},
         "length_cue": (length_cue.to_dict(orient="index")
                        if hasattr(length_cue, "to_dict") else {}),
         "label_noise_sensitivity": (sensitivity.to_dict()
                                     if hasattr(sensitivity, "to_dict") else {})}
    summ = plots.label_agreement_summary(data)
    if "value" in summ.columns:
        h["agreement"] = summ["value"].to_dict()
    h["summary"] = {"interacting sequences": h["n_positive"], "of": h["n_sequences"]}
    for k in ("precision of the self-labels", "recall of the self-labels"):
        if k in h.get("agreement", {}):
            h["summary"][k] = h["agreement"][k]
    return h


def _cell(table, model, fs, metric, col="value"):
    t = table[(table["model"] == model) & (table["feature_set"] == fs)
              & (table["metric"] == metric)]
    return float(t[col].iloc[0]) if len(t) else None


def _grid(table, metric, col="value") -> dict:
    t = table[table["metric"] == metric]
    out = {}
    for m in dict.fromkeys(t["model"]):
        out[m] = {fs: _cell(table, m, fs, metric, col)
                  for fs in dict.fromkeys(t.loc[t["model"] == m, "feature_set"])}
    return out


def _grid_ci(table, metric) -> dict:
    lo, hi = _grid(table, metric, "ci_low"), _grid(table, metric, "ci_high")
    return {m: {fs: [lo[m][fs], hi[m][fs]] for fs in lo[m]} for m in lo}


def _with_view(h: dict, view: dict | None) -> dict:
    if view is not None:
        view.pop("summary", None)
        h["anticipation_view"] = {**view, "zero_by_construction": list(evaluate.PRESENCE_CONTROLS),
                                  "view": "anticipation"}
    return h


def headline_ablation(table, view_table=None) -> dict:
    """Headline of 02-feature-ablation from :func:`intent.evaluate.run_feature_ablation`; with
    ``view_table`` (:func:`intent.study.anticipation_ablation`) the same keys on the
    anticipation view under ``anticipation_view``."""
    h = _headline_ablation(table)
    return _with_view(h, None if view_table is None else _headline_ablation(view_table))


def _headline_ablation(table) -> dict:
    pooled = _grid(table, "pooled_auroc")
    m, f = paper.PAPER_CHOICE
    vals = [v for row in pooled.values() for v in row.values() if v is not None]
    return {"pooled_auroc": pooled, "pooled_auroc_ci": _grid_ci(table, "pooled_auroc"),
            "average_precision": _grid(table, "average_precision"),
            "summary": {f"pooled AUROC {m.upper()} {f}": (pooled.get(m) or {}).get(f),
                        "best pooled AUROC": max(vals) if vals else None,
                        "paper's best (Table 2)": max(v for r in paper.TABLE2_POOLED_AUROC.values()
                                                      for v in r.values())}}


def headline_per_bin(table, velocity_test: dict | None = None, view_table=None,
                     view_velocity_test: dict | None = None, spread=None) -> dict:
    """Headline of 03-per-bin-auroc from :func:`intent.evaluate.run_feature_ablation` (and
    :func:`intent.study.velocity_tests`); with ``view_table`` the same keys on the
    anticipation view under ``anticipation_view`` (the bins below 1 m empty there); with
    ``spread`` (:func:`intent.study.seed_spread_study`) the training-seed spread under
    ``training_seed_spread``."""
    h = _headline_per_bin(table, velocity_test)
    if spread is not None and len(spread):
        from .seeds import headline_spread
        h["training_seed_spread"] = headline_spread(spread)
        h["summary"]["largest training-seed range, mean per-bin AUROC"] = \
            h["training_seed_spread"]["mean_bin_auroc_max_range"]
    return _with_view(h, None if view_table is None
                      else _headline_per_bin(view_table, view_velocity_test))


def _headline_per_bin(table, velocity_test: dict | None = None) -> dict:
    t = table[table["metric"] == "bin_auroc"]
    # the table's bins in order: the paper's seven, or those a recording's range needed
    labels = list(dict.fromkeys(t["bin"])) or list(evaluate.BIN_LABELS)
    per_bin = {}
    for mdl in dict.fromkeys(t["model"]):
        per_bin[mdl] = {}
        for fs in dict.fromkeys(t.loc[t["model"] == mdl, "feature_set"]):
            rows = t[(t["model"] == mdl) & (t["feature_set"] == fs)].set_index("bin")
            per_bin[mdl][fs] = [_finite(rows["value"].get(b)) if b in rows.index else None
                                for b in labels]
    mean = _grid(table, "mean_bin_auroc")
    best = evaluate.best_configuration(table, "mean_bin_auroc")
    m, f = paper.PAPER_CHOICE
    return {"bins": labels, "per_bin_auroc": per_bin, "per_bin_mean": mean,
            "per_bin_mean_ci": _grid_ci(table, "mean_bin_auroc"), "best": list(best),
            "velocity_test": velocity_test or {},
            "summary": {f"mean per-bin AUROC {m.upper()} {f}": (mean.get(m) or {}).get(f),
                        "best configuration": (f"{best[0].upper()} {best[1]} "
                                               f"({(mean.get(best[0]) or {}).get(best[1]):.3f})"
                                               if best[0] is not None else
                                               "none (no configuration has a value)"),
                        "LC on f1 (near 0.5 expected)": (mean.get("lc") or {}).get("f1")}}


def _finite(v):
    v = float(v)
    return v if v == v else None          # an empty bin (NaN) is "no value"


def _curve_points(sm, step: float = 0.05) -> dict:
    c = sm.grid(step)
    return {"thresholds": c["threshold"].tolist(), "recall": c["tpr"].tolist(),
            "precision": c["precision"].tolist(), "fpr": c["fpr"].tolist(),
            "mean_advance_s": c["advance_time_s"].tolist(),
            "mean_advance_m": c["advance_distance_m"].tolist()}


def headline_sequence(sm, ci: dict | None = None, prefix: str = "") -> dict:
    """Sequence-level headline (04-sequence-level; 06 with ``prefix='transfer_'``) from
    :class:`intent.evaluate.SequenceMetrics` and a :func:`intent.evaluate.bootstrap_ci`."""
    r1 = sm.recall1 or {}
    at = sm.at(paper.TRANSFER_THRESHOLD)
    h = {"sequence_auroc": sm.auroc, "sequence_auroc_ci": [ci["low"], ci["high"]] if ci else None,
         "sequence_average_precision": sm.average_precision,
         "n_positive": sm.n_positive, "n_negative": sm.n_negative,
         "recall1_threshold": sm.recall1_threshold,
         "precision_at_recall1": r1.get("precision"), "fpr_at_recall1": r1.get("fpr"),
         "advance_s_at_recall1": r1.get("advance_time_s"),
         "advance_m_at_recall1": r1.get("advance_distance_m"),
         "at_paper_threshold": {"threshold": at.get("threshold"), "recall": at.get("tpr"),
                                "precision": at.get("precision"),
                                "advance_s": at.get("advance_time_s")},
         **_curve_points(sm)}
    if prefix:
        h = {(prefix + k if not k.startswith(prefix) else k): v for k, v in h.items()}
        h[prefix + "auroc"] = h.pop(prefix + "sequence_auroc")
    return h


def headline_sequence_level(sm, ci: dict | None = None, study: dict | None = None,
                            anchoring: dict | None = None, meeting: dict | None = None) -> dict:
    """Headline of 04-sequence-level; ``study`` is the headline of
    :func:`intent.study.sequence_study` (controls, operating point); ``anchoring`` that of
    :func:`intent.study.anchoring_comparison`; ``meeting`` the measurement of
    :func:`intent.study.meeting.measure` (its records under ``anticipation``)."""
    study = {**(study or {}), **({"anchoring": anchoring} if anchoring else {})}
    if ci is None and study and study.get("auroc_ci"):
        ci = {"low": study["auroc_ci"][0], "high": study["auroc_ci"][1]}
    h = headline_sequence(sm, ci)
    if study:
        h["controls"] = study.get("controls") or {}
        h["operating"] = study.get("operating") or {}
        h["grouping"] = study.get("grouping")
        # the anticipation view beside the paper's protocol (intent.evaluate.anticipation)
        for k in ("model_label", "extra", "lead_time", "anticipation_rule",
                  "anticipation_view", "anchoring"):
            if k in study:
                h[k] = study[k]
    _add_meeting(h, [meeting] if meeting else [], h.get("model_label") or "lstm_f5")
    if meeting and isinstance(h.get("anticipation_view"), dict):
        h["anticipation_view"] = matched_view(h["anticipation_view"], meeting["records"],
                                              h.get("model_label") or "lstm_f5")
    h["summary"] = {"sequence AUROC": sm.auroc,
                    "recall 1 at threshold": sm.recall1_threshold,
                    "precision there": h["precision_at_recall1"],
                    "mean advance there (s)": h["advance_s_at_recall1"]}
    return h


def headline_ssl(tab, controls: dict | None = None) -> dict:
    """Headline of 05-ssl-days from :func:`intent.evaluate.ssl_days` (and
    :func:`intent.study.ssl_controls`)."""
    s = evaluate.ssl_summary(tab)
    h = {"days": [int(d) for d in s.index], "median_by_day": s["median"].tolist(),
         "q1_by_day": s["q1"].tolist(), "q3_by_day": s["q3"].tolist(),
         "n_train_sequences": s["n_train_sequences"].tolist(), "n_runs": int(tab["run"].nunique()),
         "model": tab.attrs.get("model"), "feature_set": tab.attrs.get("feature_set"),
         "controls": {k: {"median_by_day": v["median_by_day"]}
                      for k, v in (controls or {}).items()}}
    if "auroc_matched" in tab:
        from .before_arrival import VIEW_METRIC
        v = evaluate.ssl_summary(tab, VIEW_METRIC)
        h["anticipation_view"] = {
            "days": h["days"], "median_by_day": v["median"].tolist(),
            "q1_by_day": v["q1"].tolist(), "q3_by_day": v["q3"].tolist(),
            "n_train_sequences": h["n_train_sequences"], "n_runs": h["n_runs"],
            "controls": {k: {"median_by_day": c["median_by_day_anticipation"]}
                         for k, c in (controls or {}).items()
                         if "median_by_day_anticipation" in c},
            "zero_by_construction": [], "view": "anticipation", "metric": VIEW_METRIC,
            "horizon_s": evaluate.SSL_HORIZON_S}
    med = h["median_by_day"]
    h["summary"] = {"median AUROC day 1": med[1] if len(med) > 1 else None,
                    f"median AUROC day {h['days'][-1]}": med[-1], "runs": h["n_runs"]}
    return h


#: the predictors of the matched before-arrival view a sequence-level claim reads beside the
#: model: the model on distance alone and the six anticipation controls
MATCHED_VIEW_CONTROLS = ("lstm_f1",) + ANTICIPATION_CONTROLS


def matched_view(view: dict, records: list, model: str, *, place: str | None = None,
                 auroc_key: str = "sequence_auroc", controls_key: str = "controls",
                 horizon_s: float = 0.0) -> dict:
    """The before-arrival view a sequence-level claim reads, on the robot's measurement:
    ``view`` with ``auroc_key`` (and ``auroc_key + "_ci"``) the matched AUROC of ``model`` at
    ``horizon_s`` (windows of fixed length, chance 0.5: :func:`intent.evaluate.amoc.
    matched_auroc`) and ``controls_key`` the same figure of :data:`MATCHED_VIEW_CONTROLS`
    (``records``: the anticipation records; ``place``: only that place's); the other
    controls keep their other figures with no AUROC. A record with too few interacting
    people (``enough`` False) gives None: no verdict. The cut view's own numbers stay under
    ``cut_view``."""
    at = {r["predictor"]: r for r in records if r["horizon_s"] == horizon_s
          and (place is None or r["place"] == place)}

    def fig(name):
        r = at.get(name)
        ok = r is not None and r.get("enough")
        return (r["auroc_matched"] if ok else None), (r.get("auroc_ci") if ok else None)

    v, ci = fig(model)
    # the controls' other figures (threshold curves, operating points) stay; their AUROC is
    # the matched one, or None where the measurement has no such predictor
    old = view.get(controls_key) or {}
    controls = {n: {**b, "auroc": None, "sequence_auroc": None, "sequence_auroc_ci": None}
                for n, b in old.items() if isinstance(b, dict)}
    for name in MATCHED_VIEW_CONTROLS:
        if name in at:
            cv, cci = fig(name)
            controls[name] = {**controls.get(name, {}), "auroc": cv, "sequence_auroc": cv,
                              "sequence_auroc_ci": cci}
    cut = {k: view.get(k) for k in (auroc_key, f"{auroc_key}_ci", controls_key) if k in view}
    return {**view, auroc_key: v, f"{auroc_key}_ci": ci, controls_key: controls,
            "metric": "auroc_matched", "horizon_s": float(horizon_s), "cut_view": cut}


def _add_meeting(h: dict, measurements: list, model: str) -> None:
    """``h["anticipation"]``: the records of every measurement (anticipation as a robot meets
    people, :mod:`intent.study.meeting`); ``h["anticipation_summary"]``: per place, ``model``
    at 2 s beside random and the best training-free control."""
    from . import meeting as _meeting
    if not measurements:
        return
    h["anticipation"] = [r for m in measurements for r in m["records"]]
    h["anticipation_summary"] = {m["place"]: _meeting.summary(m["records"], model)
                                 for m in measurements}


def headline_robot(waiter_table, transfer_result, ci: dict | None = None,
                   study: dict | None = None, anchoring: dict | None = None,
                   meetings: list | None = None) -> dict:
    """Headline of 06-robot-scenarios from :func:`intent.evaluate.waiter_days` and
    :func:`intent.evaluate.transfer` (and the control blocks of
    :func:`intent.study.robot_study`; ``anchoring``: the transfer's
    :func:`intent.study.anchoring_comparison`)."""
    study = {**(study or {}), **({"anchoring": anchoring} if anchoring else {})}
    if ci is None and study and study.get("transfer_auroc_ci"):
        ci = {"low": study["transfer_auroc_ci"][0], "high": study["transfer_auroc_ci"][1]}
    w = {int(r.day): float(r.pooled_auroc) for r in waiter_table.itertuples()}
    h = {"waiter_auroc_by_day": w,
         "waiter_mean_bin_auroc_by_day": {int(r.day): float(r.mean_bin_auroc)
                                          for r in waiter_table.itertuples()}}
    h.update(headline_sequence(transfer_result.sequence, ci, prefix="transfer_"))
    h["transfer_pooled_auroc"] = transfer_result.pooled_auroc
    h["transfer_at_threshold"] = transfer_result.at_threshold
    h["transfer_auroc_ci"] = h.get("transfer_sequence_auroc_ci")
    for k in ("waiter_controls", "waiter_sequence", "waiter_auroc_ci_by_day",
              "transfer_controls", "transfer_sequence", "transfer_operating",
              "lead_time", "anticipation_rule", "anticipation_view", "anchoring"):
        if study and k in study:
            h[k] = study[k]
    _add_meeting(h, meetings or [], "lstm_f5")
    info = [m for m in meetings or [] if m["place"] == "info"]
    if info and isinstance(h.get("anticipation_view"), dict):
        h["anticipation_view"] = matched_view(h["anticipation_view"], info[0]["records"],
                                              "lstm_f5", auroc_key="transfer_auroc",
                                              controls_key="transfer_controls")
    last = max(w)
    at = transfer_result.at_threshold or {}
    h["summary"] = {f"waiter AUROC day {last}": w[last],
                    "transfer sequence AUROC": h["transfer_auroc"],
                    f"recall / precision at {transfer_result.threshold:g}":
                        f"{at.get('tpr', float('nan')):.2f} / {at.get('precision', float('nan')):.2f}",
                    "advance there (s)": at.get("advance_time_s")}
    return h
