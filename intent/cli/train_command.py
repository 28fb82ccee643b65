"""``python -m intent train``: fit, calibrate, choose and store the operating point, score the
hold-out, write the model file."""
from __future__ import annotations

import time

import numpy as np

from ..evaluate import ARRIVAL_FIGURES, mean_bin_auroc, pooled_auroc, predictions_frame
from ..evaluate.amoc import deployment_line
from ..evaluate.operating import (OperatingRule, calibrate_and_choose, choose_operating_point,
                                  parse_rule, validation_split)
from ..features import feature_matrix
from ..label import anchor_window, horizon_target
from ..models import fit_on, make_model
from ..models.bundle import ModelBundle, save_model
from ..progress import bar, progress_enabled
from .common import MIN_VALIDATION_POSITIVES, CLIError, fmt_number, load_data_arg

def _train_data(args):
    """The loaded data set and its ``(train, test)`` split by --holdout (test None)."""
    t0 = time.perf_counter()
    ds = load_data_arg(args.data, args, args.rate_hz)
    data = ds.data
    try:
        feature_matrix(data.samples.head(1), args.features)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    seqs = data.sequences
    print(f"data: {data.source or ds.name}: {len(seqs)} sequences "
          f"({int(seqs['label'].sum())} positive), {len(data.samples)} samples at "
          f"{data.rate_hz:g} Hz ({time.perf_counter() - t0:.1f} s)")
    train, test = data, None
    if args.window_anchor != "interaction":
        train = anchor_window(data, args.window_anchor)
        rep = train.report
        print(f"labels: positive window ending at arrival within 1 m; "
              f"{rep['samples_after_arrival_kept_unscored']} samples after arrival train "
              f"nothing; {rep['positive_sequences_arriving_at_start']} interacting sequences "
              "start within 1 m (no window)")
    if getattr(args, "ahead", None) is not None:
        if args.window_anchor != "interaction":
            raise CLIError("--ahead and --window-anchor both say what a positive sample is; "
                           "give one of them")
        train = horizon_target(data, args.ahead)
        rep = train.report
        print(f"labels: interacting {args.ahead:g} s before arrival within 1 m; "
              f"{rep['samples_within_horizon_kept_unscored']} later samples train nothing; "
              f"{rep['positive_sequences_without_early_sample']} interacting sequences are not "
              f"seen {args.ahead:g} s before arrival (no positive sample)")
    if args.holdout > 0:
        rng = np.random.default_rng(args.seed)
        ids = seqs["sequence_id"].to_numpy()
        perm = rng.permutation(ids)
        n_test = max(1, int(round(args.holdout * len(ids))))
        test, train = data.subset(perm[:n_test]), train.subset(perm[n_test:])
    if train.sequences["label"].nunique() < 2:
        raise CLIError("the training data hold only one class: nothing to learn "
                       f"({len(train.sequences)} sequences)")
    return data, train, test


def _validation_data(args, train, rule):
    """``(fit_data, val)``: the training sequences the model is fitted on and those held out
    by --validation to calibrate and choose the threshold (val None: --validation 0)."""
    if args.validation <= 0:
        if rule.kind != "fixed":
            print("validation: none (--validation 0): no calibration and no threshold chosen; "
                  "replay will use the paper's 0.86 unless given --threshold")
        return train, None
    fit_ids, val_ids, unit = validation_split(train, args.validation, seed=args.seed)
    val = train.subset(val_ids)
    if val.sequences["label"].nunique() < 2:
        raise CLIError(f"the validation split ({len(val_ids)} sequences) holds only one "
                       "class: too few sequences to choose a threshold; give more data or "
                       "--validation 0 --operating-point fixed=0.86")
    n_pos = int(val.sequences["label"].sum())
    print(f"validation: {len(val.sequences)} of {len(train.sequences)} training sequences "
          f"held out by {unit} ({n_pos} positive) to calibrate and choose the threshold")
    if n_pos < MIN_VALIDATION_POSITIVES:
        print(f"warning: the validation split holds {n_pos} positive sequences, fewer than "
              f"{MIN_VALIDATION_POSITIVES}: the threshold and its figures rest on too few "
              "interactions. Give a larger --validation (e.g. 0.3) or a longer recording")
    return train.subset(fit_ids), val


def _choose_operating_point(args, bundle, val, rule) -> None:
    """Calibrate and choose the threshold on ``val`` (stored in ``bundle.metadata``); with
    --validation 0 and a fixed rule, store that threshold unvalidated."""
    if val is not None:
        try:
            calibrate_and_choose(bundle, val, rule, args.calibration)
        except ValueError as exc:
            opt = ("--max-false-alarms" if "passer-by" in str(exc)
                   else f"--calibration {args.calibration}")
            raise CLIError(f"{opt}: {exc}") from None
        cal = bundle.calibration
        if cal is not None:
            print(f"calibration: {cal.method} on {cal.n_samples} scored samples of "
                  f"{cal.n_sequences} sequences; Brier score {cal.brier_before:.4f} raw -> "
                  f"{cal.brier_after:.4f} calibrated (on those same samples)")
    elif rule.kind == "fixed":
        bundle.metadata["operating_point"] = {"threshold": rule.value, "rule": str(rule),
                                              "rule_kind": "fixed", "rule_value": rule.value,
                                              "n_sequences": 0}


def _holdout_metrics(args, bundle, test) -> dict:
    """AUROCs on the --holdout sequences, and the precision, recall, FPR and advance time
    (s) at the stored threshold."""
    pred = predictions_frame(test, bundle.predict_proba(test.samples))
    metrics = dict(holdout_fraction=args.holdout, holdout_sequences=len(test.sequences),
                   holdout_pooled_auroc=pooled_auroc(pred),
                   holdout_mean_bin_auroc=mean_bin_auroc(pred))
    op = bundle.metadata.get("operating_point")
    if op is not None:
        at = choose_operating_point(pred, test.sequences, OperatingRule("fixed", op["threshold"]))
        metrics.update({f"holdout_{k}": at[k] for k in
                        ("precision", "recall", "fpr", "advance_time_s", "deployment",
                         *ARRIVAL_FIGURES)})
    return metrics


def _arrival_line(fig: dict, n_interactions, indent: str = "  ") -> str:
    """One line: the interactions decided before arrival within 1 m and the distance at the
    decision, from an operating point's (or a hold-out's) arrival figures."""
    rng = fig.get("distance_at_decision_range_m")
    return (f"{indent}in arrival terms: {fig.get('n_decided_before_arrival', 0)} of "
            f"{n_interactions} interactions decided before the person came within 1 m "
            f"(share {fmt_number(fig.get('share_decided_before_arrival'))}); median distance at the "
            f"decision {fmt_number(fig.get('median_distance_at_decision_m'), 2)} m"
            + (f" (range {rng[0]:.2f}-{rng[1]:.2f} m)" if rng else "")
            + f"; median time from the decision to arrival "
            f"{fmt_number(fig.get('median_advance_before_arrival_s'), 2)} s (negative: after arriving)")


def _print_train_summary(args, op, metrics, test) -> None:
    """The operating point and the held-out scores, one line each."""
    if op is not None:
        if op.get("n_sequences"):
            print(f"operating point: threshold {op['threshold']:.3f} ({op['rule']}"
                  f"{'' if op.get('target_met', True) else '; target NOT reached, highest precision taken'}"
                  f"); on the {op['n_sequences']} validation sequences: precision "
                  f"{fmt_number(op['precision'])}, recall {fmt_number(op['recall'])}, FPR {fmt_number(op['fpr'])}, "
                  f"advance {fmt_number(op['advance_time_s'], 2)} s")
            if "share_decided_before_arrival" in op:
                print(_arrival_line(op, op.get("n_positive")))
            if op.get("deployment"):
                print(deployment_line(op["deployment"]))
        else:
            print(f"operating point: threshold {op['threshold']:.3f} ({op['rule']}; not "
                  "validated)")
    if test is not None:
        print(f"held-out ({len(test.sequences)} sequences): pooled AUROC "
              f"{metrics['holdout_pooled_auroc']:.3f}, mean per-bin AUROC "
              f"{metrics['holdout_mean_bin_auroc']:.3f}"
              + (f"; at the threshold: precision {fmt_number(metrics['holdout_precision'])}, recall "
                 f"{fmt_number(metrics['holdout_recall'])}" if "holdout_recall" in metrics else ""))
        if "holdout_share_decided_before_arrival" in metrics:
            print(_arrival_line({k: metrics[f"holdout_{k}"] for k in ARRIVAL_FIGURES},
                                int(test.sequences["label"].sum())))
        if metrics.get("holdout_deployment"):
            print(deployment_line(metrics["holdout_deployment"]))


def cmd_train(args) -> int:
    """``train``: fit (:func:`intent.models.fit_on`), calibrate, choose the threshold, score
    the hold-out, write the model file."""
    if args.out.exists() and args.out.is_dir():
        raise CLIError(f"--out {args.out} is a directory; give a file name like model.pt")
    data, train, test = _train_data(args)
    params = {}
    if args.max_epochs is not None:
        if args.model != "lstm":
            raise CLIError("--max-epochs applies to --model lstm only")
        params["max_epochs"] = args.max_epochs
    spec = args.operating_point or "recall=0.95"
    if getattr(args, "max_false_alarms", None) is not None:
        if args.operating_point is not None:
            raise CLIError(f"--max-false-alarms {args.max_false_alarms} and --operating-point "
                           f"{args.operating_point} both choose the threshold: give one")
        if args.validation == 0:
            raise CLIError("--max-false-alarms chooses the threshold on the validation "
                           "passers-by: it needs --validation > 0")
        spec = f"false_alarms={args.max_false_alarms}"
    try:
        rule = parse_rule(spec)
    except ValueError as exc:
        raise CLIError(f"--operating-point: {exc}") from None
    fit_data, val = _validation_data(args, train, rule)
    est = make_model(args.model, seed=args.seed, **params)
    t1 = time.perf_counter()
    with _epoch_bar(est):
        fit_on(est, fit_data, args.features)   # history samples: out of the loss
    fit_s = time.perf_counter() - t1
    metrics = {"fit_seconds": fit_s}
    bundle = ModelBundle(est, args.features, data.rate_hz, metadata={})
    _choose_operating_point(args, bundle, val, rule)
    if test is not None:
        metrics.update(_holdout_metrics(args, bundle, test))
    metrics.update(fit_sequences=len(fit_data.sequences),
                   validation_sequences=0 if val is None else len(val.sequences))
    save_model(bundle, args.out, training_data=train, metrics=metrics, model_name=args.model,
               extra={"data": str(args.data), "seed": args.seed,
                      "window_anchor": args.window_anchor,
                      "ahead_s": getattr(args, "ahead", None)})
    print(f"trained {args.model} on {args.features} ({len(fit_data.sequences)} sequences, "
          f"{len(fit_data.samples)} samples) in {fit_s:.1f} s")
    _print_train_summary(args, bundle.metadata.get("operating_point"), metrics, test)
    print(f"wrote {args.out}")
    return 0


class _epoch_bar:
    """Context: a tqdm bar over the LSTM's epochs (terminal only), via its epoch_callback."""

    def __init__(self, est):
        self.est = est
        self.bar = None

    def __enter__(self):
        if hasattr(self.est, "max_epochs") and progress_enabled():
            self.bar = bar(total=None, desc="train", unit="epoch")

            def cb(epoch, limit, tr_loss, va_loss):
                self.bar.total = limit
                self.bar.set_postfix(loss=f"{tr_loss:.4f}", val=f"{va_loss:.4f}")
                self.bar.update(1)
            self.est.epoch_callback = cb
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
            del self.est.epoch_callback      # not pickled into the model file
        return False
