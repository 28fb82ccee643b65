"""Shared test helpers: hand-built tracks with known answers."""
from __future__ import annotations

# intent first: it pins the arithmetic (intent.arithmetic) before numpy and torch load, so that
# a bare `pytest` computes with the same kernels as `make test` (which launches it pinned)
import intent  # noqa: F401  isort:skip

import numpy as np
import pandas as pd
import pytest

from intent.config import SHARED_DATA_DIR


def walker(*, track_id=1, speed=1.2, x0=5.0, x_stop=0.5, stand_s=6.0, rate_hz=30.0, t0=0.0,
           y=0.0, yaw=np.pi):
    """A person walking straight at the robot along y = const, then standing at x_stop."""
    t1 = np.arange(0.0, (x0 - x_stop) / speed, 1.0 / rate_hz)
    x1 = x0 - speed * t1
    t2 = np.arange(t1[-1] + 1.0 / rate_hz, t1[-1] + stand_s, 1.0 / rate_hz)
    t = np.r_[t1, t2] + t0
    x = np.r_[x1, np.full(len(t2), x_stop)]
    return pd.DataFrame({"track_id": track_id, "t": t, "x": x, "y": y,
                         "torso_yaw": yaw, "head_yaw": yaw})


def passer(*, track_id=2, speed=1.3, lateral=3.0, rate_hz=30.0, t0=0.0, span=6.0):
    """A person crossing in front of the robot at x = lateral, walking along +y."""
    t = np.arange(0.0, 2 * span / speed, 1.0 / rate_hz)
    return pd.DataFrame({"track_id": track_id, "t": t + t0, "x": lateral, "y": -span + speed * t,
                         "torso_yaw": np.pi / 2, "head_yaw": np.pi / 2})


@pytest.fixture
def ucy_dir():
    d = SHARED_DATA_DIR / "ucy_zara"
    if not d.exists():
        pytest.skip(f"real-data test needs the UCY Zara data in {d} (../shared is absent)")
    return d


def claim_headlines() -> dict:
    """Headlines of a run in which every claim's rule holds and every control's fails (the
    numbers are constructed, not measured); tests perturb one number at a time."""
    import copy

    from intent.study import paper

    f5 = [0.65, 0.67, 0.70, 0.75, 0.80, 0.85, 0.86]
    grid = {}
    for m in paper.PAPER_MODELS:
        lift = 0.02 if m == "lstm" else 0.0
        grid[m] = {"f1": [0.5] * 7, "f2": [0.55] * 7, "f3": [0.55] * 7,
                   "f4": [v - 0.01 + lift for v in f5], "f5": [v + lift for v in f5],
                   "f6": [v + 0.01 + lift for v in f5]}
    grid["random"] = {"control": [0.5] * 7}
    grid["time_since_start"] = {"control": [0.52] * 7}
    # the presence controls: sharp below 1 m, blind beyond (every bin near chance on average)
    grid["dwell_so_far"] = {"control": [0.56, 0.55, 0.5, 0.5, 0.5, 0.5, 0.5]}
    grid["still_near"] = {"control": [0.55, 0.54, 0.5, 0.5, 0.5, 0.5, 0.5]}
    mean = {m: {f: sum(v) / 7 for f, v in row.items()} for m, row in grid.items()}
    mean["lstm"]["f1"] = 0.62
    mean_ci = {m: {f: [v - 0.04, v + 0.04] for f, v in row.items()} for m, row in mean.items()}
    pooled = {m: {f: 0.93 for f in paper.PAPER_FEATURE_SETS} for m in paper.PAPER_MODELS}
    pooled_ci = {m: {f: [paper.TABLE2_POOLED_AUROC[m][f] - 0.02,
                         paper.TABLE2_POOLED_AUROC[m][f] + 0.02] for f in row}
                 for m, row in pooled.items()}
    pooled.update(random={"control": 0.5}, time_since_start={"control": 0.6},
                  dwell_so_far={"control": 0.7}, still_near={"control": 0.68})
    pooled_ci.update(random={"control": [0.48, 0.52]},
                     time_since_start={"control": [0.57, 0.63]},
                     dwell_so_far={"control": [0.67, 0.73]}, still_near={"control": [0.65, 0.71]})

    def seq(auroc, advance, ci=None, curve=(8.0, 6.0, 2.0), at=None):
        return {"auroc": auroc, "sequence_auroc": auroc, "auroc_ci": ci,
                "sequence_auroc_ci": ci, "thresholds": [0.1, 0.5, 0.9],
                "mean_advance_s": list(curve),
                "operating": {"threshold": 0.5, "tpr": 0.95, "precision": 0.8,
                              "advance_time_s": advance, "advance_before_entry_s": 1.0,
                              "share_before_entry": 0.6},
                "at_threshold": at or {}}

    flat = (5.0, 5.5, 6.0)
    robot_seq = {"lstm_f5": seq(0.95, 4.0), "lstm_f1": seq(0.80, 2.5),
                 "closest_approach": seq(0.75, 2.0), "random": seq(0.5, 2.5, curve=flat),
                 "time_since_start": seq(0.55, 2.0, curve=flat),
                 "elapsed": seq(0.6, 2.0, curve=flat), "dwell_so_far": seq(0.78, 1.0),
                 "still_near": seq(0.76, 0.8)}
    t_ctl = {"lstm_f1": seq(0.80, 2.5, at={"tpr": 0.9, "precision": 0.7,
                                           "advance_time_s": 2.0}),
             "random": seq(0.5, 2.9, curve=flat, at={"tpr": 1.0, "precision": 0.5,
                                                     "advance_time_s": 2.0}),
             "closest_approach": seq(0.7, 2.0, at={"tpr": 1.0, "precision": 0.6,
                                                   "advance_time_s": 1.5}),
             "time_since_start": seq(0.55, 2.0, curve=flat, at={"tpr": 0.8, "precision": 0.5,
                                                                "advance_time_s": 1.0}),
             "elapsed": seq(0.62, 2.0, curve=flat, at={"tpr": 0.9, "precision": 0.55,
                                                       "advance_time_s": 1.0}),
             "dwell_so_far": seq(0.8, 1.0, curve=flat, at={"tpr": 0.6, "precision": 0.7,
                                                           "advance_time_s": 0.5}),
             "still_near": seq(0.79, 0.8, curve=flat, at={"tpr": 0.5, "precision": 0.7,
                                                          "advance_time_s": 0.4})}
    def lead(config, auroc3, scenario=None, n3=30):
        base = {"config": config, "recall": 0.7, "fpr": 0.2, "threshold": 0.5,
                "n_negative": 200, "n_negative_left_out": 0, "zero_by_construction": False,
                **({"scenario": scenario} if scenario else {})}
        return [{**base, "lead_s": 0.0, "auroc": auroc3 + 0.05, "n_positive": 60,
                 "n_positive_left_out": 0, "enough": True},
                {**base, "lead_s": 3.0, "auroc": auroc3, "n_positive": n3,
                 "n_positive_left_out": 60 - n3, "enough": n3 >= 10}]

    def record(predictor, place, h, auc, det, n=30):
        return {"place": place, "source": "simulated", "predictor": predictor,
                "setting": "in_place", "horizon_s": h, "window_s": 2.0, "auroc_matched": auc,
                "auroc_ci": [auc - 0.05, auc + 0.05], "detected_at_fa10": det,
                "median_lead_s": 4.0, "n_interacting": n, "n_passers": 200,
                "n_interacting_left_out": 60 - n, "enough": n >= 10}

    def meeting(place):
        """Anticipation records at 0 and 3 s: the model ahead of every control."""
        return [record(p, place, h, a + (0.05 if h == 0 else 0.0), d)
                for p, a, d in (("lstm_f5", 0.8, 0.5), ("lstm_f1", 0.6, 0.2),
                                ("random", 0.5, 0.1), ("elapsed", 0.55, 0.15),
                                ("closest_fixed", 0.65, 0.25), ("cv_min_distance", 0.66, 0.3),
                                ("heading", 0.6, 0.2), ("entry_position", 0.62, 0.2))
                for h in (0.0, 3.0)]

    def leads(scenario=None):
        return [r for cfg, a in (("lstm_f5", 0.8), ("lstm_f1", 0.6), ("random", 0.5),
                                 ("elapsed", 0.55), ("closest_approach", 0.65))
                for r in lead(cfg, a, scenario)]

    heads = {
        "01-labeling": {"label_quality": {
            "heuristic": {"precision": 0.9, "recall": 0.95, "n_positive": 400},
            "reach_1m": {"precision": 0.6, "recall": 0.99, "n_positive": 700},
            "random": {"precision": 0.3, "recall": 0.3, "n_positive": 400}}},
        "02-feature-ablation": {"pooled_auroc": pooled, "pooled_auroc_ci": pooled_ci},
        "03-per-bin-auroc": {
            "per_bin_mean": mean, "per_bin_mean_ci": mean_ci, "per_bin_auroc": grid,
            "velocity_test": {"lstm": {"difference": 0.005, "low": -0.01, "high": 0.02,
                                       "p_value": 0.4, "n_boot": 1000,
                                       "equivalence": {"margin": 0.02, "low": -0.007,
                                                       "high": 0.017, "p": 0.02, "level": 0.9,
                                                       "equivalent": True}},
                              "mlp": {"difference": 0.05, "low": 0.03, "high": 0.07,
                                      "p_value": 0.0005, "n_boot": 1000,
                                      "equivalence": {"margin": 0.02, "low": 0.034,
                                                      "high": 0.066, "p": 1.0, "level": 0.9,
                                                      "equivalent": False}}}},
        "04-sequence-level": {
            "sequence_auroc": 0.8, "sequence_auroc_ci": [0.75, 0.85],
            "thresholds": [0.1, 0.5, 0.9], "mean_advance_s": [8.0, 6.0, 2.0],
            "operating": seq(0.8, 4.0)["operating"],
            "controls": {"random": seq(0.5, 2.0, [0.45, 0.55], flat),
                         "time_since_start": seq(0.5, 2.0, [0.44, 0.56], flat),
                         "elapsed": seq(0.52, 2.0, [0.45, 0.58], flat),
                         "closest_approach": seq(0.53, 2.0, [0.46, 0.6], flat),
                         "dwell_so_far": seq(0.51, 2.5, [0.44, 0.58], flat),
                         "still_near": seq(0.5, 2.5, [0.43, 0.57], flat)}},
        "05-ssl-days": {"days": list(range(10)),
                        # steep to day 4, then reduced returns: a knee at 4 x 340 sequences
                        "median_by_day": [0.5, 0.62, 0.66, 0.70, 0.74, 0.745, 0.75, 0.755,
                                          0.76, 0.765],
                        "n_train_sequences": [0] + [340 * k for k in range(1, 10)],
                        "controls": {"random": {"median_by_day": [0.5] * 10},
                                     "time_since_start": {"median_by_day": [0.5] + [0.52] * 9},
                                     "dwell_so_far": {"median_by_day": [0.5] + [0.51] * 9},
                                     "still_near": {"median_by_day": [0.5] * 10}}},
        "06-robot-scenarios": {
            "waiter_auroc_by_day": {"0": 0.5, "1": 0.86, "2": 0.93, "3": 0.95},
            "waiter_auroc_ci_by_day": {"1": [0.8, 0.9], "2": [0.9, 0.96], "3": [0.92, 0.97]},
            "waiter_controls": {"lstm_f1": {"0": 0.5, "1": 0.7, "2": 0.75, "3": 0.78},
                                "random": {"0": 0.5, "1": 0.5, "2": 0.5, "3": 0.5}},
            "waiter_sequence": robot_seq,
            "transfer_auroc": 0.98, "transfer_auroc_ci": [0.95, 1.0],
            "transfer_at_threshold": {"threshold": 0.86, "tpr": 1.0, "precision": 0.9,
                                      "advance_time_s": 3.5, "advance_before_entry_s": 1.2,
                                      "share_before_entry": 0.7},
            "transfer_operating": seq(0.98, 4.0)["operating"],
            "transfer_controls": t_ctl,
            "transfer_sequence": {"lstm_f5": seq(0.98, 4.0), **copy.deepcopy(t_ctl)},
            "lead_time": leads("waiter") + leads("transfer"),
            "anticipation": meeting("waiter") + meeting("info")},
    }
    heads["04-sequence-level"].update(model_label="lstm_f5", lead_time=leads(),
                                      anticipation=meeting("coffee"))
    # the anticipation view: the same numbers (every claim holds there too), without the
    # presence controls, which are zero before arrival by construction
    presence = ("dwell_so_far", "still_near")
    for nb in ("02-feature-ablation", "03-per-bin-auroc", "04-sequence-level",
               "05-ssl-days", "06-robot-scenarios"):
        view = copy.deepcopy({k: v for k, v in heads[nb].items()
                              if k not in ("lead_time", "anticipation")})

        def drop(d):
            if isinstance(d, dict):
                for k in presence:
                    d.pop(k, None)
                for v in d.values():
                    drop(v)
        drop(view)
        view["zero_by_construction"] = list(presence)
        heads[nb]["anticipation_view"] = view
    return heads


def real_headlines(f1=0.55, f3=0.70, static_f1=0.50, static_f3=0.65, random=0.50, time=0.52):
    """Per-bin means of a position-only study (f1, f3 and the controls only), on top of
    :func:`claim_headlines`."""
    from intent.study.claims import STATIC_MODELS

    heads = claim_headlines()
    pm = {m: {"f1": static_f1, "f3": static_f3} for m in STATIC_MODELS}
    pm["lstm"] = {"f1": f1, "f3": f3}
    pm["random"], pm["time_since_start"] = {"control": random}, {"control": time}
    heads["03-per-bin-auroc"] = {"per_bin_mean": pm, "per_bin_mean_ci": {
        m: {k: [v - 0.03, v + 0.03] for k, v in row.items()} for m, row in pm.items()}}
    return heads



def chromium():
    """Path of a headless Chromium, None if not installed."""
    import shutil
    from pathlib import Path

    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name) or (f"/usr/bin/{name}" if Path(f"/usr/bin/{name}").exists()
                                      else None)
        if path:
            return path
    return None


def page_requests(exe, page, tmp_path) -> tuple[str, list[str]]:
    """Load the local file ``page`` in headless Chromium with the network disabled (every host
    name resolves to nothing) and return (the rendered DOM, every non-file URL that the page
    tried to fetch), read from Chromium's net log: the requests whose network isolation key is
    the page's file:// origin (the browser's own background requests have another key)."""
    import json
    import re
    import subprocess

    log = tmp_path / f"{page.stem}.netlog.json"
    p = subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update",
                        "--host-resolver-rules=MAP * ~NOTFOUND", f"--log-net-log={log}",
                        "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    text = log.read_text().rstrip()
    try:
        net = json.loads(text)
    except json.JSONDecodeError:         # the log of a browser that exits may be left open
        net = json.loads(text.rstrip(",") + "]}")
    start = net["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
    urls = []
    for e in net["events"]:
        par = e.get("params") or {}
        if e["type"] == start and str(par.get("network_isolation_key", "")).startswith("file://"):
            if not re.match(r"(file|data|blob):", par.get("url", "")):
                urls.append(par["url"])
    return p.stdout, urls
