"""The self-labels checked (report 01): their precision and recall against the simulator's
ground truth beside two control labellers, and how label noise (people standing near the
machine, close-range ID switches) moves the results."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..config import INTERACTION_RADIUS_M
from ..dataset import attach_person, label_simulation
from ..label import label_by_distance
from ..simulate import CoffeeWorld, TrackerNoise, simulate


def _precision_recall(ag: dict) -> dict:
    """Precision and recall (None when undefined) and the number labelled positive, from the
    confusion counts of :meth:`intent.Simulation.agreement`."""
    tp, fp, fn = ag["true_positive"], ag["false_positive"], ag["false_negative"]
    return {"precision": tp / (tp + fp) if tp + fp else None,
            "recall": tp / (tp + fn) if tp + fn else None, "n_positive": int(tp + fp)}


def label_quality(data, *, seed: int = 0, radius_m: float = INTERACTION_RADIUS_M) -> dict:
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


__all__ = ["label_quality", "label_quality_table", "label_noise_sensitivity", "NEAR_MACHINE_WORLD", "CLOSE_SWITCH_RATE_HZ"]
