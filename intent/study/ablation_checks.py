"""Checks beside the feature ablation (reports 02-03): the best configuration, folds by person
against the paper's folds by sequence, the velocity tests of f6 against f5, and the track's
length alone as a score (the length cue the paper's window hands a classifier)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..label import label_by_distance, label_by_events
from .claims import EQUIVALENCE_MARGIN


def best_of(preds: dict) -> tuple:
    """The key of ``preds`` ((model, feature set) -> predictions) with the highest mean
    per-bin AUROC, the study's "best configuration" (as :func:`intent.evaluate.best_configuration`
    picks it from the ablation table)."""
    scores = {k: ev.mean_bin_auroc(p) for k, p in preds.items()}
    scores = {k: v for k, v in scores.items() if np.isfinite(v)}
    return max(scores, key=scores.get)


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


__all__ = ["best_of", "grouping_comparison", "velocity_tests", "length_cue"]
