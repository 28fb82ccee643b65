"""What the notebooks compute beyond one model's metrics: the controls beside every result,
the folds by person beside the paper's folds, the self-labels against the truth (the robot
scenarios are in :mod:`intent.study.robots`).

Every function here runs the evaluation protocol of :mod:`intent.evaluate` (same folds, same
cache) on the study's model *and* on the :data:`intent.evaluate.CONTROLS`, so that each claim
in :mod:`intent.study.claims` can be checked against numbers that could have produced it by accident.
Results are plain dicts (the notebooks' headline JSON) or DataFrames (their tables).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..dataset import attach_person, label_simulation
from ..label import label_by_distance, label_by_events
from ..simulate import CoffeeWorld, TrackerNoise, simulate
from .claims import EQUIVALENCE_MARGIN, OPERATING_RECALL



def operating_point(sm: ev.SequenceMetrics, recall: float = OPERATING_RECALL) -> dict:
    """The curve row at the operating threshold: the highest grid threshold whose sequence
    recall is at least ``recall`` (chosen on these predictions: an in-sample choice, stated
    as such in the reports)."""
    row = sm.at_recall(recall)
    if row:
        row["rule"] = f"highest threshold with sequence recall >= {recall}"
    return row


def sequence_block(pred: pd.DataFrame, sequences: pd.DataFrame, *, n_boot: int, seed: int,
                   threshold: float | None = None) -> tuple[ev.SequenceMetrics, dict]:
    """Sequence metrics of ``pred`` and their headline dict: ``auroc, auroc_ci, operating``,
    the curve at every 0.05 (``thresholds, mean_advance_s, recall, precision``),
    ``recall1`` (the curve at the highest grid threshold with recall 1), ``degenerate`` (why
    the sequence scores cannot rank sequences, or None:
    :func:`intent.evaluate.controls.sequence_score_degeneracy`) and, with ``threshold``,
    ``at_threshold`` (the curve at that exact threshold)."""
    sm = ev.sequence_metrics(pred, sequences)
    ci = ev.bootstrap_ci(pred, "sequence_auroc", n_boot=n_boot, seed=seed) if n_boot else None
    g = sm.grid(0.05)
    out = {"auroc": sm.auroc, "sequence_auroc": sm.auroc,
           "auroc_ci": [ci["low"], ci["high"]] if ci else None,
           "operating": operating_point(sm),
           "thresholds": g["threshold"].tolist(),
           "mean_advance_s": g["advance_time_s"].tolist(),
           "recall": g["tpr"].tolist(), "precision": g["precision"].tolist(),
           "degenerate": ev.controls.sequence_score_degeneracy(pred),
           # the highest grid threshold where recall first reaches 1, and the curve there
           "recall1": ({"threshold": float(sm.recall1_threshold), **sm.recall1}
                       if sm.recall1 else None)}
    out["sequence_auroc_ci"] = out["auroc_ci"]
    if threshold is not None:
        out["at_threshold"] = ev.sequence_metrics(pred, sequences, [threshold]).curve.iloc[0] \
            .to_dict()
    return sm, out


def control_predictions(data, *, n_folds: int, seed: int, by: str = "auto") -> dict:
    """Out-of-fold predictions of every :data:`intent.evaluate.CONTROLS` (cached fits)."""
    return {name: ev.cross_val_predict_sequences(m, data, fs, n_folds=n_folds, seed=seed, by=by)
            for name, (m, fs) in ev.CONTROLS.items()}


#: the SSL days' metric as the robot meets people (a column of intent.evaluate.ssl_days: the
#: matched AUROC 2 s before arrival, chance 0.5)
VIEW_METRIC = "auroc_matched"

#: the controls that know only "already there" (zero before arrival by construction)
PRESENCE_CONTROLS = ev.controls.PRESENCE_CONTROLS


def anticipation_study(preds: dict, sequences: pd.DataFrame, thresholds: dict) -> dict:
    """The anticipation view (:mod:`intent.evaluate.anticipation`) of every configuration of
    ``preds`` (name -> predictions frame): ``anticipation`` (name -> the view's reading at
    lead 0: sequence AUROC, recall at its ``thresholds`` entry, counts) and ``lead_time`` (the
    records of :func:`intent.evaluate.lead_time_curve`). The presence controls carry
    ``zero_by_construction``: before arrival their cue is 0, so they rank nothing there."""
    lead = ev.lead_time_curve(preds, sequences, thresholds=thresholds)
    for r in lead:
        r["zero_by_construction"] = r["config"] in PRESENCE_CONTROLS
    at0 = {r["config"]: r for r in lead if r["lead_s"] == 0}
    return {"anticipation": at0, "lead_time": lead,
            "anticipation_rule": ("arrival = the first sample within 1 m (for a positive at the "
                                  "latest its interaction); a sequence is scored on its samples "
                                  "before arrival - h (a negative that never comes within 1 m on "
                                  "all of them); sequences with no such sample are left out and "
                                  "counted; recall at each configuration's operating threshold")}


def sequence_level_configs(preds: dict) -> dict:
    """``preds`` without the controls refused at sequence level (those not in
    :data:`intent.evaluate.controls.SEQUENCE_CONTROLS`, e.g. the learnt-sign time)."""
    return {n: p for n, p in preds.items() if n not in ev.CONTROLS or n in ev.SEQUENCE_CONTROLS}


def anticipation_ablation(preds: dict, data, *, n_boot: int, seed: int, bins=None):
    """The ablation table (:func:`intent.evaluate.run_feature_ablation`'s columns) on the
    anticipation view: every (model, feature set) of ``preds`` scored only on the samples
    before the person's arrival within 1 m, both classes; the presence controls left out (zero
    there by construction). ``data``: the LabelledData of ``preds``; ``bins`` in metres."""
    return ev.anticipation_metrics(preds, data, n_boot=n_boot, seed=seed, bins=bins,
                                   exclude=PRESENCE_CONTROLS)


def view_blocks(preds: dict, sequences: pd.DataFrame, *, n_boot: int = 0, seed: int = 0,
                lead_s: float = 0.0, threshold: float | None = None) -> dict:
    """:func:`sequence_block` of every predictions frame of ``preds`` (name -> frame) cut to its
    anticipation view at ``lead_s`` (s before arrival): the same fields (AUROC of the view's
    maxima, operating point, the curve; ``advance_before_entry_s`` is the advance to arrival),
    the view's counts, ``n_boot`` replicates for the first name only. The presence controls
    are left out (zero before arrival by construction)."""
    out = {}
    for i, (name, p) in enumerate(preds.items()):
        if name in PRESENCE_CONTROLS:
            continue
        view, counts = ev.anticipation_view(p, sequences, lead_s=lead_s)
        out[name] = {**sequence_block(view, sequences, n_boot=n_boot if i == 0 else 0, seed=seed,
                                      threshold=threshold)[1], **counts}
    return out


def best_of(preds: dict) -> tuple:
    """The key of ``preds`` ((model, feature set) -> predictions) with the highest mean
    per-bin AUROC, the study's "best configuration" (as :func:`intent.evaluate.best_configuration`
    picks it from the ablation table)."""
    scores = {k: ev.mean_bin_auroc(p) for k, p in preds.items()}
    scores = {k: v for k, v in scores.items() if np.isfinite(v)}
    return max(scores, key=scores.get)


def sequence_study(data, model, feature_set: str, *, n_folds: int, seed: int, n_boot: int,
                   label: str | None = None, extra: dict | None = None):
    """The sequence-level experiment (sec. 4.1.2) for ``model`` on ``feature_set`` and for the
    controls, on the same folds, and the anticipation view of each (``label``: the model's
    name there, default ``<model>_<feature set>``; ``extra``: name -> more predictions frames
    shown beside it, e.g. the best configuration and the model on distance alone). Returns
    ``(pred, sm, headline, control_metrics)``:
    ``headline['controls']`` holds the sequence blocks of every
    :data:`intent.evaluate.CONTROLS` and ``control_metrics`` their :class:`intent.evaluate.SequenceMetrics`
    (for the ROC plot: the sequence-level controls,
    :data:`intent.evaluate.controls.SEQUENCE_CONTROLS`)."""
    pred = ev.cross_val_predict_sequences(model, data, feature_set, n_folds=n_folds, seed=seed)
    sm, h = sequence_block(pred, data.sequences, n_boot=n_boot, seed=seed)
    cpreds = control_predictions(data, n_folds=n_folds, seed=seed)
    blocks = {name: sequence_block(p, data.sequences, n_boot=n_boot, seed=seed)
              for name, p in cpreds.items()}
    h["controls"] = {name: b[1] for name, b in blocks.items()}
    h["grouping"] = pred.attrs.get("grouping")
    label = label or f"{pred.attrs.get('model', 'model')}_{feature_set}"
    views = {label: pred, **(extra or {}),
             **{n: cpreds[n] for n in ev.SEQUENCE_CONTROLS if n in cpreds}}
    ops = {label: h["operating"], **{n: b[1]["operating"] for n, b in blocks.items()}}
    for name, p in (extra or {}).items():
        h.setdefault("extra", {})[name] = sequence_block(p, data.sequences, n_boot=0,
                                                         seed=seed)[1]
        ops[name] = h["extra"][name]["operating"]
    thresholds = {n: (o or {}).get("threshold") for n, o in ops.items()}
    h.update(anticipation_study(views, data.sequences, thresholds), model_label=label)
    # the same headline on the anticipation view (the claims judge each claim on both)
    vb = view_blocks(views, data.sequences, n_boot=n_boot, seed=seed)
    mv = vb.pop(label)
    h["anticipation_view"] = {
        **mv, "controls": {n: b for n, b in vb.items() if n not in (extra or {}) or
                           n.endswith("_f1")},
        "model_label": label, "zero_by_construction": list(PRESENCE_CONTROLS),
        "view": "anticipation"}
    return pred, sm, h, {name: blocks[name][0] for name in ev.SEQUENCE_CONTROLS if name in blocks}


def controls_sequence_table(headline: dict) -> pd.DataFrame:
    """The model and its controls side by side at sequence level: AUROC with its interval,
    and recall / precision / advance at the operating threshold."""
    rows = {"model": headline, **(headline.get("controls") or {})}
    out = {}
    for name, h in rows.items():
        op = h.get("operating") or {}
        ci = h.get("auroc_ci")
        out[name] = {"sequence AUROC": h.get("auroc"),
                     "95% CI": f"{ci[0]:.3f}-{ci[1]:.3f}" if ci else "-",
                     "operating threshold": op.get("threshold"), "recall": op.get("tpr"),
                     "precision": op.get("precision"), "advance (s)": op.get("advance_time_s"),
                     "advance before entering 1 m (s)": op.get("advance_before_entry_s"),
                     "share decided before entering 1 m": op.get("share_before_entry"),
                     "distance at the decision (m)": op.get("advance_distance_m"),
                     "refused at sequence level": h.get("degenerate") or ""}
    return pd.DataFrame(out).T.map(lambda v: round(v, 3) if isinstance(v, float) else v)


def anticipation_table(headline: dict, leads=(0.0, 3.0), *,
                       scenario: str | None = None) -> pd.DataFrame:
    """The anticipation view beside the paper's protocol, one row per configuration: the
    paper's sequence AUROC and recall at the operating threshold, then the view's at each of
    ``leads`` (s before arrival) with its positives; presence controls marked as zero by
    construction. ``headline``: :func:`sequence_study`'s (04), or :func:`robot_study`'s with
    ``scenario`` ``"waiter"`` or ``"transfer"`` (06)."""
    if scenario is None:
        paper_view = {headline.get("model_label", "model"): headline,
                      **(headline.get("extra") or {}), **(headline.get("controls") or {})}
    else:
        paper_view = headline[f"{scenario}_sequence"]
    recs = {(r["config"], r["lead_s"]): r for r in headline.get("lead_time") or []
            if scenario is None or r.get("scenario") == scenario}
    rows = {}
    for name, h in paper_view.items():
        op = h.get("operating") or {}
        row = {"paper's protocol: sequence AUROC": h.get("auroc"),
               "recall at the operating threshold": op.get("tpr"),
               "operating threshold": op.get("threshold")}
        for lead in leads:
            r = recs.get((name, float(lead)))
            if r is None:
                continue
            tag = f"{lead:g} s before arrival"
            note = " (zero by construction)" if r.get("zero_by_construction") else \
                ("" if r["enough"] else f" (only {r['n_positive']} positives)")
            row[f"{tag}: sequence AUROC"] = r["auroc"]
            row[f"{tag}: recall"] = r["recall"]
            row[f"{tag}: positives (left out)"] = \
                f"{r['n_positive']} ({r['n_positive_left_out']}){note}"
        rows[name.replace("_", " ")] = row
    return pd.DataFrame(rows).T.map(lambda v: round(v, 3) if isinstance(v, float) else v)


def grouping_comparison(data, configs, *, n_folds: int, seed: int) -> pd.DataFrame:
    """Folds by sequence (the paper) against folds by person, for a few (model, feature set)
    configurations: pooled and mean per-bin AUROC under each, and the change. Empty when
    the data do not know who is who."""
    if ev.resolve_grouping(data, n_folds, "auto") != "person":
        return pd.DataFrame({"note": ["the data hold no person column (or fewer persons than "
                                      "folds): folds are by sequence only"]})
    rows = []
    for model, fs, label in configs:
        vals = {}
        for by in ("sequence", "person"):
            p = ev.cross_val_predict_sequences(model, data, fs, n_folds=n_folds, seed=seed,
                                               by=by)
            vals[by] = (ev.pooled_auroc(p), ev.mean_bin_auroc(p))
        rows.append({"configuration": label,
                     "pooled, folds by sequence": vals["sequence"][0],
                     "pooled, folds by person": vals["person"][0],
                     "mean per-bin, folds by sequence": vals["sequence"][1],
                     "mean per-bin, folds by person": vals["person"][1],
                     "change of mean per-bin": vals["person"][1] - vals["sequence"][1]})
    return pd.DataFrame(rows).set_index("configuration").round(3)


def velocity_tests(preds: dict, *, n_boot: int, seed: int,
                   equivalence_margin: float = EQUIVALENCE_MARGIN) -> dict:
    """Paired bootstraps of f6 - f5 (mean per-bin AUROC) for the LSTM (the paper: no benefit)
    and for the MLP (the positive control: without history, velocity is new information),
    with the two one-sided tests of equivalence within ``equivalence_margin`` (AUROC)."""
    out = {}
    for m in ("lstm", "mlp"):
        if (m, "f6") in preds and (m, "f5") in preds:
            out[m] = ev.paired_bootstrap_test(preds[(m, "f6")], preds[(m, "f5")],
                                              "mean_bin_auroc", n_boot=max(n_boot, 50),
                                              seed=seed, equivalence_margin=equivalence_margin)
    return out


def ssl_controls(data, *, n_days: int, n_runs: int, seed: int, bins=ev.PAPER_BINS) -> dict:
    """The SSL-over-days protocol (:func:`intent.evaluate.ssl_days`, distance ``bins`` in
    metres) on the sample-level controls (:data:`intent.evaluate.controls.SAMPLE_CONTROLS`):
    ``{name: {median_by_day, median_by_day_anticipation, table}}`` (the second as the robot
    meets people: :data:`VIEW_METRIC`)."""
    out = {}
    for name in ev.controls.SAMPLE_CONTROLS:
        m, fs = ev.CONTROLS[name]
        tab = ev.ssl_days(data, m, fs, n_days=n_days, n_runs=n_runs, seed=seed, bins=bins)
        out[name] = {"median_by_day": ev.ssl_summary(tab)["median"].tolist(),
                     "median_by_day_anticipation": ev.ssl_summary(
                         tab, VIEW_METRIC)["median"].tolist(), "table": tab}
    return out


def _precision_recall(ag: dict) -> dict:
    """Precision and recall (None when undefined) and the number labelled positive, from the
    confusion counts of :meth:`intent.Simulation.agreement`."""
    tp, fp, fn = ag["true_positive"], ag["false_positive"], ag["false_negative"]
    return {"precision": tp / (tp + fp) if tp + fp else None,
            "recall": tp / (tp + fn) if tp + fn else None, "n_positive": int(tp + fp)}


def label_quality(data, *, seed: int = 0, radius_m: float = 1.0) -> dict:
    """Precision and recall of the self-labels against the simulator's ground truth, and of
    two control labellers: any approach within ``radius_m`` (no 5 s stay), and random labels
    at the same positive rate. Empty without ground truth (a recording)."""
    sim = getattr(data, "simulation", None)
    if sim is None or not hasattr(sim, "agreement"):
        return {}

    pr = _precision_recall
    out = {"heuristic": pr(sim.agreement(data.labelled))}
    if data.labelled.report.get("labeller", "").startswith("distance"):
        seg = data.segments()
        reach = label_by_distance(seg, radius_m=radius_m, dwell_s=1.0 / data.labelled.rate_hz)
        out["reach_1m"] = pr(sim.agreement(reach))
    lab = data.labelled
    rnd = lab.sequences.copy()
    rate = float(rnd["label"].mean())
    rnd["label"] = (np.random.default_rng(seed).uniform(size=len(rnd)) < rate).astype(int)
    out["random"] = pr(sim.agreement(type(lab)(lab.samples, rnd, lab.report, lab.rate_hz)))
    return out


def label_quality_table(q: dict) -> pd.DataFrame:
    """:func:`label_quality` as a table (one row per labeller)."""
    if not q:
        return pd.DataFrame({"note": ["no ground truth (a recording): the self-labels cannot be "
                                      "checked"]})
    names = {"heuristic": "the paper's heuristic (1 m for 5 s)",
             "reach_1m": "control: any approach within 1 m",
             "random": "control: random labels, same positive rate"}
    return pd.DataFrame({names.get(k, k): v for k, v in q.items()}).T.round(3)


def length_cue(data, *, n_folds: int, seed: int) -> pd.DataFrame:
    """Time since the sequence began, used alone as the score (logistic regression, folds by
    sequence), with positive sequences cut to their window as in the paper (``drop``) and fed
    from their real start (``history``, the default): pooled, mean per-bin and sequence AUROC.
    The first reading hands the classifier a length cue; the second removes it."""
    seg = data.segments()
    rows = {}
    for mode in ("drop", "history"):
        if data.labelled.report.get("labeller", "").startswith("events"):
            if data.events is None:
                return pd.DataFrame({"note": ["labels come from events the data do not carry"]})
            lab = label_by_events(seg, data.events, early_positive=mode)
        else:
            lab = label_by_distance(seg, early_positive=mode)
        p = ev.cross_val_predict_sequences("lc", lab, "c_time", n_folds=n_folds, seed=seed,
                                           by="sequence")
        rows[f"positives {'cut to the window' if mode == 'drop' else 'from their real start'}"
             f" ({mode})"] = {"pooled AUROC": ev.pooled_auroc(p),
                              "mean per-bin AUROC": ev.mean_bin_auroc(p),
                              "sequence AUROC": ev.sequence_metrics(p, lab.sequences).auroc}
    return pd.DataFrame(rows).T.round(3)


#: label-noise sensitivity: a coffee world whose non-users stand near the machine (inside the
#: self-label heuristic's 1 m) and the tracker with close-range ID switches on, beside the defaults
NEAR_MACHINE_WORLD = dict(mingle_d=(0.65, 1.5), mingle_brush_fraction=0.0, chat_min_d=0.75,
                          companion_d=(0.75, 1.3))
CLOSE_SWITCH_RATE_HZ = 0.05


def _sensitivity_row(setting: str, seed: int, n_sequences: int, n_folds: int, lstm,
                     mlp="mlp") -> dict:
    world = CoffeeWorld(**NEAR_MACHINE_WORLD) if setting != "default" else None
    noise = TrackerNoise(close_switch_rate_hz=CLOSE_SWITCH_RATE_HZ) \
        if setting != "default" else None
    sim = simulate("coffee", seed=seed, n_sequences=n_sequences, world=world, noise=noise)
    data = attach_person(label_simulation(sim), sim.truth.set_index("track_id")["person_id"])
    q = _precision_recall(sim.agreement(data))
    row = {"setting": setting, "sequences": len(data.sequences),
           "labelled positive": q["n_positive"],
           "self-label precision": np.nan if q["precision"] is None else q["precision"],
           "self-label recall": np.nan if q["recall"] is None else q["recall"]}
    static = {}
    for m, model in (("lc", "lc"), ("rf", "rf"), ("mlp", mlp)):
        p = ev.cross_val_predict_sequences(model, data, "f5", n_folds=n_folds, seed=seed)
        static[m] = (ev.mean_bin_auroc(p), ev.pooled_auroc(p))
    best = max(static, key=lambda m: static[m][0])
    p = ev.cross_val_predict_sequences(lstm, data, "f5", n_folds=n_folds, seed=seed)
    row.update({"LSTM f5 pooled AUROC": ev.pooled_auroc(p),
                "LSTM f5 mean per-bin AUROC": ev.mean_bin_auroc(p),
                "best static model (f5)": best.upper(),
                "its pooled AUROC": static[best][1], "its mean per-bin AUROC": static[best][0]})
    return row


def label_noise_sensitivity(data, *, seed: int, n_sequences: int, n_folds: int,
                            lstm="lstm", mlp="mlp") -> pd.DataFrame:
    """How label noise moves the results: coffee self-label precision and recall against the
    truth, and the pooled and mean per-bin AUROC of the LSTM on f5 and of the best static model
    on f5, at the default simulator settings and with mingling near the machine
    (:data:`NEAR_MACHINE_WORLD`: minglers, chatters and companions from 0.65-0.75 m) and
    close-range ID switches (:data:`CLOSE_SWITCH_RATE_HZ`) turned on. ``n_sequences`` coffee
    sequences each; the fits are cached like the rest of the protocol; ``lstm``, ``mlp``: the
    run's (``run.model``). Only for the simulated coffee scenario (``data``): elsewhere the
    table says so."""
    if not (getattr(data, "simulated", False) and getattr(data, "spec", "") == "coffee"):
        return pd.DataFrame({"note": ["the label-noise sensitivity simulates the coffee "
                                      "scenario: shown for DATA='coffee' only"]})
    rows = [_sensitivity_row(s, seed, n_sequences, n_folds, lstm, mlp)
            for s in ("default", "mingling near the machine + close ID switches")]
    return pd.DataFrame(rows).set_index("setting").T.map(
        lambda v: round(v, 3) if isinstance(v, float) else v)


__all__ = ["operating_point", "sequence_block", "control_predictions", "sequence_study",
           "anticipation_study", "anticipation_table", "best_of", "PRESENCE_CONTROLS",
           "controls_sequence_table", "grouping_comparison", "velocity_tests", "ssl_controls",
           "length_cue", "label_noise_sensitivity",
           "label_quality", "label_quality_table"]
