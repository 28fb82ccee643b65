"""The study on real people: the paper's position-only protocol on the places of the public
pedestrian recordings (report ``08-real-recordings``).

The recordings in ``../shared/data`` (UCY Zara 01/02, ETH Hotel; see :mod:`intent.places`)
have positions only, at 2.5 Hz: no torso or head yaw. So the study runs on f1 (distance) and
f3 (position x, y in the place's robot frame, metres) only; f2, f4-f6 and the engagement
baseline (which needs head yaw) are not available. Everything else is the simulated study's
protocol, called through the same functions:

* the ablation (:func:`intent.evaluate.run_feature_ablation`, LC, RF, MLP, LSTM on f1 and f3,
  with the controls of intent.evaluate.CONTROLS), pooled and per distance
  bin, with bootstrap intervals; the bins are the paper's seven unless one of them lacks a
  class on the place's scored samples, then neighbouring bins are merged (:func:`adapt_bins`);
* the sequence level (:func:`intent.study.sequence_study`, the LSTM on f3);
* self-supervised "days" (:func:`intent.evaluate.ssl_days`): consecutive time slices, in
  recording order then time (a ``day`` column holds the recording's index);
* transfer across places (:func:`intent.evaluate.transfer`);
* the paper's position-only claims (:data:`intent.study.claims.REAL_CLAIMS`) on headlines shaped
  like the simulated notebooks' (:func:`claims_headlines`).

Only places with at least :data:`intent.places.MIN_POSITIVES` positive sequences are studied;
the others are listed with their counts (:func:`counts_table`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import evaluate as ev
from .. import places as _places
from ..config import (DEFAULT_RATE_HZ, QUICK_PLACE_SEQUENCES, QUICK_PLACES,
                      SHARED_DATA_DIR)
from . import claims as _claims
from . import headlines, plots
from .before_arrival import anticipation_ablation
from .data import StudyData
from .sequence_experiment import controls_sequence_table, sequence_block, sequence_study, view_blocks
from .ssl_checks import ssl_controls
from .realplaces import transfer_summary


#: the classifiers of the paper; the engagement heuristic needs head yaw, which the
#: recordings lack
MODELS = ("lc", "rf", "mlp", "lstm")
#: the feature sets position-only data support: f1 distance, f3 position (x, y)
FEATURE_SETS = ("f1", "f3")
#: the sequence-level and SSL model: the paper's LSTM, on its richest available set
SEQUENCE_MODEL = ("lstm", "f3")
#: the transfer comparisons: name -> (model, feature set)
TRANSFER_CONFIGS = {"lstm_f3": ("lstm", "f3"), "lstm_f1": ("lstm", "f1"), **ev.CONTROLS}


def missing_data_message(data_dir=None) -> str | None:
    """None when the shared recordings are there, else why the report is skipped."""
    root = Path(data_dir if data_dir is not None else SHARED_DATA_DIR)
    needed = sorted({p.recording for name in _places.list_places()
                     for p in _places.place_parts(_places.get_place(name))})
    missing = [r for r in needed if not (root / r / "obsmat.txt").exists()]
    if not missing:
        return None
    return (f"the real recordings are not available: {', '.join(missing)} missing under {root} "
            "(they live in ../shared/data next to the checkout; set INTENT_SHARED_DATA to "
            "their directory). The study on real people is skipped.")


def view_counts(lab) -> dict:
    """Positives with a sample before arrival within 1 m (:func:`intent.evaluate.
    anticipation_view`), ``positives_before_arrival``, and ``negatives_before_arrival``."""
    _, c = ev.anticipation_view(lab.samples.assign(proba=0.0), lab.sequences)
    return {"positives_before_arrival": c["n_positive"],
            "negatives_before_arrival": c["n_negative"]}


def counts_table(data_dir=None, rate_hz: float = DEFAULT_RATE_HZ) -> pd.DataFrame:
    """Every shipped place with its counts (:func:`intent.places.counts_of`), its positives on
    the anticipation view beside them (:func:`view_counts`) and whether it is studied here;
    indexed by place."""
    msg = missing_data_message(data_dir)
    if msg:
        return pd.DataFrame({"note": [msg]})
    table = _places.place_counts(rate_hz=rate_hz, data_dir=data_dir, extra=view_counts)
    return table.set_index("place")[[
        "recording", "rule", "sequences", "positives", "positives_before_arrival", "negatives",
        "samples", "duration_s", "fragments_dropped", "status"]]


def adapt_bins(samples: pd.DataFrame, bins=ev.PAPER_BINS) -> tuple[tuple, str]:
    """The distance bins (metres, [lo, hi)) for these samples: ``bins`` when each holds both
    classes among the scored samples, else the empty or one-class bins merged with their
    neighbour (the next one; the last with the previous one) until every bin holds both.
    Returns ``(bins, note)``; the note says what was merged (or that the paper's bins hold)."""
    s = samples[samples["scored"]] if "scored" in samples else samples
    d = np.hypot(s["x"].to_numpy(float), s["y"].to_numpy(float))
    y = s["interacts"].to_numpy()
    out = [tuple(b) for b in bins]

    def ok(b):
        m = (d >= b[0]) & (d < b[1])
        return bool(y[m].any() and (~y[m].astype(bool)).any())

    merged = []
    while len(out) > 1 and not all(ok(b) for b in out):
        i = next(k for k, b in enumerate(out) if not ok(b))
        j = i + 1 if i + 1 < len(out) else i - 1
        lo, hi = min(i, j), max(i, j)
        merged.append(f"{out[lo][0]:g}-{out[lo][1]:g} m + {out[hi][0]:g}-{out[hi][1]:g} m")
        out[lo:hi + 1] = [(out[lo][0], out[hi][1])]
    if not merged:
        return tuple(out), (f"the paper's {len(out)} distance bins all hold both classes here: "
                            "used unchanged")
    return tuple(out), (f"bins merged because one lacked a class: {'; '.join(merged)} "
                        f"({len(out)} bins instead of {len(bins)})")


def place_data(name, rate_hz: float = DEFAULT_RATE_HZ, *, data_dir=None, max_sequences: int | None = None,
               segment_radius_m: float | None = None):
    """The place's self-labelled sequences as a :class:`intent.study.StudyData` (real data:
    no truth), with a ``day`` column on samples and sequences: the index of the recording in
    the place's order, so that :func:`intent.evaluate.day_groups` slices recording after
    recording, each in time order. ``max_sequences`` (quick mode): at most that many, every
    k-th in that order (``info["subsampled"]`` says how many of how many); segmented within
    ``segment_radius_m`` (m; default the place's social radius)."""
    data, info = _places.load_place(name, rate_hz, data_dir=data_dir,
                                    segment_radius_m=segment_radius_m)
    order = {p.recording: i for i, p in enumerate(_places.place_parts(info["place"]))}
    for df in (data.samples, data.sequences):
        df["day"] = df["recording"].map(order).astype(int)
    n = len(data.sequences)
    if max_sequences is not None and n > max_sequences:
        seqs = data.sequences.sort_values(["day", "t_start"])
        keep = seqs["sequence_id"].to_numpy()[::int(np.ceil(n / max_sequences))]
        data = data.subset(keep)
        info = {**info, "subsampled": f"{len(keep)} of {n} sequences (every "
                                      f"{int(np.ceil(n / max_sequences))}th, quick mode)"}
    return StudyData(name=str(info["place"].name), data=data, tracks=info["tracks"],
                     simulated=False, spec=str(info["place"].name), events=info["events"]), info


@dataclass
class PlaceStudy:
    """Everything the report shows for one place (see :func:`study_place`)."""

    name: str
    data: object                      # intent.study.StudyData
    info: dict
    bins: tuple
    bins_note: str
    table: pd.DataFrame               # run_feature_ablation
    preds: dict
    sequence: object                  # SequenceMetrics of the LSTM on f3
    sequence_headline: dict
    sequence_controls: dict
    ssl: pd.DataFrame
    ssl_controls: dict
    counts: dict = field(default_factory=dict)
    view_table: pd.DataFrame | None = None   # the ablation on the anticipation view
    sequence_pred: pd.DataFrame | None = None   # the LSTM on f3, out of fold
    entries: pd.DataFrame | None = None      # intent.places.entries_table

    def headlines(self) -> dict:
        return claims_headlines(self)


def study_place(run, name, *, seed: int = 0, data_dir=None) -> PlaceStudy:
    """The whole protocol on one place, with the run's protocol sizes (``run.setting``:
    folds, bootstrap replicates, SSL days and runs), models (``run.model``) and seed (the
    ablation takes the run's ``SEED``; pass the same ``seed``)."""
    quick = bool(run.params.get("QUICK"))
    with _places.quiet_loads():          # counts_table has shown their load messages
        sd, info = place_data(name, data_dir=data_dir,
                              max_sequences=QUICK_PLACE_SEQUENCES if quick else None)
    if info.get("subsampled"):
        run.note(f"{info['place'].name}: {info['subsampled']}; the counts table shows them all.")
    run.add_source(sd, description=f"RECORDED data: {sd.description}")
    lab = sd.labelled
    bins, note = adapt_bins(lab.samples)
    n_folds = run.setting("n_folds")
    table, preds = run.ablation(sd, list(MODELS), list(FEATURE_SETS), n_folds=n_folds,
                                n_boot=run.setting("n_boot"), bins=bins, return_predictions=True)
    view_table = anticipation_ablation(preds, lab, n_boot=run.setting("n_boot"),
                                              seed=seed, bins=bins)
    model, fs = SEQUENCE_MODEL
    pred, sm, h, ctl = sequence_study(lab, run.model(model), fs, n_folds=n_folds,
                                             seed=seed, n_boot=run.setting("n_boot_seq"))
    n_days, n_runs = run.setting("n_days"), run.setting("n_runs")
    ssl = ev.ssl_days(lab, run.model(model), fs, n_days=n_days, n_runs=n_runs, seed=seed,
                      bins=bins)
    ssl.attrs["model"] = model
    ssl_ctl = ssl_controls(lab, n_days=n_days, n_runs=n_runs, seed=seed, bins=bins)
    counts = {**_places.counts_of(lab, info), **view_counts(lab)}
    return PlaceStudy(str(info["place"].name), sd, info, bins, note, table, preds, sm, h, ctl,
                      ssl, ssl_ctl, counts, view_table, pred,
                      _places.entries_table(lab, info, data_dir))


def studied_names(run, names=None, *, counts: pd.DataFrame | None = None,
                  data_dir=None) -> list:
    """The places to study: ``names`` (place names, sidecar paths), else every qualifying one
    (from ``counts`` = :func:`counts_table` if given; quick mode: :func:`_quick_places`);
    empty, noted, without the recordings."""
    msg = missing_data_message(data_dir)
    if msg:
        run.note(msg)
        return []
    if names is None:
        names = (counts.index[counts["status"] == "used"].tolist()
                 if counts is not None and "status" in counts
                 else _places.qualifying_places(data_dir=data_dir))
        if run.params.get("QUICK"):
            names = _quick_places(run, names, counts)
    return list(names)


def study_places(run, names=None, *, counts=None, seed: int = 0, data_dir=None) -> dict:
    """:func:`study_place` of each of :func:`studied_names`, keyed by the place's name."""
    return {s.name: s for s in (study_place(run, n, seed=seed, data_dir=data_dir) for n in
                                studied_names(run, names, counts=counts, data_dir=data_dir))}


def _quick_places(run, names: list, counts: pd.DataFrame | None) -> list:
    """Quick mode: the qualifying places of :data:`QUICK_PLACES` (or, when none of them
    qualifies, as many of the first ones); the rest are left to the full run, noted."""
    kept = [n for n in names if n in QUICK_PLACES] or list(names[:len(QUICK_PLACES)])
    later = [n for n in names if n not in kept]
    if later:
        run.note(f"quick mode studies {len(kept)} of the {len(names)} qualifying places "
                 f"({', '.join(kept)}: between them every code path); "
                 f"{', '.join(later)} only in the full run.")
        if counts is not None and "status" in counts:
            counts.loc[later, "status"] = "qualifies: studied in the full run only (quick mode)"
    return kept


# ------------------------------------------------------------------------------------------
# tables and figures (one call per notebook cell)
# ------------------------------------------------------------------------------------------

def _none_note(studies) -> pd.DataFrame | None:
    if studies:
        return None
    return pd.DataFrame({"note": ["no place studied (recordings absent or no place with "
                                  f"{_places.MIN_POSITIVES} positive sequences)"]})


def _by_place(studies, fn) -> pd.DataFrame:
    empty = _none_note(studies)
    if empty is not None:
        return empty
    return pd.concat({name: fn(s) for name, s in studies.items()}, names=["place"])


def bins_table(studies) -> pd.DataFrame:
    """Per place: the distance bins used (metres) and why."""
    empty = _none_note(studies)
    if empty is not None:
        return empty
    return pd.DataFrame({name: {"bins (m)": ", ".join(
        f"{lo:g}-{hi:g}" if np.isfinite(hi) else f">={lo:g}" for lo, hi in s.bins),
        "note": s.bins_note} for name, s in studies.items()}).T


def trajectories(studies, *, seed: int = 0) -> None:
    """One trajectory map by label per place (the place's robot frame, metres)."""
    for name, s in studies.items():
        fig = plots.trajectory_map(s.data, seed=seed)
        fig.suptitle(f"{name}: trajectories in the place's frame (square: the place; solid: "
                     "1 m; dashed: 4 m)")
        plots.figure(fig, f"{name}: real trajectories in the place's frame (metres), by label, "
                          "with the 1 m and 4 m circles.")


def auroc_tables(studies, metric: str = "pooled_auroc") -> pd.DataFrame:
    """Models x {f1, f3} of ``metric`` with 95% intervals, one block per place (the paper's
    Table 2 beside the pooled AUROC)."""
    return _by_place(studies, lambda s: plots.auroc_table(s.table, metric))


def per_bin_figures(studies) -> None:
    """The paper's Fig. 3 on each place (its bins)."""
    for name, s in studies.items():
        fig = plots.per_bin_grid(s.table)
        fig.suptitle(f"{name}: AUROC within distance bins (f1, f3); dotted: chance")
        plots.figure(fig, f"{name}: AUROC within each distance bin and their mean, per model "
                          "(rows) on f1 and f3, with 95% intervals where computed.")


def controls_tables(studies) -> pd.DataFrame:
    """The controls beside the best model, per place."""
    return _by_place(studies, lambda s: plots.controls_table(s.table))


def sequence_figures(studies) -> None:
    """The paper's Fig. 4 on each place: sequence ROC with the controls, precision, recall
    and advance time against the threshold (the LSTM on f3)."""
    for name, s in studies.items():
        plots.figure(plots.sequence_level(s.sequence, title=f"{name}: LSTM on f3, cross-validated",
                                          controls=s.sequence_controls),
                     f"{name}: sequence ROC of the LSTM on f3 with the controls; recall, "
                     "precision and advance time against the threshold; distance at the "
                     "decision.")


def sequence_tables(studies) -> pd.DataFrame:
    """The LSTM on f3 and the controls at sequence level, per place."""
    return _by_place(studies, lambda s: controls_sequence_table(s.sequence_headline))


def ssl_figures(studies) -> None:
    """The paper's Fig. 5 on each place (days = consecutive time slices)."""
    for name, s in studies.items():
        fig = plots.ssl_boxplots(s.ssl, paper_steep=False)
        fig.axes[0].set_title(f"{name}: SSL over {s.ssl['day'].nunique()} days (consecutive "
                              f"time slices), {s.ssl['run'].nunique()} runs, LSTM on f3",
                              fontsize=10)
        plots.figure(fig, f"{name}: mean AUROC within the distance bins of each day's model "
                          "over the shuffled runs (days: consecutive time slices).")


def ssl_tables(studies) -> pd.DataFrame:
    """Median AUROC per day beside the controls, per place."""
    return _by_place(studies, lambda s: plots.ssl_controls_table(s.ssl, s.ssl_controls))


# ------------------------------------------------------------------------------------------
# transfer across places
# ------------------------------------------------------------------------------------------

def transfer_pairs(studies, data_dir=None) -> list[tuple[str, str]]:
    """Which (train place, test place) pairs to run: every ordered pair of studied places
    (name -> a :class:`PlaceStudy` or a dict with its ``info``) from different recordings; with one studied place that pools recordings, its parts
    (one recording each) both ways."""
    names = list(studies)
    place = {n: (v.info if hasattr(v, "info") else v["info"])["place"]
             for n, v in studies.items()}
    pairs = [(a, b) for a in names for b in names if a != b
             and not {p.recording for p in _places.place_parts(place[a])}
             & {p.recording for p in _places.place_parts(place[b])}]
    if pairs or not names:
        return pairs
    parts = [p.name for p in _places.place_parts(place[names[0]])]
    return [(a, b) for a in parts for b in parts if a != b]


def transfer_study(run, studies, *, seed: int = 0, data_dir=None) -> dict:
    """Train on all of one place, test on another (:func:`intent.evaluate.transfer`) for the
    LSTM on f3, the LSTM on f1 and the controls. Returns ``{"train -> test": {config:
    sequence block (auroc, operating point, curve)}}`` with each pair's counts under
    ``"counts"``."""
    out = {}
    for a, b in transfer_pairs(studies, data_dir):
        train = studies[a].data.labelled if a in studies else place_data(a, data_dir=data_dir)[0].labelled
        test = studies[b].data.labelled if b in studies else place_data(b, data_dir=data_dir)[0].labelled
        block = {"counts": {"train_sequences": int(len(train.sequences)),
                            "train_positives": int(train.sequences["label"].sum()),
                            "test_sequences": int(len(test.sequences)),
                            "test_positives": int(test.sequences["label"].sum())}}
        n_boot, preds = run.setting("n_boot_seq"), {}
        for name, (m, fs) in TRANSFER_CONFIGS.items():
            t = ev.transfer(train, test, run.model(m), fs, seed=seed)
            blk = sequence_block(t.predictions, test.sequences,
                                        n_boot=n_boot if name == "lstm_f3" else 0, seed=seed)[1]
            blk.update(pooled_auroc=t.pooled_auroc, mean_bin_auroc=t.mean_bin_auroc)
            block[name], preds[name] = blk, t.predictions
        # the same decisions before arrival within 1 m (presence controls: zero there)
        for name, v in view_blocks(preds, test.sequences, n_boot=n_boot,
                                          seed=seed).items():
            block[name]["anticipation_view"] = v
        out[f"{a} -> {b}"] = block
    return out


def transfer_table(tr: dict) -> pd.DataFrame:
    """Sequence AUROC (95% CI for the LSTM on f3), pooled and mean per-bin AUROC, and the
    operating point, per pair and configuration."""
    if not tr:
        return pd.DataFrame({"note": ["no transfer pair (no place studied)"]})
    rows = {}
    for pair, block in tr.items():
        c = block["counts"]
        for name, h in block.items():
            if name == "counts":
                continue
            op, ci = h.get("operating") or {}, h.get("auroc_ci")
            view = h.get("anticipation_view") or {}
            vci = view.get("auroc_ci")
            rows[(pair, name)] = {
                "train seq (pos)": f"{c['train_sequences']} ({c['train_positives']})",
                "test seq (pos)": f"{c['test_sequences']} ({c['test_positives']})",
                "sequence AUROC": h.get("auroc"),
                "95% CI": f"{ci[0]:.3f}-{ci[1]:.3f}" if ci else "-",
                "before arrival: sequence AUROC": ("zero there" if name in ev.PRESENCE_CONTROLS
                                                   else view.get("auroc")),
                "before arrival: 95% CI": f"{vci[0]:.3f}-{vci[1]:.3f}" if vci else "-",
                "pooled AUROC": h.get("pooled_auroc"), "mean per-bin AUROC": h.get("mean_bin_auroc"),
                "operating threshold": op.get("threshold"), "precision there": op.get("precision"),
                "advance there (s)": op.get("advance_time_s")}
    out = pd.DataFrame(rows).T
    out.index.names = ["train -> test", "scores"]
    return out.map(lambda v: round(v, 3) if isinstance(v, float) else v)


# ------------------------------------------------------------------------------------------
# claims and headline
# ------------------------------------------------------------------------------------------

def claims_headlines(s: PlaceStudy) -> dict:
    """The place's numbers shaped like the simulated notebooks' headlines (``03-per-bin-auroc``,
    ``04-sequence-level``, ``05-ssl-days``, and ``02-feature-ablation``), for
    :mod:`intent.study.claims`."""
    return {"02-feature-ablation": headlines.headline_ablation(s.table, s.view_table),
            "03-per-bin-auroc": headlines.headline_per_bin(s.table, None, s.view_table),
            "04-sequence-level": headlines.headline_sequence_level(s.sequence,
                                                                study=s.sequence_headline),
            "05-ssl-days": headlines.headline_ssl(s.ssl, s.ssl_controls)}


def _controls_text(c: dict) -> str:
    return "; ".join(f"{x['name']}: {x.get('text') or x.get('measured')} -> rule "
                     f"{'holds' if x['rule_holds'] else 'fails'}"
                     for x in c.get("controls") or [] if x.get("rule_holds") is not None)


def claims_table(studies) -> pd.DataFrame:
    """The position-only claims (:data:`intent.study.claims.REAL_CLAIMS`) per place, on the
    paper's protocol and before arrival within 1 m (the anticipation view): measured, the
    controls, the verdict."""
    empty = _none_note(studies)
    if empty is not None:
        return empty
    rows = {}
    for name, s in studies.items():
        for c in _claims.evaluate_claims(s.headlines(), _claims.REAL_CLAIMS):
            a = c.get("anticipation") or {}
            rows[(name, c["id"])] = {
                "claim": c["claim"], "measured": c["measured_text"],
                "controls": _controls_text(c) or "none computed", "verdict": c["verdict"],
                "before arrival: measured": a.get("measured_text") or "-",
                "before arrival: controls": _controls_text(a) or "none computed",
                "before arrival: verdict": a.get("verdict") or
                                           (c.get("anticipation_why") or "no reading"),
                "rule": c["rule"]}
    out = pd.DataFrame(rows).T
    out.index.names = ["place", "claim"]
    return out


def headline(studies, counts: pd.DataFrame | None, transfer: dict | None,
             skipped: str | None = None, ros4hri: pd.DataFrame | None = None) -> dict:
    """Headline of 08-real-recordings: per place its counts, bins, the claims' headlines
    (read by the index's second claims table) and the claims' verdicts; the left-out places
    with their counts; the transfer blocks."""
    places, summary = {}, {}
    for name, s in studies.items():
        heads = s.headlines()
        rows = _claims.evaluate_claims(heads, _claims.REAL_CLAIMS)
        pm = heads["03-per-bin-auroc"]["per_bin_mean"]
        places[name] = {
            "counts": s.counts, "bins": [list(b) for b in s.bins], "bins_note": s.bins_note,
            "claims_headlines": heads,
            "claims": {r["id"]: {"verdict": r["verdict"], "measured": r["measured"],
                                 "measured_text": r["measured_text"],
                                 "anticipation": {k: (r.get("anticipation") or {}).get(k)
                                                  for k in ("verdict", "measured",
                                                            "measured_text")}}
                       for r in rows},
            "numbers": {"pooled_auroc": heads["02-feature-ablation"]["pooled_auroc"],
                        "per_bin_mean": pm,
                        "sequence_auroc": heads["04-sequence-level"]["sequence_auroc"],
                        "ssl_median_by_day": heads["05-ssl-days"]["median_by_day"]}}
        summary[f"{name}: sequences (positive; before arrival)"] = \
            f"{s.counts['sequences']} ({s.counts['positives']}; " \
            f"{s.counts.get('positives_before_arrival')})"
        summary[f"{name}: mean per-bin AUROC LSTM f1 / f3"] = \
            f"{(pm.get('lstm') or {}).get('f1', float('nan')):.3f} / " \
            f"{(pm.get('lstm') or {}).get('f3', float('nan')):.3f}"
        summary[f"{name}: claims holding"] = ", ".join(
            r["id"] for r in rows if r["verdict"] == "holds") or "none"
    left = []
    if counts is not None and "status" in counts:
        for name, r in counts[~counts["status"].eq("used")].iterrows():
            left.append({"place": name, "recording": r["recording"],
                         "sequences": int(r["sequences"]), "positives": int(r["positives"]),
                         "status": r["status"]})
    if skipped:
        summary = {"skipped": skipped}
    bags = (ros4hri.iloc[:, 0].to_dict() if ros4hri is not None and "note" not in ros4hri
            else {})
    return {"places": places, "left_out": left, "transfer": transfer or {},
            "transfer_summary": transfer_summary(transfer or {}),
            "ros4hri": {"auroc": bags, "what": None if ros4hri is None else
                        str(ros4hri.columns[0])},
            "skipped": skipped, "min_positives": _places.MIN_POSITIVES, "summary": summary}


__all__ = ["MODELS", "FEATURE_SETS", "SEQUENCE_MODEL", "TRANSFER_CONFIGS", "PlaceStudy",
           "missing_data_message", "counts_table", "adapt_bins", "place_data", "study_place",
           "studied_names", "study_places", "bins_table", "trajectories", "auroc_tables", "per_bin_figures",
           "controls_tables", "sequence_figures", "sequence_tables", "ssl_figures",
           "ssl_tables", "transfer_pairs", "transfer_study", "transfer_table",
           "claims_headlines", "claims_table", "headline"]
