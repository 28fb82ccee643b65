"""Report 07 (deployment): a robot at work, built from package calls.

* :func:`train_deployment_model` -- train as ``python -m intent train`` does: fit on part of the
  training data, calibrate and choose the threshold on held-out training sequences.
* :func:`scene` -- replay a window chosen to contain interactions (`busy_window`) through the
  predictor and the reaction policy; the events scored against the true interactions.
* :func:`info_traces` -- probability over time of an interacting and a passing participant
  (paper Fig. 8).
* :func:`ssl_over_days` / :func:`ssl_runs` -- the online self-supervised loop over the days of
  a recording (a study protocol around `intent.online.SelfSupervisedCollector`), repeated
  over several seeds (spread).

The figures are in :mod:`intent.study.plots.scenes`.

Colours are Okabe-Ito (colour-blind safe); axes in metres and seconds.
"""
from __future__ import annotations

import os
from typing import Any, Mapping, Sequence

import joblib
import numpy as np
import pandas as pd

from .. import cores
from ..config import DEFAULT_SOCIAL_RADIUS_M, QUICK_N_SEQUENCES
from ..dataset import Dataset, label_simulation
from ..evaluate import default_n_jobs
from ..evaluate.operating import DEFAULT_RULE, calibrate_and_choose, validation_split
from ..label import label_by_events
from ..models import fit_on, make_model
from ..models.bundle import ModelBundle
from ..online import (IntentionPredictor, ReactionPolicy, SelfSupervisedCollector, SequenceStore,
                     busy_window, engagement_summary, engagement_table, replay)
from ..models.fit_cache import census_step
from ..progress import quiet_log
from ..simulate import WaiterWorld, simulate
from . import ros4hri
from .data import load_data
from .plots import OKABE_ITO

__all__ = ["train_deployment_model", "scene", "info_traces", "ssl_runs", "ssl_over_days",
           "ssl_spread", "QUICK_CAPS", "settings", "split_days", "ssl_labeller", "ssl_tracks",
           "headline", "crowded_waiter", "attention_table", "choose_crowded_engagement",
           "crowded_scene", "ros4hri_comparison", "CROWDED_WALK_EVERY_S",
           "load"]


def train_deployment_model(data, *, model: str = "lstm", feature_set: str = "f5",
                           seed: int = 0, validation: float = 0.2, rule=DEFAULT_RULE,
                           calibration: str | None = "isotonic",
                           social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M, **params):
    """A `ModelBundle` fitted on ``1 - validation`` of ``data`` (by person), calibrated and
    with its threshold chosen on the rest, as ``python -m intent train``; ``social_radius_m``
    (m): the segmentation radius of ``data``, which the online predictor uses too."""
    fit_ids, val_ids, _ = validation_split(data, validation, seed=seed)
    fit, val = data.subset(fit_ids), data.subset(val_ids)
    with census_step("deployment model"):
        est = fit_on(make_model(model, seed=seed, **params), fit, feature_set)
    bundle = ModelBundle(est, feature_set, data.rate_hz, social_radius_m=social_radius_m,
                         metadata={"model_name": model})
    calibrate_and_choose(bundle, val, rule, calibration)
    return bundle


def scene(bundle, tracks: pd.DataFrame, data, *, length_s: float = 30.0,
          threshold: float | None = None) -> dict:
    """Replay the ``length_s`` window of ``tracks`` that ends at an interaction and holds the
    most people (`busy_window`). Returns ``window, frames, events, policy, table``
    (`engagement_table` of the window's sequences), ``summary`` (`engagement_summary`) and
    ``note`` (why the events are empty, if they are)."""
    t0, t1 = busy_window(tracks, data, length_s=length_s)
    window = tracks[(tracks["t"] >= t0) & (tracks["t"] <= t1)]
    pred = IntentionPredictor(bundle, threshold=threshold)
    policy = ReactionPolicy(model=pred)
    frames, events = replay(window, pred, policy)
    seqs = data.sequences
    inside = seqs[(seqs["t_end"] >= t0) & (seqs["t_start"] <= t1)]
    table = engagement_table(events, inside)
    note = ""
    if not (events["kind"] == "engage").any():
        top = float(frames["probability"].max()) if len(frames) else float("nan")
        note = (f"no engagement: the highest probability in this window is {top:.2f}, below "
                f"the threshold {policy.threshold:.2f} ({policy.threshold_source})")
    summary = engagement_summary(events, inside, earlier=seqs)
    extra = summary["unmatched_engagements"]
    if extra:
        late = summary["engaged_after_interaction"]
        note = (note + "; " if note else "") + (
            f"{extra} engagement(s) outside every labelled sequence, {late} of them of a "
            "person whose interaction had already happened (a labelled sequence ends at the "
            "interaction; the person is still at the robot, and the replay starts with them "
            "already there)")
    return {"window": window, "frames": frames, "events": events, "policy": policy,
            "table": table, "summary": summary, "note": note,
            "t0": t0, "t1": t1}


def info_traces(bundle, data, tracks: pd.DataFrame, *, seed: int = 0):
    """Paper Fig. 8: the probability over time of one interacting and one passing sequence of
    ``data`` (drawn with ``seed``), each replayed alone through the online predictor, with the
    distance to the robot (m) and the threshold. Returns ``(figure, table)``."""
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(seed)
    seqs = data.sequences
    picks = {"interacting": rng.choice(seqs.loc[seqs["label"] == 1, "sequence_id"]),
             "passing": rng.choice(seqs.loc[seqs["label"] == 0, "sequence_id"])}
    thr, src = bundle.threshold()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharey=True)
    rows = []
    for ax, (kind, sid) in zip(axes, picks.items()):
        s = seqs.set_index("sequence_id").loc[sid]
        tr = tracks[(tracks["track_id"] == s["track_id"]) & (tracks["t"] >= s["t_start"] - 1)
                    & (tracks["t"] <= s["t_end"] + 1)]
        fr, _ = replay(tr, IntentionPredictor(bundle))
        t = fr["t"] - s["t_start"]
        ax.plot(t, fr["probability"], color=OKABE_ITO[0], label="P(interact)")
        ax.axhline(thr, color="k", ls="--", lw=1, label=f"threshold {thr:.2f}")
        ax2 = ax.twinx()
        ax2.plot(t, fr["distance_m"], color=OKABE_ITO[1], ls=":", label="distance (m)")
        ax2.set_ylim(0, 4.2)
        ax2.set_ylabel("distance to the robot (m)", fontsize=8)
        if np.isfinite(s["t_interaction"]):
            ax.axvline(s["t_interaction"] - s["t_start"], color=OKABE_ITO[2], lw=2,
                       label="interaction")
        cross = fr.loc[fr["probability"] >= thr, "t"]
        rows.append({"kind": kind, "sequence_id": int(sid), "max_probability":
                     float(fr["probability"].max()),
                     "first_above_threshold_s": float(cross.iloc[0] - s["t_start"])
                     if len(cross) else np.nan,
                     "advance_s": float(s["t_interaction"] - cross.iloc[0])
                     if len(cross) and np.isfinite(s["t_interaction"]) else np.nan})
        ax.set_title(f"{kind} participant (sequence {sid})", fontsize=9)
        ax.set_xlabel("time since entering the social space (s)")
        ax.set_ylim(0, 1.02)
        if kind == "interacting":
            ax.legend(fontsize=7, loc="upper left")
            ax2.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("P(interact)")
    fig.tight_layout()
    return fig, pd.DataFrame(rows)


def ssl_runs(tracks: pd.DataFrame, store_root, *, seeds=(0, 1, 2), day_column: str = "day",
             **kw) -> pd.DataFrame:
    """`ssl_over_days` once per model seed, one row per (run, day); the runs share one store
    (the labelling does not depend on the model), each seed retrains into its own folder.
    The spread over runs is what a single curve hides. A recording of one day (or without a
    ``day_column``) gives an empty frame whose ``attrs["skipped"]`` says why."""
    days = tracks[day_column].nunique() if day_column in tracks else 0
    if days < 2:
        out = pd.DataFrame(columns=["run", "day", "version", "n_sequences", "auroc_on_day",
                                    "mean_bin_auroc_on_day"])
        out.attrs["skipped"] = ("the online self-supervised loop over the days needs a recording "
                                f"of several days (a '{day_column}' column); this one has "
                                f"{'one day' if days else 'no such column'}: skipped")
        return out
    return ssl_over_days(tracks, store_root, seeds=list(seeds), day_column=day_column, **kw)


def ssl_over_days(tracks: pd.DataFrame, store_dir: str | os.PathLike, *, day_column: str = "day",
                  feature_set: str = "f5", model: str = "lstm", seed: int = 0,
                  model_params: Mapping[str, Any] | None = None,
                  labeller: Any = "distance", min_sequences: int = 10,
                  seeds: Sequence[int] | None = None, n_jobs: int | None = None
                  ) -> pd.DataFrame:
    """The online self-supervised loop over the days of a recording.

    Day by day: the day's tracks go into a `SelfSupervisedCollector` (segmented, self-labelled
    and appended to the crash-safe store with `ingest_batch`: the labelling of the end of each
    track on the robot, applied to the whole day at once, one record a day);
    at the end of the day `retrain` trains a new version from scratch on everything stored,
    and scores the previous version on that day's sequences (prospective: those people were
    never seen by it). Returns one row per day: ``day, version, n_sequences`` (stored),
    ``auroc_on_day`` and ``mean_bin_auroc_on_day`` of the model that was deployed during the
    day (0.5 / NaN on the first day: no model, the robot does not react).

    ``seeds``: run the loop once per model seed (column ``run`` = the seed). The
    self-labelling does not depend on the model, so the runs share one store: the day's
    tracks are labelled and stored once, and each seed's collector retrains on it into its
    own ``models-seed<S>`` folder, the seeds' retrains of a day in ``n_jobs`` threads
    (default `intent.evaluate.default_n_jobs`; fits are seeded and thread-safe, so the
    numbers are those of separate runs).
    """
    multi = seeds is not None
    seeds = [int(seed)] if seeds is None else [int(s) for s in seeds]
    if not seeds:
        raise ValueError("ssl_over_days: seeds is empty; give at least one model seed")
    kw = dict(model=model, feature_set=feature_set, model_params=model_params,
              min_sequences=min_sequences)
    cols = [SelfSupervisedCollector(store_dir, labeller, seed=s,
                                    models_subdir=f"models-seed{s}" if multi else "models",
                                    **kw) for s in seeds]
    writer = cols[0]
    if n_jobs is None:
        n_jobs = default_n_jobs()
    n_jobs = max(1, min(int(n_jobs), len(cols)))

    rows = []
    try:
        for day in sorted(tracks[day_column].unique()):
            writer.ingest_batch(tracks[tracks[day_column] == day])
            deployed = [c.version for c in cols]
            with census_step("SSL online retrain"):
                if n_jobs > 1:
                    # each thread takes a core of a scheduled run; the kernel lends its own
                    with cores.lent_slot():
                        results = joblib.Parallel(n_jobs=n_jobs, backend="threading")(
                            joblib.delayed(_retrain_in_slot)(c) for c in cols)
                else:
                    results = [_retrain_or_error(c) for c in cols]
            rows.extend(_ssl_day_row(day, col, dep, res, multi)
                        for col, dep, res in zip(cols, deployed, results))
    finally:
        SequenceStore.forget(writer.root)
    out = pd.DataFrame(rows)
    if multi:
        out = out.sort_values(["run", "day"], kind="stable").reset_index(drop=True)
    return out


def _retrain_in_slot(col):
    """:func:`_retrain_or_error` holding a CPU slot of a scheduled run (:mod:`intent.cores`)."""
    with cores.cpu_slot():
        return _retrain_or_error(col)


def _retrain_or_error(col):
    """``col.retrain()``, or the ValueError saying there is not enough data yet (the loop
    keeps collecting)."""
    try:
        return col.retrain()
    except ValueError as exc:
        return exc


def _ssl_day_row(day, col, deployed: int, res, multi: bool) -> dict:
    """The row of `ssl_over_days` for one collector at the end of ``day``: the version
    deployed during the day, the new one and the deployed one's AUROC on the day's people
    (0.5 / NaN on the first day: no model), or the note why no version was trained."""
    row = {"day": day, "deployed_version": deployed}
    if isinstance(res, ValueError):
        data = col.data()
        row.update(version=col.version,
                   n_sequences=len(data.sequences) if data is not None else 0,
                   note=str(res))
    else:
        m = res.metrics
        row.update(version=res.version, n_sequences=res.n_sequences,
                   auroc_on_day=m.get("prev_pooled_auroc", 0.5 if deployed == 0 else np.nan),
                   mean_bin_auroc_on_day=m.get("prev_mean_bin_auroc",
                                               0.5 if deployed == 0 else np.nan),
                   fit_seconds=m.get("fit_seconds"))
    if multi:
        row["run"] = col.seed
    return row


def ssl_spread(runs: pd.DataFrame, metric: str = "mean_bin_auroc_on_day") -> pd.DataFrame:
    """Per day: ``median, min, max`` of ``metric`` over the runs of :func:`ssl_runs` (empty,
    with the runs' ``attrs``, when they were skipped)."""
    g = runs.groupby("day")[metric]
    out = pd.DataFrame({"median": g.median(), "min": g.min(), "max": g.max(),
                        "runs": g.count()}).reset_index()
    out.attrs.update(runs.attrs)
    return out


# ------------------------------------------------------------------------------------------
# report 07's settings, splits, labeller and headline (the notebook stays one call a cell)
# ------------------------------------------------------------------------------------------

#: quick-mode caps of report 07 (``make reproduce QUICK=1`` and the tests): each size of
#: :func:`settings` is at most this in quick mode (None: no cap). The coffee and waiter sizes
#: are the quick run's own (:data:`intent.config.QUICK_N_SEQUENCES`), so that report 07 reads
#: the data reports 00 and 06 built, as it does in a full run (:func:`load`)
QUICK_CAPS = {"n_sequences": QUICK_N_SEQUENCES["coffee"], "max_epochs": 4, "n_ssl_runs": 2,
              "n_ssl_days": 4, "waiter_sequences": QUICK_N_SEQUENCES["waiter"]}


def settings(quick: bool, **sizes) -> dict:
    """The sizes report 07 runs with: ``sizes`` as given (the parameters cell's values, so
    papermill's ``-p`` overrides reach here), each capped at :data:`QUICK_CAPS` when
    ``quick`` (None counts as unbounded: the quick cap replaces it). Unknown names raise."""
    bad = sorted(set(sizes) - set(QUICK_CAPS))
    if bad:
        raise ValueError(f"unknown report-07 size(s) {bad}; known: {sorted(QUICK_CAPS)}")
    out = dict(sizes)
    if quick:
        for k, cap in QUICK_CAPS.items():
            if k in out:
                out[k] = cap if out[k] is None else min(int(out[k]), cap)
    return out


def split_days(data, day_column: str = "day"):
    """``(train, later, train_days, later_days)``: the first half of the days (at least one)
    to train on, the rest to replay (prospective: people of later days). Data without a day
    column, or with one day, are used for both (the page then replays training people;
    ``later_days`` is then the training days)."""
    seqs = data.sequences
    if day_column not in seqs or seqs[day_column].nunique() < 2:
        days = sorted(seqs[day_column].unique()) if day_column in seqs else [0]
        return data, data, days, days
    days = sorted(seqs[day_column].unique())
    k = max(1, len(days) // 2)

    def by_day(keep):
        return data.subset(seqs.loc[seqs[day_column].isin(keep), "sequence_id"].to_numpy())

    return by_day(days[:k]), by_day(days[k:]), days[:k], days[k:]


def ssl_labeller(ds):
    """The self-labelling of the online loop for `Dataset` ``ds``, by a stated rule: the
    paper's distance heuristic (1 m / 5 s / 10 s) for the coffee scenario and for recordings
    (no other signal is assumed on the robot); the scenario's own interaction signal
    (chocolate seen taken, head touched: `label_by_events` on the simulator's events) for the
    simulated waiter and info robots, as their robots label in the paper. Returns what
    `SelfSupervisedCollector` takes as ``labeller``."""
    if ds.name == "coffee" or not ds.simulated:
        return "distance"

    events = ds.simulation.events

    def by_events(seg, _ev):
        return label_by_events(seg, events)

    return by_events


def ssl_tracks(tracks: pd.DataFrame, n_days: int | None, day_column: str = "day"):
    """The tracks of the first ``n_days`` days (all when None or without a day column)."""
    if n_days is None or day_column not in tracks:
        return tracks
    days = sorted(tracks[day_column].unique())[: int(n_days)]
    return tracks[tracks[day_column].isin(days)]


def _finite(v):
    return None if isinstance(v, float) and not np.isfinite(v) else v


def headline(sc: dict, wsc: dict, bag_auc: Mapping, spread: pd.DataFrame,
             n_runs: int) -> dict:
    """Report 07's headline dict (JSON-able: NaN -> None) from the coffee scene ``sc``, the
    waiter scene ``wsc`` (`scene`), the ROS4HRI AUROCs and the SSL spread (`ssl_spread`)."""
    eng = sc["events"][sc["events"]["kind"] == "engage"]
    s = sc["summary"]
    last = float(spread["median"].iloc[-1]) if len(spread) else float("nan")
    people = int(sc["window"]["track_id"].nunique())
    base = bag_auc.get("engagement baseline (mean score)", float("nan"))
    model = bag_auc.get("info-trained LSTM f5 (mean probability)", float("nan"))
    summary = (f"{people} people replayed, {len(eng)} engagements (precision "
               f"{s['precision']:.2f}, recall {s['recall']:.2f}) at threshold "
               f"{sc['policy'].threshold:.2f}; waiter scene {wsc['max_together']} people at "
               f"once, {wsc['summary']['n_engagements']} engagements; ROS4HRI bags AUROC "
               f"baseline {base:.2f}, trained model {model:.2f}; SSL last-day median mean "
               f"per-bin AUROC {last:.3f} over {n_runs} runs")
    return {"summary": summary, "people_in_scene": people, "engagements": int(len(eng)),
            "threshold": float(sc["policy"].threshold),
            "scene": {k: _finite(v) for k, v in s.items()},
            "waiter_scene": {k: _finite(v) for k, v in wsc["summary"].items()},
            "waiter_people_together": int(wsc["max_together"]),
            "ros4hri_auroc": {k: float(v) for k, v in bag_auc.items()},
            "ssl_days": int(spread["day"].nunique()), "ssl_runs": int(n_runs),
            "ssl_mean_bin_auroc": [_finite(float(v)) for v in spread["median"]],
            "ssl_spread": [_finite(float(v)) for v in (spread["max"] - spread["min"])]}


# ------------------------------------------------------------------------------------------
# the waiter robot among several people (paper Fig. 6)
# ------------------------------------------------------------------------------------------

#: seconds between the starts of two walks in the crowded waiter world (the recorded
#: waiter world has one walk every 30 s: never two people in view at once)
CROWDED_WALK_EVERY_S = 5.0


def crowded_waiter(seed: int = 0, n_sequences: int = 60,
                   walk_every_s: float = CROWDED_WALK_EVERY_S):
    """A crowded waiter recording: the simulated waiter world with a walk starting every
    ``walk_every_s`` seconds (one day), so up to three walkers are in the social space at
    once; seeded with ``seed + 1000`` (people a model trained on ``seed`` never saw).
    Returns ``(data, tracks)`` (labelled by the chocolate seen taken)."""
    sim = simulate("waiter", seed=int(seed) + 1000, n_sequences=int(n_sequences),
                   world=WaiterWorld(walk_every_s=float(walk_every_s), n_days=1))
    return label_simulation(sim), sim.tracks


def _at(frames: pd.DataFrame, t: float) -> pd.DataFrame:
    return frames[np.isclose(frames["t"].to_numpy(float), t, rtol=0, atol=1e-9)]


def attention_table(frames: pd.DataFrame, events: pd.DataFrame, threshold: float
                    ) -> pd.DataFrame:
    """Who is attended, when and why: one row per event of a replay, with ``t`` (s),
    ``kind``, ``track_id``, ``probability``, ``distance_m`` (m), ``reason``, the number of
    people tracked at that frame (``n_tracked``) and the *other* people at or above the
    threshold then, closest first, as ``others_above`` ("id p=0.93 at 1.2 m; ...")."""
    rows = []
    for e in events.itertuples(index=False):
        now = _at(frames, e.t)
        oth = now[(now["track_id"].astype(str) != str(e.track_id))
                  & (now["probability"] >= threshold)].sort_values("distance_m")
        rows.append({"t": e.t, "kind": e.kind, "track_id": e.track_id,
                     "probability": e.probability, "distance_m": e.distance_m,
                     "reason": e.reason, "n_tracked": int(len(now)),
                     "others_above": "; ".join(f"{r.track_id} p={r.probability:.2f} at "
                                               f"{r.distance_m:.1f} m"
                                               for r in oth.itertuples(index=False))})
    return pd.DataFrame(rows, columns=["t", "kind", "track_id", "probability", "distance_m",
                                       "reason", "n_tracked", "others_above"])


def choose_crowded_engagement(frames: pd.DataFrame, events: pd.DataFrame, threshold: float,
                              *, min_people: int = 3) -> pd.Series:
    """The engagement of a whole-recording replay to show, by this rule: among the
    ``engage`` events at a frame where at least ``min_people`` people are tracked, the one
    with the most *other* people at or above ``threshold`` (the robot had to choose), then the
    most people tracked, then the earliest. Returns its `attention_table` row; raises
    ValueError naming the most people tracked at any engagement when none qualifies."""
    eng = events[events["kind"] == "engage"] if len(events) else events
    tab = attention_table(frames, eng, threshold)
    if not len(tab) or tab["n_tracked"].max() < min_people:
        most = int(tab["n_tracked"].max()) if len(tab) else 0
        raise ValueError(f"no engagement with at least {min_people} people tracked (the most "
                         f"at any of the {len(tab)} engagements: {most}); simulate a busier "
                         "recording (crowded_waiter walk_every_s) or lower min_people")
    tab = tab[tab["n_tracked"] >= min_people].copy()
    tab["n_others_above"] = [len(s.split("; ")) if s else 0 for s in tab["others_above"]]
    tab = tab.sort_values(["n_others_above", "n_tracked", "t"],
                          ascending=[False, False, True], kind="stable")
    return tab.iloc[0]


def crowded_scene(bundle, tracks: pd.DataFrame, data, *, length_s: float = 30.0,
                  min_people: int = 3, threshold: float | None = None) -> dict:
    """The robot among several people: the whole of ``tracks`` replayed through the
    predictor and the reaction policy (as the robot runs all along), then the ``length_s``
    window centred on the engagement chosen by `choose_crowded_engagement`. Returns the keys
    of `scene` (frames and events clipped to the window) plus ``chosen`` (that engagement's
    row), ``attention`` (`attention_table` of the window's events), ``max_together`` (most
    people tracked in one frame of the window) and ``rule`` (the choice, in words)."""
    pred = IntentionPredictor(bundle, threshold=threshold)
    policy = ReactionPolicy(model=pred)
    frames, events = replay(tracks, pred, policy)
    chosen = choose_crowded_engagement(frames, events, policy.threshold,
                                       min_people=min_people)
    t0, t1 = float(chosen["t"]) - length_s / 2, float(chosen["t"]) + length_s / 2
    fr = frames[(frames["t"] >= t0) & (frames["t"] <= t1)]
    ev = events[(events["t"] >= t0) & (events["t"] <= t1)].reset_index(drop=True)
    seqs = data.sequences
    inside = seqs[(seqs["t_end"] >= t0) & (seqs["t_start"] <= t1)]
    together = int(fr.groupby("t")["track_id"].nunique().max()) if len(fr) else 0
    return {"window": tracks[(tracks["t"] >= t0) & (tracks["t"] <= t1)], "frames": fr,
            "events": ev, "policy": policy, "table": engagement_table(ev, inside),
            "summary": engagement_summary(ev, inside), "note": "", "t0": t0, "t1": t1,
            "chosen": chosen, "attention": attention_table(fr, ev, policy.threshold),
            "max_together": together,
            "rule": (f"the engagement with at least {min_people} people tracked and the most "
                     "others at or above the threshold (then most people, then earliest), "
                     f"+-{length_s / 2:g} s")}


# ------------------------------------------------------------------------------------------
# ROS4HRI bags and the SSL figure
# ------------------------------------------------------------------------------------------

def ros4hri_comparison(bundle) -> tuple[pd.Series, pd.DataFrame]:
    """The 16 ROS4HRI engagement bags: our engagement baseline and ``bundle`` (a model
    trained on the simulated information robot) replayed over every bag. Returns the AUROC of
    ranking ENGAGED above DISENGAGED persons (baseline mean score; model mean and max
    probability) and the per-person table ``bag, person_id, expected, mean_score,
    mean_proba, max_proba``. The two-person bags' tf gives one frame two parents: the reader
    keeps the first and says so in the load report (its log warning is silenced here)."""
    with quiet_log():
        base = ros4hri.ros4hri_engagement_table()
        model_tab = ros4hri.ros4hri_model_table(bundle)
    tab = base[["bag", "person_id", "expected", "mean_score"]].merge(
        model_tab[["bag", "person_id", "mean_proba", "max_proba"]], on=["bag", "person_id"])
    auc = pd.Series({
        "engagement baseline (mean score)": ros4hri.ros4hri_ranking_auroc(base, "mean_score"),
        "info-trained LSTM f5 (mean probability)":
            ros4hri.ros4hri_ranking_auroc(model_tab, "mean_proba"),
        "info-trained LSTM f5 (max probability)":
            ros4hri.ros4hri_ranking_auroc(model_tab, "max_proba")},
        name=f"AUROC, ENGAGED above DISENGAGED ({len(tab)} persons)")
    return auc, tab


def load(spec: str, *, seed: int = 0, n_sequences: int | None = None):
    """`intent.dataset.load_dataset` through the reports' disk cache (`intent.study.data.load_data`):
    the full run's reports 00-06 have simulated and labelled the same scenario with the same
    seed and size already, so report 07 loads it instead of simulating it again. Returns a
    `intent.dataset.Dataset`."""

    sd = load_data(spec, seed=seed, n_sequences=n_sequences)
    return Dataset(str(spec), sd.labelled, sd.tracks, sd.simulated, sd.simulation)
