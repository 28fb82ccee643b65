"""Benchmark and audit of the simulator; figures to benchmarks/results/simulate.json.

    python benchmarks/bench_simulate.py              # timing, memory, counts, audit (~1 min)
    python benchmarks/bench_simulate.py --findings   # + a quick check of the paper's findings
                                                     #   with static classifiers (~10 min)

Generation time of the default coffee data set (3422 sequences) is wall-clock and CPU time of
``intent.simulate("coffee")`` in a fresh process (the machine is shared: the load average is
recorded next to it); the memory peak is the process's maximum resident set size right after
generation (``resource.getrusage``), before anything else runs.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time

import numpy as np

from intent.config import BENCH_DIR
from intent.dataset import label_simulation  # noqa: E402

PAPER_EDGES = (0.75, 1.0, 1.25, 2.0, 2.5, 3.0)


def _speed(samples, lag=5):
    g = samples.groupby("sequence_id")
    return np.hypot(g["x"].diff(lag), g["y"].diff(lag)) / g["t"].diff(lag)


def audit(sim, data) -> dict:
    """Counts, class balance, durations, speeds and label agreement of one simulation."""
    seq, s = data.sequences, data.samples
    dur = seq["t_end"] - seq["t_start"]
    s = s.assign(v=_speed(s))
    s["true_intent"] = s["track_id"].map(sim.truth.set_index("track_id")["true_intent"])
    passers = s[s["true_intent"] == "pass"]
    stance = s[(s["interacts"] == 1) & (np.hypot(s.x, s.y) < 0.7)]
    d = np.hypot(s.x, s.y)
    bins = np.bincount(np.digitize(d, PAPER_EDGES), minlength=7)
    q = lambda x: {k: round(float(v), 2) for k, v in  # noqa: E731
                   zip(("p10", "p50", "p90"), np.percentile(x, [10, 50, 90]))} if len(x) else {}
    out = {
        "tracks_rows": int(len(sim.tracks)), "tracks": int(sim.tracks["track_id"].nunique()),
        "people": int(sim.report.get("people", 0)),
        "sequences": int(len(seq)), "target_sequences": sim.report.get("target_sequences"),
        "sequence_difference": int(len(seq) - sim.report.get("target_sequences", len(seq))),
        "positive_sequences": int(seq["label"].sum()),
        "positive_sequence_fraction": round(float(seq["label"].mean()), 4),
        "samples": int(len(s)), "positive_sample_fraction": round(float(s["interacts"].mean()), 4),
        "duration_s_positive": q(dur[seq["label"] == 1]),
        "duration_s_negative": q(dur[seq["label"] == 0]),
        "passer_speed_median_mps": round(float(
            passers.groupby("sequence_id")["v"].median().median()), 3) if len(passers) else None,
        "stance_speed_median_mps": round(float(stance["v"].median()), 3) if len(stance) else None,
        "samples_per_paper_bin": bins.tolist(),
        "positive_fraction_per_paper_bin": [round(float(s["interacts"][np.digitize(d, PAPER_EDGES) == i].mean()), 3)
                                            if bins[i] else None for i in range(7)],
        "agreement": sim.agreement(data),
        "tracker": {k: sim.report[k] for k in ("id_switches", "long_losses", "position_jumps",
                                               "torso_flip_rows", "dropout_rows")
                    if k in sim.report},
    }
    if "day" in seq:
        out["sequences_per_day"] = seq["day"].value_counts().sort_index().tolist()
    if "recorded_hours" in sim.report:
        out["recorded_hours"] = round(sim.report["recorded_hours"], 2)
    return out


def findings(data, seed=0) -> dict:
    """Pooled and per-bin AUROC of static classifiers (5-fold by sequence) and a
    day-by-day self-supervised curve; a quick stand-in for the models notebook."""
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import GroupKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    from intent.features import feature_matrix
    S = data.samples
    y, g = S["interacts"].to_numpy(), S["sequence_id"].to_numpy()
    b = np.digitize(np.hypot(S.x, S.y), PAPER_EDGES)
    rng = np.random.default_rng(seed)
    cap = 80_000

    def model(name):
        if name == "lc":
            return make_pipeline(StandardScaler(), LogisticRegression(max_iter=300))
        return RandomForestClassifier(n_estimators=40, min_samples_leaf=30, n_jobs=1,
                                      random_state=seed)

    def per_bin(yy, pp, bb):
        return [float(roc_auc_score(yy[bb == i], pp[bb == i]))
                if len(set(yy[bb == i])) == 2 else float("nan") for i in range(7)]

    res = {}
    for m, sets in (("lc", ("f1", "f2", "f5")), ("rf", ("f1", "f2", "f3", "f5", "f6"))):
        for fs in sets:
            X = feature_matrix(S, fs)
            p = np.zeros(len(S))
            for tr, te in GroupKFold(5).split(X, y, g):
                if len(tr) > cap:
                    tr = rng.choice(tr, cap, replace=False)
                p[te] = model(m).fit(X[tr], y[tr]).predict_proba(X[te])[:, 1]
            pb = per_bin(y, p, b)
            res[f"{m}_{fs}"] = {"pooled": round(float(roc_auc_score(y, p)), 3),
                                "per_bin": [round(v, 3) for v in pb],
                                "mean_bin": round(float(np.nanmean(pb)), 3)}
            print(m, fs, res[f"{m}_{fs}"], flush=True)
    # self-supervised days: train on days < k, test on day k (rf, f5)
    X = feature_matrix(S, "f5")
    day = S["day"].to_numpy()
    curve = []
    for k in range(1, int(day.max()) + 1):
        tr, te = np.flatnonzero(day < k), np.flatnonzero(day == k)
        if len(tr) > cap:
            tr = rng.choice(tr, cap, replace=False)
        p = model("rf").fit(X[tr], y[tr]).predict_proba(X[te])[:, 1]
        curve.append(round(float(np.nanmean(per_bin(y[te], p, b[te]))), 3))
    res["ssl_rf_f5_mean_bin_by_day"] = curve
    print("ssl", curve, flush=True)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--findings", action="store_true", help="also run the findings check")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    from intent.simulate import simulate
    load0 = os.getloadavg()[0]
    c0, t0 = time.process_time(), time.perf_counter()
    sim = simulate("coffee", seed=args.seed)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    out = {"coffee_generation": {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
                                 "max_rss_mb": round(rss_mb, 1),
                                 "load_average_before": round(load0, 2),
                                 "load_average_after": round(os.getloadavg()[0], 2),
                                 "cores": os.cpu_count(), "limit_s": 30.0,
                                 "within_limit": wall <= 30.0}}
    print(json.dumps(out), flush=True)
    t1 = time.perf_counter()
    coffee = label_simulation(sim)
    out["coffee_label_s"] = round(time.perf_counter() - t1, 2)
    out["coffee"] = audit(sim, coffee)
    for sc in ("waiter", "info"):
        t2 = time.perf_counter()
        s2 = simulate(sc, seed=args.seed)
        out[f"{sc}_generation_s"] = round(time.perf_counter() - t2, 2)
        d2 = label_simulation(s2)
        out[sc] = audit(s2, d2)
        if sc == "info":
            out[sc]["participants"] = int(d2.sequences["participant"].nunique())
    if args.findings:
        out["findings"] = findings(coffee, args.seed)
    BENCH_DIR.mkdir(parents=True, exist_ok=True)
    path = BENCH_DIR / "simulate.json"
    path.write_text(json.dumps(out, indent=1, default=float))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
