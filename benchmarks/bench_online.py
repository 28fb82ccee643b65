"""Online prediction speed: person-updates per second, per-frame latency, memory per person.

The LSTM (2 layers, hidden 10) on f5, trained briefly on simulated coffee data, on one core
(BLAS and torch threads = 1), for 1, 10, 100 and 1000 people per frame, frames at the model
rate (10 Hz: every person-update is one LSTM step). Beside it, in the same run, the naive way:
re-running the torch model over each person's whole 10 s history (100 steps) every frame,
all people batched in one call. Also the memory held per tracked person.

Beside the LSTM, the anticipator: gradient-boosted trees on the look-ahead cues (``hgb`` on
``fa``, trained for 2 s ahead), streamed by the same predictor (its cues are computed
incrementally; the trees score every person of a frame in one call), and the LSTM on the same
cues and target (stepped like the LSTM on f5), at 10, 100 and 1000 people.

Writes benchmarks/results/online.json and prints a table.
Goals (issue 6): >= 1e6 person-updates/s at 1000 people; <= 0.2 ms per frame with 10 people;
>= 100x faster than the naive way.
"""
from __future__ import annotations

import json
import os
import sys
import time
import tracemalloc
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import intent  # noqa: E402
from intent.models import make_model  # noqa: E402
from intent.online import IntentionPredictor  # noqa: E402
from intent.config import BENCH_DIR  # noqa: E402
from intent.dataset import label_simulation  # noqa: E402

HISTORY_S = 10.0
RATE_HZ = 10.0
COUNTS = (1, 10, 100, 1000)


def train_model():
    sim = intent.simulate("coffee", seed=0, n_sequences=150)
    data = label_simulation(sim, rate_hz=RATE_HZ)
    X = intent.feature_matrix(data.samples, "f5")
    est = make_model("lstm", seed=0, max_epochs=3)
    est.fit(X, data.samples["interacts"].to_numpy(), data.samples["sequence_id"].to_numpy())
    return est


def scene(n, n_frames, rng):
    """n people walking inside the social space; a frame every 1/RATE_HZ s."""
    ang = rng.uniform(-np.pi, np.pi, n)
    r0 = rng.uniform(1.0, 3.5, n)
    v = rng.normal(0, 0.3, (n, 2))
    frames = []
    for f in range(n_frames):
        t = f / RATE_HZ
        x = np.clip(r0 * np.cos(ang) + v[:, 0] * 0.01 * f, -2.8, 2.8)
        y = np.clip(r0 * np.sin(ang) + v[:, 1] * 0.01 * f, -2.8, 2.8)
        ty = np.arctan2(v[:, 1], v[:, 0])
        frames.append((t, {"track_id": np.arange(n), "x": x, "y": y, "torso_yaw": ty,
                           "head_yaw": ty + 0.2 * np.sin(0.5 * t)}))
    return frames


def train_anticipator(model: str = "hgb"):
    """``model`` (hgb, or the LSTM briefly) on the look-ahead cues, trained on the 2 s-ahead
    target (history samples weigh 0)."""
    from intent.label import horizon_target
    sim = intent.simulate("coffee", seed=0, n_sequences=150)
    data = horizon_target(label_simulation(sim, rate_hz=RATE_HZ), 2.0)
    s = data.samples
    X, y, w = (intent.feature_matrix(s, "fa"), s["interacts"].to_numpy(),
               s["scored"].to_numpy(float))
    if model == "lstm":
        est = make_model("lstm", seed=0, max_epochs=3)
        return est.fit(X, y, s["sequence_id"].to_numpy(), sample_weight=w)
    return make_model(model, seed=0).fit(X, y, sample_weight=w)


def time_online(est, n, rng, seconds=1.5, feature_set="f5"):
    n_frames = max(60, min(3000, int(2e5 / n)))
    frames = scene(n, n_frames, rng)
    pred = IntentionPredictor(est, feature_set=feature_set)
    for t, p in frames[:10]:                     # warm-up: allocate the slots
        pred.update(t, p)
    lat = []
    t_end = time.perf_counter() + seconds
    k = 10
    while time.perf_counter() < t_end and k < len(frames):
        t, p = frames[k]
        t0 = time.perf_counter()
        pred.update(t, p)
        lat.append(time.perf_counter() - t0)
        k += 1
    lat = np.array(lat)
    return {"frame_ms_median": 1e3 * float(np.median(lat)),
            "frame_ms_p95": 1e3 * float(np.quantile(lat, 0.95)),
            "updates_per_s": n / float(np.median(lat)), "frames_timed": int(len(lat))}


def time_naive(est, n, rng, repeats=5):
    """Re-run the torch module over each person's whole 10 s history, batched, per frame."""
    import torch

    torch.set_num_threads(1)
    L = int(HISTORY_S * RATE_HZ)
    xb = torch.from_numpy(rng.normal(size=(n, L, 6)).astype(np.float32))
    mod = est.module_
    lat = []
    with torch.no_grad():
        for _ in range(repeats + 1):
            t0 = time.perf_counter()
            torch.sigmoid(mod(xb))[:, -1]
            lat.append(time.perf_counter() - t0)
    lat = np.array(lat[1:])
    # the straightforward way: one model call per person over that person's history
    per = []
    with torch.no_grad():
        for _ in range(2):
            t0 = time.perf_counter()
            for i in range(n):
                torch.sigmoid(mod(xb[i:i + 1]))[:, -1]
            per.append(time.perf_counter() - t0)
    return {"frame_ms_median": 1e3 * float(np.median(lat)),
            "updates_per_s": n / float(np.median(lat)),
            "per_person_frame_ms": 1e3 * float(min(per)),
            "per_person_updates_per_s": n / float(min(per))}


def memory_per_person(est, n=5000):
    pred = IntentionPredictor(est, feature_set="f5", capacity=1)
    rng = np.random.default_rng(1)
    frame = scene(n, 1, rng)[0]
    tracemalloc.start()
    base = tracemalloc.take_snapshot()
    pred.update(frame[0], frame[1])
    snap = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in snap.compare_to(base, "filename"))
    return {"bytes_per_person_measured": grown / n, "state_bytes_per_slot": pred.state_bytes(),
            "people": n}


def main():
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    est = train_model()
    train_s = time.perf_counter() - t0
    rows = []
    for n in COUNTS:
        on = time_online(est, n, rng)
        nv = time_naive(est, n, rng, repeats=3 if n >= 1000 else 5)
        rows.append({"people": n, "online": on, "naive": nv,
                     "speedup_vs_naive_batched": nv["frame_ms_median"] / on["frame_ms_median"],
                     "speedup_vs_naive_per_person":
                         nv["per_person_frame_ms"] / on["frame_ms_median"]})
    hgb = train_anticipator()
    ahead = {n: time_online(hgb, n, rng, feature_set="fa") for n in (10, 100, 1000)}
    lstm_fa = train_anticipator("lstm")
    ahead_lstm = {n: time_online(lstm_fa, n, rng, feature_set="fa") for n in (10, 100, 1000)}
    mem = memory_per_person(est)
    at = {r["people"]: r for r in rows}
    goals = {
        "updates_per_s_at_1000 >= 1e6": at[1000]["online"]["updates_per_s"] >= 1e6,
        "frame_ms_at_10 <= 0.2": at[10]["online"]["frame_ms_median"] <= 0.2,
        "speedup_vs_naive_per_person >= 100 (at 1000)":
            at[1000]["speedup_vs_naive_per_person"] >= 100,
        "speedup_vs_naive_batched >= 100 (at 1000)":
            at[1000]["speedup_vs_naive_batched"] >= 100,
        "anticipator (hgb on fa) updates_per_s_at_1000 >= 1e6":
            ahead[1000]["updates_per_s"] >= 1e6,
        "anticipator (lstm on fa) updates_per_s_at_1000 >= 1e6":
            ahead_lstm[1000]["updates_per_s"] >= 1e6,
    }
    out = {"model": "lstm (2 x 10) on f5, numpy stepper float32", "rate_hz": RATE_HZ,
           "naive_history_s": HISTORY_S, "threads": 1, "train_seconds": train_s,
           "rows": rows, "memory": mem, "goals_met": goals,
           "anticipator": {"model": "hgb (scikit-learn HistGradientBoosting) on fa, 2 s ahead",
                           "rows": [{"people": n, "online": v} for n, v in ahead.items()]},
           "anticipator_lstm": {"model": "lstm (2 x 10) on fa, 2 s ahead, numpy stepper",
                                "rows": [{"people": n, "online": v}
                                         for n, v in ahead_lstm.items()]},
           "numpy": np.__version__, "machine_cpus": os.cpu_count()}
    BENCH_DIR.mkdir(parents=True, exist_ok=True)
    path = BENCH_DIR / "online.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=2))
    tmp.replace(path)
    print(f"{'people':>7} {'online ms/frame':>16} {'updates/s':>10} {'naive-batched ms':>17} "
          f"{'x':>5} {'naive-per-person ms':>20} {'x':>6}")
    for r in rows:
        print(f"{r['people']:>7} {r['online']['frame_ms_median']:>16.4f} "
              f"{r['online']['updates_per_s']:>10.3g} {r['naive']['frame_ms_median']:>17.3f} "
              f"{r['speedup_vs_naive_batched']:>5.0f} {r['naive']['per_person_frame_ms']:>20.2f} "
              f"{r['speedup_vs_naive_per_person']:>6.0f}")
    for tag, got in (("hgb", ahead), ("lstm", ahead_lstm)):
        for n, v in got.items():
            print(f"anticipator {tag} on fa, {n:>4} people: {v['frame_ms_median']:.4f} "
                  f"ms/frame, {v['updates_per_s']:.3g} updates/s")
    print(f"memory per tracked person: {mem['bytes_per_person_measured']:.0f} B measured "
          f"(numeric state {mem['state_bytes_per_slot']} B per slot)")
    for k, v in goals.items():
        print(f"goal {k}: {'met' if v else 'NOT met'}")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
