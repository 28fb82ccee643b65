"""Anticipation as a robot meets people on the real places (report 08): each place's recording
segmented within its *visible radius* (:attr:`intent.places.Place.visible_radius_m`, 8 m by
default: the area the robot would see), so a person is followed from where they first come
that close, not from the paper's 4 m social radius, which caps the lead.

The labels follow the place's own rule on the same tracks (a door: the track ends within 1 m;
a stand: the 1 m / 5 s stay), so the same people interact as in the paper's protocol; a
person is a track of a recording (``person`` = ``recording/track_id``: folds and bootstrap
resample people). The paper's models are trained on this segmentation (out of fold, by person:
``in_place``) and on the other places' (``transfer``), beside the six controls of
:mod:`intent.evaluate.forecasts`; the records are those of :func:`intent.study.meeting.measure`.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from .. import evaluate as ev
from .. import places as _places
from ..config import QUICK_PLACE_SEQUENCES
from ..evaluate import amoc
from . import meeting
from .data import StudyData
from .realdata import place_data

#: the paper's models read on the visible-radius segmentation: (model, feature set); position
#: only data support f1 (distance) and f3 (position)
MODELS = ("lc", "rf", "mlp", "lstm")
FEATURE_SETS = ("f1", "f3")
#: the transferred models (trained on another place's visible-radius segmentation)
TRANSFER_MODELS = (("lstm", "f3"), ("mlp", "f3"), ("lc", "f3"))


def visible_data(name, *, data_dir=None, max_sequences: int | None = None,
                 rate_hz: float = 10.0) -> tuple[StudyData, dict]:
    """The place's recording segmented within its visible radius and labelled by its rule
    (:func:`intent.study.realdata.place_data`), with a ``person`` column (recording/track)."""
    place = _places.get_place(name)
    with _places.quiet_loads():
        sd, info = place_data(place, rate_hz, data_dir=data_dir, max_sequences=max_sequences,
                              segment_radius_m=place.visible_radius_m)
    for df in (sd.labelled.samples, sd.labelled.sequences):
        df["person"] = df["recording"].astype(str) + "/" + df["track_id"].astype(str)
    return replace(sd, name=f"{sd.name} (visible {place.visible_radius_m:g} m)"), info


def unseen_share(tracks: pd.DataFrame, radius_m: float, *, step_m: float = 0.1) -> float:
    """The share of the disc of ``radius_m`` (m) around the robot outside the convex hull of
    every annotated position of ``tracks`` (robot frame): the part of the visible area where
    the recording could not have seen anybody."""
    from scipy.spatial import ConvexHull, Delaunay

    pts = tracks[["x", "y"]].to_numpy(float)
    g = np.arange(-radius_m, radius_m + step_m / 2, step_m)
    gx, gy = np.meshgrid(g, g)
    disc = np.column_stack([gx.ravel(), gy.ravel()])
    disc = disc[np.hypot(disc[:, 0], disc[:, 1]) <= radius_m]
    hull = Delaunay(pts[ConvexHull(pts).vertices])
    return float(np.mean(hull.find_simplex(disc) < 0))


def reach_counts(lab4, lab8, horizons=amoc.HORIZONS_S,
                 window_s: float = amoc.WINDOW_S) -> pd.DataFrame:
    """Per horizon h (s), the interacting people seen at least h s before arrival
    (``detectable``) and with a whole matched window there (``in windows``), at the paper's
    social radius (``lab4``) and at the visible radius (``lab8``)."""
    rows = []
    for tag, lab in (("4 m", lab4), ("visible", lab8)):
        p = amoc.People(ev.predictions_frame(lab, np.zeros(len(lab.samples))), lab.sequences)
        for h in horizons:
            w = amoc.matched_windows(p, float(h), window_s=window_s)
            det = int(np.sum((p.label == 1) & (p.t_first <= p.t_arrival - h + 1e-6)))
            rows.append({"radius": tag, "h (s)": float(h), "detectable": det,
                         "in windows": w["n_interacting"]})
    return pd.DataFrame(rows).pivot(index="h (s)", columns="radius",
                                    values=["detectable", "in windows"])


def place_measurement(run, s, *, seed: int = 0, data_dir=None) -> dict:
    """The measurement of one studied place (``s``: its :class:`intent.study.realdata.
    PlaceStudy`) at the visible radius: ``measurement`` (in place), ``data`` (the visible
    StudyData), ``reach`` (:func:`reach_counts`), ``unseen_share`` and ``visible_radius_m``."""
    quick = bool(run.params.get("QUICK"))
    sd, info = visible_data(s.name, data_dir=data_dir,
                            max_sequences=QUICK_PLACE_SEQUENCES if quick else None)
    if info.get("subsampled"):
        run.note(f"{s.name} (visible radius): {info['subsampled']}.")
    run.add_source(sd, description=f"RECORDED data, visible radius: {sd.description}")
    preds = run.predictions(sd, list(MODELS), list(FEATURE_SETS), n_folds=run.setting("n_folds"))
    m = meeting.measure(sd.labelled, preds, place=s.name, source="real",
                        n_boot=run.setting("n_boot"), seed=seed, n_folds=run.setting("n_folds"))
    r = float(info["place"].visible_radius_m)
    return {"measurement": m, "data": sd, "visible_radius_m": r,
            "reach": reach_counts(s.data.labelled, sd.labelled),
            "unseen_share": unseen_share(info["tracks"], r)}


def transfer_measurements(run, measured: dict, pairs: list, *, seed: int = 0) -> dict:
    """For every (train, test) place pair, :data:`TRANSFER_MODELS` trained on all of the
    train place's visible-radius data and scored on the test place's, as records of the test
    place (``setting: transfer``; predictor ``model_set from train``). ``measured``: place ->
    :func:`place_measurement`. Returns test place -> measurement."""
    out = {}
    for b in dict.fromkeys(t for _, t in pairs):
        test = measured[b]["data"].labelled
        preds = {}
        for a in [a for a, t in pairs if t == b]:
            train = measured[a]["data"].labelled
            for m, fs in TRANSFER_MODELS:
                t = ev.transfer(train, test, run.model(m), fs, seed=seed)
                preds[f"{m}_{fs} from {a}"] = t.predictions
        if preds:
            out[b] = meeting.measure(test, preds, place=b, source="real", setting="transfer",
                                     n_boot=run.setting("n_boot"), seed=seed,
                                     n_folds=run.setting("n_folds"))
    return out


def records(measured: dict, transferred: dict) -> list:
    """Every record of the real places: in place (with the controls) and transferred (the
    transferred models only: their controls are the in-place ones)."""
    out = [r for v in measured.values() for r in v["measurement"]["records"]]
    for m in transferred.values():
        out += [r for r in m["records"] if r["setting"] == "transfer"]
    return out


def reach_table(measured: dict) -> pd.DataFrame:
    """Interacting people per horizon at 4 m and at the visible radius, per place, with the
    share of the visible disc that lies outside the recorded area."""
    if not measured:
        return pd.DataFrame({"note": ["no place studied"]})
    parts = []
    for name, v in measured.items():
        t = v["reach"].copy()
        t.columns = [f"{a} ({b})" for a, b in t.columns]
        t.insert(0, "place", f"{name} (visible {v['visible_radius_m']:g} m; "
                             f"{100 * v['unseen_share']:.0f}% of it unrecorded)")
        parts.append(t.reset_index())
    return pd.concat(parts, ignore_index=True).set_index(["place", "h (s)"])


def figures(measured: dict, transferred: dict) -> None:
    """Per place: the AMOC curves of the LSTM, MLP and LC on f3 (in place and transferred)
    with the six controls, and the lead distribution at 10 % false alarms."""
    from . import plots

    for name, v in measured.items():
        m = v["measurement"]
        t = transferred.get(name)
        if t is not None:      # the transferred models' curves beside the in-place ones
            m = {**m, "records": m["records"] + [r for r in t["records"]
                                                 if r["setting"] == "transfer"],
                 "curves": {**m["curves"], **{k: c for k, c in t["curves"].items()
                                              if " from " in k}},
                 "leads": {**m["leads"], **{k: c for k, c in t["leads"].items()
                                            if " from " in k}}}
        models = ["lstm_f3", "mlp_f3", "lc_f3"] + [k for k in m["curves"] if " from " in k
                                                   and k.startswith("lstm_f3")]
        plots.figure(plots.amoc_curves(m, models=models, title=f"{name}: detected people against "
                                       f"passers-by with a false alarm (visible "
                                       f"{v['visible_radius_m']:g} m)"),
                     f"{name}, segmented within {v['visible_radius_m']:g} m: AMOC at h = 0, 2, "
                     "3 s of the LSTM, MLP and LC on f3 (out of fold by person; and the LSTM "
                     "trained on another place) with the six controls; 10 % false alarms dotted.")
        plots.figure(plots.lead_distribution(m, models=models),
                     f"{name}: leads (s) of the interacting people detected at least 2 s ahead "
                     "at each predictor's 10 % false-alarm threshold; bar: median.")


def records_tables(measured: dict, transferred: dict) -> pd.DataFrame:
    """The records at h = 0, 2, 3 s of every place, in place and transferred."""
    if not measured:
        return pd.DataFrame({"note": ["no place studied"]})
    parts = []
    for name, v in measured.items():
        t = meeting.records_table(v["measurement"])
        if name in transferred:
            tt = meeting.records_table(transferred[name])
            t = pd.concat([t, tt[tt["setting"] == "transfer"]])
        parts.append(t.assign(place=name).set_index("place", append=True))
    return pd.concat(parts).reorder_levels(["place", "h (s)", "predictor"]).sort_index(
        level=[0, 1], sort_remaining=False)


def summary_lines(recs: list, model: str = "lstm_f3") -> dict:
    """Per place, one summary line: ``model``'s matched AUROC and share detected at 10 % false
    alarms at 2 s beside random and the best training-free control."""
    out = {}
    for place in dict.fromkeys(r["place"] for r in recs):
        s = meeting.summary([r for r in recs if r["place"] == place and r["setting"] != "transfer"],
                            model)
        b = s["best_control"] or {}

        def f(v):
            return "n/a" if v is None else f"{v:.3f}"
        out[f"{place}: at 2 s, {model} / random / best control ({b.get('predictor')}): matched "
            "AUROC; detected at 10% FA"] = (
            f"{f(s['model']['auroc_matched'])} / {f(s['random']['auroc_matched'])} / "
            f"{f(b.get('auroc_matched'))}; {f(s['model']['detected_at_fa10'])} / "
            f"{f(s['random']['detected_at_fa10'])} / {f(b.get('detected_at_fa10'))}")
    return out


__all__ = ["summary_lines", "figures", "records_tables", "MODELS", "FEATURE_SETS", "TRANSFER_MODELS", "visible_data", "unseen_share",
           "reach_counts", "place_measurement", "transfer_measurements", "records",
           "reach_table"]
