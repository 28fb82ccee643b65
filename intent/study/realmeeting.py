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

Beside them, the *anticipators* (:data:`ANTICIPATORS`): gradient-boosted trees and the LSTM on
the look-ahead cues, trained with a target that asks about the future
(:func:`intent.label.horizon_target`: an interacting person's samples up to arrival - 2 s are
positive, the later ones train nothing), in place, on the other real places pooled
(``transfer``) and on the simulated scenarios (``sim_to_real``). Every choice they make
(cues, smoothing window, hyper-parameters) is fixed in the package, never read off a test
place.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from .. import evaluate as ev
from .. import places as _places
from ..config import DEFAULT_RATE_HZ, QUICK_PLACE_SEQUENCES
from ..evaluate import amoc
from ..evaluate.forecasts import ANTICIPATION_CONTROLS
from ..evaluate.paired import paired_difference
from ..label import concat_labelled, horizon_target
from . import meeting
from .data import StudyData
from .realdata import place_data

#: the paper's models read on the visible-radius segmentation: (model, feature set); position
#: only data support f1 (distance) and f3 (position)
MODELS = ("lc", "rf", "mlp", "lstm")
FEATURE_SETS = ("f1", "f3")
#: the transferred models (trained on another place's visible-radius segmentation)
TRANSFER_MODELS = (("lstm", "f3"), ("mlp", "f3"), ("lc", "f3"))
#: the predictors trained to anticipate, (model, feature set): on the horizon target at
#: :data:`AHEAD_S` (look-ahead cues ``fa``, and with the position ``f3a``)
ANTICIPATORS = (("hgb", "fa"), ("hgb", "f3a"), ("lstm", "fa"))
#: the horizon the anticipators are trained for, seconds before arrival
AHEAD_S = meeting.HEADLINE_HORIZON_S
#: the anticipators trained on the simulated scenarios and read on each real place: only
#: the cues (the positions x, y belong to one place)
SIM_TO_REAL = (("hgb", "fa"),)
#: the simulated scenarios they are trained on
SIM_SCENARIOS = ("coffee", "waiter", "info")


def anticipator_name(model: str, feature_set: str, horizon_s: float = AHEAD_S) -> str:
    """The predictor name of an anticipator, e.g. ``hgb_fa_2s`` (trained for 2 s ahead)."""
    return f"{model}_{feature_set}_{horizon_s:g}s"


def _anticipator_predictions(run, sd: StudyData, horizon_s: float = AHEAD_S) -> dict:
    """Out-of-fold predictions (by person) of :data:`ANTICIPATORS` trained on ``sd``'s horizon
    target; keyed by :func:`anticipator_name`."""
    target = replace(sd, data=horizon_target(sd.labelled, horizon_s))
    out = {}
    for m in dict.fromkeys(m for m, _ in ANTICIPATORS):
        fss = [f for mm, f in ANTICIPATORS if mm == m]
        for (_, f), p in run.predictions(target, [m], fss,
                                         n_folds=run.setting("n_folds")).items():
            out[anticipator_name(m, f, horizon_s)] = p
    return out


def visible_data(name, *, data_dir=None, max_sequences: int | None = None,
                 rate_hz: float = DEFAULT_RATE_HZ) -> tuple[StudyData, dict]:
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


def place_measurement(run, place, *, seed: int = 0, data_dir=None) -> dict:
    """The measurement of one studied place (``place``: its name, or its
    :class:`intent.study.realdata.PlaceStudy`) at the visible radius: ``measurement`` (in
    place), ``data`` (the visible StudyData), ``info`` (its load information),
    ``reach`` (:func:`reach_counts` against the 4 m segmentation), ``unseen_share`` and
    ``visible_radius_m``."""
    quick = bool(run.params.get("QUICK"))
    name = getattr(place, "name", place)
    most = QUICK_PLACE_SEQUENCES if quick else None
    sd, info = visible_data(name, data_dir=data_dir, max_sequences=most)
    if info.get("subsampled"):
        run.note(f"{name} (visible radius): {info['subsampled']}.")
    run.add_source(sd, description=f"RECORDED data, visible radius: {sd.description}")
    if hasattr(place, "data"):
        lab4 = place.data.labelled
    else:
        with _places.quiet_loads():
            lab4 = place_data(name, data_dir=data_dir, max_sequences=most)[0].labelled
    preds = run.predictions(sd, list(MODELS), list(FEATURE_SETS), n_folds=run.setting("n_folds"))
    preds.update(_anticipator_predictions(run, sd))
    m = meeting.measure(sd.labelled, preds, place=str(info["place"].name), source="real",
                        n_boot=run.setting("n_boot"), seed=seed, n_folds=run.setting("n_folds"))
    r = float(info["place"].visible_radius_m)
    return {"measurement": m, "data": sd, "info": info, "visible_radius_m": r,
            "reach": reach_counts(lab4, sd.labelled),
            "unseen_share": unseen_share(info["tracks"], r)}


def place_measurements(run, names, *, seed: int = 0, data_dir=None) -> dict:
    """:func:`place_measurement` of each place of ``names``, keyed by place name."""
    got = (place_measurement(run, n, seed=seed, data_dir=data_dir) for n in names)
    return {str(m["info"]["place"].name): m for m in got}


def transfer_measurements(run, measured: dict, pairs: list, *, seed: int = 0) -> dict:
    """For every (train, test) place pair, :data:`TRANSFER_MODELS` trained on all of the
    train place's visible-radius data and scored on the test place's, as records of the test
    place (``setting: transfer``; predictor ``model_set from train``), and the
    :data:`ANTICIPATORS` trained on the horizon target of every train place of that test place
    pooled (``... from the other places``). ``measured``: place -> :func:`place_measurement`.
    Returns test place -> measurement."""
    out = {}
    for b in dict.fromkeys(t for _, t in pairs):
        test = measured[b]["data"].labelled
        preds = {}
        for a in [a for a, t in pairs if t == b]:
            train = measured[a]["data"].labelled
            for m, fs in TRANSFER_MODELS:
                t = ev.transfer(train, test, run.model(m), fs, seed=seed)
                preds[f"{m}_{fs} from {a}"] = t.predictions
        others = {a: horizon_target(measured[a]["data"].labelled, AHEAD_S)
                  for a in dict.fromkeys(a for a, t in pairs if t == b)}
        if others:
            pooled = concat_labelled(others)
            for m, fs in ANTICIPATORS:
                t = ev.transfer(pooled, test, run.model(m), fs, seed=seed)
                preds[f"{anticipator_name(m, fs)} from the other places"] = t.predictions
        if preds:
            out[b] = meeting.measure(test, preds, place=b, source="real", setting="transfer",
                                     n_boot=run.setting("n_boot"), seed=seed,
                                     n_folds=run.setting("n_folds"))
    return out


def sim_to_real_measurements(run, measured: dict, *, seed: int = 0,
                             scenarios=SIM_SCENARIOS) -> dict:
    """:data:`SIM_TO_REAL` trained on the horizon target of the simulated ``scenarios``
    pooled (the run's data size: smaller in quick mode) and scored on every studied real
    place (``setting: sim_to_real``; predictor ``... from simulation``). Returns place ->
    measurement."""
    if not measured:
        return {}
    sims = {}
    for sc in scenarios:
        d = run.load(sc)
        sims[sc] = horizon_target(d.labelled, AHEAD_S)
    pooled = concat_labelled(sims)
    out = {}
    for name, v in measured.items():
        test = v["data"].labelled
        preds = {f"{anticipator_name(m, fs)} from simulation":
                 ev.transfer(pooled, test, run.model(m), fs, seed=seed).predictions
                 for m, fs in SIM_TO_REAL}
        out[name] = meeting.measure(test, preds, place=name, source="real",
                                    setting="sim_to_real", n_boot=run.setting("n_boot"),
                                    seed=seed, n_folds=run.setting("n_folds"))
    return out


def _fold_importance(X, y, tr, te, *, seed: int, n_repeats: int):
    from sklearn.inspection import permutation_importance

    from ..models import make_model
    if len(np.unique(y[tr])) < 2 or len(np.unique(y[te])) < 2:
        return None
    m = make_model("hgb", seed=seed).fit(X[tr], y[tr])
    return permutation_importance(m, X[te], y[te], scoring="roc_auc", n_repeats=n_repeats,
                                  random_state=seed).importances_mean


def _person_shuffled(s: pd.DataFrame, scored: np.ndarray, rng) -> np.ndarray:
    """The samples' outcomes with the scored persons' outcomes permuted among them: every
    person keeps their samples (the cut at arrival - h included), only who interacts moves."""
    y = s["interacts"].to_numpy()
    who = s["sequence_id"].to_numpy()
    per = pd.Series(y[scored], index=who[scored]).groupby(level=0).max()
    moved = pd.Series(rng.permutation(per.to_numpy()), index=per.index)
    return moved.reindex(who).fillna(0).to_numpy().astype(y.dtype)


def cue_importance(measured: dict, *, horizon_s: float = AHEAD_S, n_folds: int = 5,
                   n_repeats: int = 5, n_null: int = 3, seed: int = 0) -> pd.DataFrame:
    """Which look-ahead cues carry the trees' decision, per place: the permutation importance
    (scikit-learn) of each cue of ``fa`` for ``hgb`` trained on the horizon target, on
    held-out folds by person: the drop in the held-out samples' AUROC (the scored samples of
    :func:`intent.label.horizon_target`) when that cue is shuffled, mean over ``n_repeats``
    shuffles and over the folds (and its spread over the folds). Beside it the same drop
    under ``n_null`` nulls that keep every person's samples (the cut at arrival - h) and
    permute only the outcomes among the persons: a cue counts (``above null``) when its drop
    exceeds the largest null drop and 0. Folds whose training or held-out samples hold one class
    are left out and counted."""
    from ..features import FEATURE_SETS, feature_matrix

    cues = list(FEATURE_SETS["fa"].columns)
    out = []
    for name, v in measured.items():
        tg = horizon_target(v["data"].labelled, horizon_s)
        s = tg.samples
        X, y = feature_matrix(s, "fa"), s["interacts"].to_numpy()
        scored = s["scored"].to_numpy(bool)
        fold = ev.fold_assignment(tg, n_folds, seed).reindex(s["sequence_id"]).to_numpy()
        rng = np.random.default_rng([seed, 4099])
        nulls = [_person_shuffled(s, scored, rng) for _ in range(n_null)]
        imp, null, skipped = [], [[] for _ in nulls], 0
        for k in range(n_folds):
            tr, te = scored & (fold != k), scored & (fold == k)
            got = _fold_importance(X, y, tr, te, seed=seed, n_repeats=n_repeats)
            if got is None:
                skipped += 1
                continue
            imp.append(got)
            for j, yn in enumerate(nulls):
                g = _fold_importance(X, yn, tr, te, seed=seed, n_repeats=n_repeats)
                if g is not None:
                    null[j].append(g)
        imp = np.array(imp).reshape(-1, len(cues))
        # per null, the fold-mean drop of each cue; the largest over the nulls
        null_mean = np.array([np.mean(n, axis=0) for n in null if n]).reshape(-1, len(cues))
        for j, c in enumerate(cues):
            top = float(null_mean[:, j].max()) if len(null_mean) else None
            drop = float(imp[:, j].mean()) if len(imp) else None
            out.append({"place": name, "cue": c, "AUROC drop (mean)": drop,
                        "over folds (sd)": float(imp[:, j].std()) if len(imp) else None,
                        "null drop (largest)": top,
                        "above null": (None if drop is None or top is None
                                       else drop > max(top, 0.0)),
                        "folds": len(imp), "folds left out (one class)": skipped,
                        "nulls": len(null_mean)})
    if not out:
        return pd.DataFrame({"note": ["no place studied"]})
    return pd.DataFrame(out).set_index(["place", "cue"])


#: the level of the pooled paired interval of the transfer rule
POOLED_LEVEL = 0.90
#: the controls an anticipator must beat on the pooled rule: the anticipation controls that
#: are not chance (random is a control of the rule itself)
RIVALS = tuple(c for c in ANTICIPATION_CONTROLS if c != "random")


def best_rival(records: list, place: str, among=None, *, enough: bool = True) -> str | None:
    """The control of ``among`` with the highest matched AUROC at :data:`AHEAD_S` on
    ``place`` (with ``enough``, among records with enough people only), or None."""
    among = RIVALS if among is None else among
    rs = {r["predictor"]: r["auroc_matched"] for r in records
          if r["place"] == place and r["horizon_s"] == AHEAD_S and r["predictor"] in among
          and (r.get("enough") or not enough) and r.get("auroc_matched") is not None}
    return max(rs, key=rs.get) if rs else None


def _pooled_row(name: str, kind: str, pairs: dict, *, n_boot: int, seed: int,
                level: float) -> dict:
    d = paired_difference({p: (a, b) for p, (a, b, _) in pairs.items()}, n_boot=n_boot,
                          seed=seed, level=level)
    for p, (a, b, rival) in pairs.items():
        one = paired_difference({p: (a, b)}, n_boot=n_boot, seed=seed, level=level)
        d["per_place"][p] |= {"vs": rival, "interval": one["interval"]}
    ok = d["interval"] is not None and d["interval"][0] > 0
    return {"predictor": name, "kind": kind, **d, "holds": ok}


def pooled_difference(measured: dict, transferred: dict, *, n_boot: int = 1000, seed: int = 0,
                      level: float = POOLED_LEVEL) -> dict:
    """The transfer rule over the real places pooled, at :data:`AHEAD_S`: each anticipator
    trained on the other places minus, on each place, the best of :data:`RIVALS` there (the
    control with the highest matched AUROC, in place), as a paired person-bootstrap
    difference (:func:`intent.evaluate.paired.paired_difference`; places weigh the same). It
    holds for a predictor when the ``level`` interval lies above 0 (each place's own interval
    is under ``per_place``). Beside them, the same anticipators trained in place (out of fold,
    ``kind`` "anticipator (in place)"): what the place's own data give. The same rule is read on
    its controls: random scores in place of the anticipator, and each rival in place of it
    against the best of the other rivals. Places whose 2 s windows hold fewer than
    :data:`intent.evaluate.amoc.MIN_INTERACTING` interacting people are left out
    (``left_out``). Returns ``rows`` (one per predictor) and ``places``."""
    recs = {b: measured[b]["measurement"]["records"] for b in transferred if b in measured}
    places, left = [], []
    for b, rs in recs.items():
        (places if best_rival(rs, b) else left).append(b)
    out = {"horizon_s": AHEAD_S, "level": level, "setting": "transfer", "places": places,
           "left_out": left, "rows": []}
    if not places:
        return out
    local = {b: measured[b]["measurement"]["maxima"] for b in places}
    best = {b: best_rival(recs[b], b) for b in places}
    for m, fs in ANTICIPATORS:
        for name, kind, where in ((f"{anticipator_name(m, fs)} from the other places",
                                   "anticipator", transferred),
                                  (anticipator_name(m, fs), "anticipator (in place)",
                                   {b: measured[b]["measurement"] for b in places})):
            if all(name in where[b]["maxima"] for b in places):
                pairs = {b: (where[b]["maxima"][name], local[b][best[b]], best[b])
                         for b in places}
                out["rows"].append(_pooled_row(name, kind, pairs, n_boot=n_boot, seed=seed,
                                               level=level))
    pairs = {b: (local[b]["random"], local[b][best[b]], best[b]) for b in places}
    out["rows"].append(_pooled_row("random", "control", pairs, n_boot=n_boot, seed=seed,
                                   level=level))
    for c in RIVALS:
        other = {b: best_rival(recs[b], b, [r for r in RIVALS if r != c]) for b in places}
        if all(c in local[b] and other[b] for b in places):
            pairs = {b: (local[b][c], local[b][other[b]], other[b]) for b in places}
            out["rows"].append(_pooled_row(c, "control", pairs, n_boot=n_boot, seed=seed,
                                           level=level))
    return out


def pooled_table(pooled: dict) -> pd.DataFrame:
    """:func:`pooled_difference` as a table: one row per predictor, the pooled difference,
    its interval, whether the rule holds, and per place the rival and the difference."""
    if not pooled.get("rows"):
        return pd.DataFrame({"note": [f"no place to pool (left out: "
                                      f"{', '.join(pooled.get('left_out') or []) or 'none'})"]})
    rows = []
    for r in pooled["rows"]:
        lo, hi = r["interval"] or (None, None)
        row = {"predictor": r["predictor"], "kind": r["kind"],
               "pooled difference": r["difference"],
               f"{pooled['level']:.0%} interval": None if lo is None else f"[{lo:.3f}, {hi:.3f}]",
               "above 0": r["holds"]}
        for p, v in r["per_place"].items():
            row[f"{p} (vs {v['vs']})"] = v["difference"]
        rows.append(row)
    return pd.DataFrame(rows).set_index("predictor")


def _trained_elsewhere(m: dict) -> list:
    """The records of a measurement of models trained elsewhere, without its controls (they
    are the in-place measurement's)."""
    return [r for r in m["records"] if r["setting"] in ("transfer", "sim_to_real")]


def records(measured: dict, *elsewhere: dict) -> list:
    """Every record of the real places: in place (with the controls) and of the models
    trained elsewhere (each of ``elsewhere``: place -> measurement, e.g. transferred and
    sim-to-real; their models only: their controls are the in-place ones)."""
    out = [r for v in measured.values() for r in v["measurement"]["records"]]
    for d in elsewhere:
        for m in d.values():
            out += _trained_elsewhere(m)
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


def _merged(m: dict, *elsewhere: dict) -> dict:
    """The in-place measurement ``m`` with the records, curves and leads of the models trained
    elsewhere (measurements of the same place) beside its own."""
    for t in elsewhere:
        if t is not None:
            m = {**m, "records": m["records"] + _trained_elsewhere(t),
                 "curves": {**m["curves"], **{k: c for k, c in t["curves"].items()
                                              if " from " in k}},
                 "leads": {**m["leads"], **{k: c for k, c in t["leads"].items()
                                            if " from " in k}}}
    return m


def figures(measured: dict, transferred: dict, sim: dict | None = None) -> None:
    """Per place: the AMOC curves of the LSTM on f3, the anticipators on the cues (in place,
    from the other places, from simulation) and the six controls, and the lead distribution
    at 10 % false alarms."""
    from . import plots

    hgb = anticipator_name("hgb", "fa")
    for name, v in measured.items():
        m = _merged(v["measurement"], transferred.get(name), (sim or {}).get(name))
        models = ["lstm_f3", hgb, anticipator_name("lstm", "fa")] + [
            k for k in m["curves"] if " from " in k and k.startswith(hgb)]
        plots.figure(plots.amoc_curves(m, models=models, title=f"{name}: detected people against "
                                       f"passers-by with a false alarm (visible "
                                       f"{v['visible_radius_m']:g} m)"),
                     f"{name}, segmented within {v['visible_radius_m']:g} m: AMOC at h = 0, 2, "
                     "3 s of the LSTM on f3 (the paper's labels), gradient-boosted trees "
                     f"({hgb}) and the LSTM on the look-ahead cues trained for 2 s ahead (out of "
                     "fold by person; and the trees trained on the other places and on "
                     "simulation) with the six controls; 10 % false alarms dotted.")
        plots.figure(plots.lead_distribution(m, models=models),
                     f"{name}: leads (s) of the interacting people detected at least 2 s ahead "
                     "at each predictor's 10 % false-alarm threshold; bar: median.")


def records_tables(measured: dict, transferred: dict, sim: dict | None = None) -> pd.DataFrame:
    """The records at h = 0, 2, 3 s of every place, in place, transferred and from
    simulation."""
    if not measured:
        return pd.DataFrame({"note": ["no place studied"]})
    parts = []
    for name, v in measured.items():
        t = meeting.records_table(v["measurement"])
        for d in (transferred, sim or {}):
            if name in d:
                tt = meeting.records_table(d[name])
                t = pd.concat([t, tt[tt["setting"].isin(["transfer", "sim_to_real"])]])
        parts.append(t.assign(place=name).set_index("place", append=True))
    return pd.concat(parts).reorder_levels(["place", "h (s)", "predictor"]).sort_index(
        level=[0, 1], sort_remaining=False)


def _summary_lines(recs: list, model: str) -> dict:
    """Per place where ``model`` was measured, one summary line: ``model``'s matched AUROC
    and share detected at 10 % false alarms at 2 s beside random and the best training-free
    control."""
    out = {}
    for place in dict.fromkeys(r["place"] for r in recs):
        s = meeting.summary([r for r in recs if r["place"] == place and (
            r["setting"] in ("in_place", "untrained") or r["predictor"] == model)], model)
        if s["model"]["auroc_matched"] is None and s["model"]["n_interacting"] is None:
            continue
        b = s["best_control"] or {}

        def f(v):
            return "n/a" if v is None else f"{v:.3f}"
        out[f"{place}: at 2 s, {model} / random / best control ({b.get('predictor')}): matched "
            "AUROC; detected at 10% FA"] = (
            f"{f(s['model']['auroc_matched'])} / {f(s['random']['auroc_matched'])} / "
            f"{f(b.get('auroc_matched'))}; {f(s['model']['detected_at_fa10'])} / "
            f"{f(s['random']['detected_at_fa10'])} / {f(b.get('detected_at_fa10'))}")
    return out


def summary_lines(recs: list, models: tuple | None = None) -> dict:
    """The summary lines (:func:`_summary_lines`) of each of ``models`` (default: the LSTM on
    f3, and the trees on the cues in place, from the other places and from simulation)."""
    hgb = anticipator_name("hgb", "fa")
    out = {}
    for model in models or ("lstm_f3", hgb, f"{hgb} from the other places",
                            f"{hgb} from simulation"):
        out.update(_summary_lines(recs, model))
    return out


__all__ = ["summary_lines", "figures", "records_tables", "MODELS", "FEATURE_SETS",
           "TRANSFER_MODELS", "ANTICIPATORS", "AHEAD_S", "SIM_TO_REAL", "SIM_SCENARIOS",
           "anticipator_name", "cue_importance", "visible_data", "unseen_share", "reach_counts",
           "place_measurement", "place_measurements", "best_rival",
           "pooled_difference", "pooled_table", "POOLED_LEVEL", "RIVALS", "transfer_measurements", "sim_to_real_measurements", "records",
           "reach_table"]
