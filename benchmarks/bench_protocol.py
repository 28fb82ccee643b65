"""Benchmark: the paper's whole evaluation protocol on the default simulated data.

Times every step of sec. 4 on the default coffee data (``intent.simulate("coffee", seed=0)``,
10 Hz), the waiter and the info data, from an empty cache (a temporary directory, so every model
is really trained), with ``n_jobs`` parallel fits:

1. feature ablation: 4 models x 6 feature sets x 5 folds (+ the engagement baseline on f5/f6);
2. pooled and per-bin AUROC of every configuration;
3. sequence-level metrics (LSTM, f5);
4. SSL: 20 runs x 10 days (LSTM, f5);
5. waiter protocol (3 days) and 6. waiter -> info transfer.

Budget: steps 1-6 <= 600 s on this 2-core machine. Every fitting step (ablation, SSL, waiter,
transfer) is run twice, cold (empty cache) and warm (the same call again: what a report
re-render costs); ``fit_steps`` records per step the cold and warm wall time, the number of
fits, the epochs per fit (min / median / max, and how many fits ended at their epoch bound
rather than by early stopping) and the training samples (time steps) per second of fit time.
Also measured, outside the budget: the bootstrap confidence intervals and the LSTM training
throughput of one fit (samples/s, one thread).

Figures go to ``benchmarks/results/protocol.json`` (plus the headline numbers of the run, next to
the paper's). Usage: ``python benchmarks/bench_protocol.py [--quick] [--n-jobs N]``.
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from intent import evaluate as ev  # noqa: E402
from intent import paper  # noqa: E402
from intent.dataset import label_simulation  # noqa: E402
from intent.models import make_model  # noqa: E402
from intent.config import BENCH_DIR  # noqa: E402

BUDGET_S = 600.0
MODELS = ("lc", "rf", "mlp", "lstm", "engagement")
FEATURE_SETS = ("f1", "f2", "f3", "f4", "f5", "f6")


class Clock:
    def __init__(self):
        self.steps = {}

    def __call__(self, name):
        clock = self

        class _T:
            def __enter__(self):
                self.t0 = time.perf_counter()
                print(f"-- {name} ...", flush=True)

            def __exit__(self, *exc):
                dt = time.perf_counter() - self.t0
                clock.steps[name] = round(dt, 2)
                print(f"   {name}: {dt:.1f} s", flush=True)

        return _T()


def _f(x, nd=3):
    return None if x is None or not np.isfinite(x) else round(float(x), nd)


def lstm_throughput(data, feature_set="f5", seed=0) -> dict:
    """One LSTM fit on 80% of the sequences, one thread: samples (time steps) per second."""
    des = ev.runner.Design.of(data, feature_set)
    folds = ev.fold_assignment(data, 5, seed)
    tr = np.flatnonzero(folds.reindex(des.g).to_numpy() != 0)
    m = make_model("lstm", seed=seed, n_threads=1)
    t0 = time.perf_counter()
    m.fit(des.X[tr], des.y[tr], groups=des.g[tr])
    fit_s = time.perf_counter() - t0
    epochs = len(m.history_)
    train_s = sum(h["seconds"] for h in m.history_)
    steps = m.n_train_samples_ * epochs
    return dict(train_samples=int(m.n_train_samples_), train_sequences=int(len(np.unique(des.g[tr]))),
                epochs=epochs, best_epoch=int(m.best_epoch_), hit_cap=bool(m.hit_cap_),
                fit_seconds=round(fit_s, 2),
                epoch_seconds_mean=round(train_s / max(epochs, 1), 3),
                samples_per_second=round(steps / train_s),
                note="training samples (time steps) processed per second of epoch time "
                     "(forward + backward + validation), 1 torch thread, batch "
                     f"{m.batch_size} sequences")


def fit_summary(infos) -> dict:
    """Fits, epochs per fit and training throughput of a step, from its fit records."""
    infos = [i for i in infos if not i.get("one_class")]
    trained = [i for i in infos if i.get("epochs")]      # fits that train by epochs
    ep = [int(i["epochs"]) for i in trained]
    steps = sum(i["n_train_steps"] * i["epochs"] for i in trained)
    secs = sum(i["fit_seconds"] for i in trained)
    return dict(n_fits=len(infos), n_fits_with_epochs=len(trained),
                epochs_per_fit=(dict(min=min(ep), median=float(np.median(ep)), max=max(ep))
                                if trained else None),
                fits_at_epoch_bound=sum(bool(i.get("hit_cap")) for i in trained),
                fit_seconds_total=round(sum(i["fit_seconds"] for i in infos), 1),
                samples_per_second=(round(steps / secs) if secs else None))


def cold_warm(clk, name, fn, infos_of):
    """Run ``fn()`` twice (cold, then from the warm cache); the step's record."""
    with clk(name):
        res = fn()
    with clk(name + "_warm_cache"):
        fn()
    rec = dict(cold_seconds=clk.steps[name], warm_seconds=clk.steps[name + "_warm_cache"],
               **fit_summary(infos_of(res)))
    return res, rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small data, few runs (smoke test)")
    ap.add_argument("--n-jobs", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(BENCH_DIR / "protocol.json"))
    args = ap.parse_args(argv)
    from intent.simulate import simulate

    n_jobs = ev.default_n_jobs() if args.n_jobs is None else args.n_jobs
    clk = Clock()
    nseq = dict(coffee=400, waiter=60, info=24) if args.quick else {}
    n_runs, n_boot = (3, 20) if args.quick else (paper.SSL_N_RUNS, 200)

    with clk("data_coffee"):
        coffee = label_simulation(simulate("coffee", seed=args.seed, n_sequences=nseq.get("coffee")))
    with clk("data_waiter_info"):
        waiter = label_simulation(simulate("waiter", seed=args.seed, n_sequences=nseq.get("waiter")))
        info = label_simulation(simulate("info", seed=args.seed, n_sequences=nseq.get("info")))
    print(coffee, waiter, info, sep="\n")

    tmp = Path(tempfile.mkdtemp(prefix="intent-bench-"))
    protocol_steps = ["ablation_fits", "ablation_auroc", "sequence_metrics", "ssl", "waiter",
                      "transfer"]
    fit_steps = {}
    preds, fit_steps["ablation_fits"] = cold_warm(
        clk, "ablation_fits",
        lambda: ev.ablation_predictions(coffee, MODELS, FEATURE_SETS, n_folds=5, seed=args.seed,
                                        n_jobs=n_jobs, cache=tmp),
        lambda r: [i for p in r.values() for i in p.attrs["infos"]])
    for m in MODELS:
        fit_steps[f"ablation_fits[{m}]"] = fit_summary(
            [i for (mm, _), p in preds.items() if mm == m for i in p.attrs["infos"]])
    with clk("ablation_auroc"):
        pooled = {k: ev.pooled_auroc(p) for k, p in preds.items()}
        bins = {k: ev.per_bin_auroc(p) for k, p in preds.items()}
    with clk("sequence_metrics"):
        sm = ev.sequence_metrics(preds[("lstm", "f5")], coffee.sequences)
        seq_auc = {k: ev.sequence_metrics(p, coffee.sequences).auroc for k, p in preds.items()}
    ssl, fit_steps["ssl"] = cold_warm(
        clk, "ssl",
        lambda: ev.ssl_days(coffee, "lstm", "f5", n_days=paper.SSL_N_DAYS, n_runs=n_runs,
                            seed=args.seed, n_jobs=n_jobs, cache=tmp),
        lambda r: r.attrs["infos"])
    wd, fit_steps["waiter"] = cold_warm(
        clk, "waiter",
        lambda: ev.waiter_days(waiter, "lstm", "f5", n_days=3, seed=args.seed, n_jobs=n_jobs,
                               cache=tmp),
        lambda r: r.attrs["infos"])
    tr, fit_steps["transfer"] = cold_warm(
        clk, "transfer",
        lambda: ev.transfer(waiter, info, "lstm", "f5", seed=args.seed,
                            threshold=paper.TRANSFER_THRESHOLD, cache=tmp),
        lambda r: [r.predictions.attrs["fit"]])
    print(json.dumps(fit_steps, indent=1), flush=True)
    protocol_s = sum(clk.steps[s] for s in protocol_steps)
    print(f"== protocol total {protocol_s:.1f} s (budget {BUDGET_S:.0f} s)", flush=True)
    # CPU seconds of the fits (worker processes) per step: independent of what else runs on
    # the machine; /n_jobs estimates the wall time on an otherwise idle machine.
    fit_cpu = dict(
        ablation_fits=sum(i["cpu_seconds"] for p in preds.values() for i in p.attrs["infos"]),
        ssl=sum(i["cpu_seconds"] for i in ssl.attrs["infos"]),
        waiter=sum(i["cpu_seconds"] for i in wd.attrs["infos"]),
        transfer=tr.predictions.attrs["fit"]["cpu_seconds"])
    idle_estimate = sum(clk.steps[s] for s in protocol_steps if s not in fit_cpu) + sum(
        v / max(1, min(n_jobs, 2)) for v in fit_cpu.values())
    print(f"== fit CPU seconds {fit_cpu}; idle-machine estimate {idle_estimate:.0f} s",
          flush=True)

    # -- outside the budget -------------------------------------------------------------------
    with clk("bootstrap_cis"):
        table = ev.run_feature_ablation(coffee, MODELS, FEATURE_SETS, 5, args.seed,
                                        n_boot=n_boot, n_jobs=n_jobs, cache=tmp)
    best = ev.best_configuration(table, "mean_bin_auroc")
    with clk("paired_test"):
        paired = ev.paired_bootstrap_test(preds[best], preds[("lstm", "f5")], "mean_bin_auroc",
                                          n_boot=1000 if not args.quick else 50, seed=args.seed)
    with clk("lstm_throughput_fit"):
        thr = lstm_throughput(coffee, "f5", args.seed)

    # fit-time summary per model, from the ablation's fit records
    per_model = {}
    for (m, fs), p in preds.items():
        for info_ in p.attrs["infos"]:
            d = per_model.setdefault(m, dict(fits=0, fit_seconds=0.0, epochs=[]))
            d["fits"] += 1
            d["fit_seconds"] += info_["fit_seconds"]
            if info_["epochs"]:
                d["epochs"].append(info_["epochs"])
    per_model = {m: dict(fits=d["fits"], fit_seconds_total=round(d["fit_seconds"], 1),
                         fit_seconds_mean=round(d["fit_seconds"] / d["fits"], 2),
                         epochs_median=(float(np.median(d["epochs"])) if d["epochs"] else None))
                 for m, d in per_model.items()}

    ssl_med = ev.ssl_summary(ssl)["median"]
    r1 = sm.recall1
    results = dict(
        pooled_auroc={m: {fs: _f(pooled.get((m, fs))) for fs in FEATURE_SETS} for m in MODELS},
        mean_bin_auroc={m: {fs: _f(bins[(m, fs)]["auroc"].iloc[-1]) if (m, fs) in bins else None
                            for fs in FEATURE_SETS} for m in MODELS},
        sequence_auroc={m: {fs: _f(seq_auc.get((m, fs))) for fs in FEATURE_SETS} for m in MODELS},
        lstm_f5_per_bin=dict(zip(bins[("lstm", "f5")]["bin"], map(_f, bins[("lstm", "f5")]["auroc"]))),
        lstm_f5_sequence=dict(auroc=_f(sm.auroc), recall1_threshold=_f(sm.recall1_threshold),
                              recall1_precision=_f(r1.get("precision")),
                              recall1_advance_s=_f(r1.get("advance_time_s"), 2),
                              at_0_5=({k: _f(v) for k, v in sm.at(0.5).items()})),
        ssl_median_mean_bin_auroc={int(k): _f(v) for k, v in ssl_med.items()},
        ssl_n_fits=int(ssl.attrs["n_fits"]),
        waiter_pooled_auroc={int(r.day): _f(r.pooled_auroc) for r in wd.itertuples()},
        transfer=dict(sequence_auroc=_f(tr.sequence.auroc), pooled_auroc=_f(tr.pooled_auroc),
                      at_threshold={k: _f(v) for k, v in tr.at_threshold.items()},
                      recall1_threshold=_f(tr.sequence.recall1_threshold),
                      recall1_precision=_f(tr.sequence.recall1.get("precision"))),
        best_configuration=list(best),
        paired_test_best_vs_lstm_f5={k: _f(v, 4) for k, v in paired.items()},
    )
    out = dict(
        benchmark="bench_protocol", quick=args.quick, seed=args.seed, n_jobs=n_jobs,
        machine=dict(cpus=__import__("os").cpu_count(), python=platform.python_version(),
                     platform=platform.platform()),
        data=dict(coffee=repr(coffee), waiter=repr(waiter), info=repr(info),
                  rate_hz=coffee.rate_hz),
        steps_seconds=clk.steps, protocol_steps=protocol_steps,
        protocol_seconds=round(protocol_s, 1), budget_seconds=BUDGET_S,
        within_budget=bool(protocol_s <= BUDGET_S),
        fit_cpu_seconds={k: round(v, 1) for k, v in fit_cpu.items()},
        protocol_seconds_idle_estimate=round(idle_estimate, 1),
        load_average_at_end=list(__import__("os").getloadavg()),
        timing_note=("protocol_seconds is wall time on the shared machine; "
                     "protocol_seconds_idle_estimate = the non-fit steps' wall time + the fits' "
                     "CPU seconds / n_jobs, i.e. the wall time with the 2 cores to ourselves"),
        fit_steps=fit_steps, fits_per_model=per_model, lstm_training=thr, results=results,
        paper=dict(table2_pooled_auroc=paper.TABLE2_POOLED_AUROC,
                   waiter_day_auroc=paper.WAITER_DAY_AUROC,
                   transfer=dict(sequence_auroc=paper.TRANSFER_SEQUENCE_AUROC,
                                 threshold=paper.TRANSFER_THRESHOLD,
                                 recall=paper.TRANSFER_RECALL,
                                 precision=paper.TRANSFER_PRECISION,
                                 min_advance_s=paper.TRANSFER_MIN_ADVANCE_S)),
        note="SIMULATED data (intent.simulate); the paper's values are the paper's own.",
    )
    path = Path(args.out)
    if args.quick:
        path = path.with_name(path.stem + "_quick.json")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps(dict(steps=clk.steps, protocol_seconds=out["protocol_seconds"],
                          idle_estimate=out["protocol_seconds_idle_estimate"],
                          lstm=thr["samples_per_second"]), indent=1))
    print(f"wrote {path}")
    import shutil
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
