"""``python -m intent replay``: a recording frame by frame through the online predictor and
the reaction policy, the engagements scored against the recording's interactions."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..evaluate import arrival_times, predictions_frame
from ..evaluate.amoc import deployment_figures, deployment_line, recording_hours
from ..models.model_file import load_model, model_path_problem
from ..online import IntentionPredictor, ReactionPolicy, engagement_summary, replay
from .common import MAX_LISTED, MIN_VALIDATION_POSITIVES, CLIError, fmt_number, load_data_arg

def _advance_times(events, sequences, tracks_ids_dtype=None):
    """Advance time (s) of each engage event whose sequence ends in an interaction."""
    adv = np.full(len(events), np.nan)
    if sequences is None or not len(events) or "t_interaction" not in sequences:
        return adv
    pos = sequences[np.isfinite(sequences["t_interaction"])]
    by_track: dict = {}
    for r in pos.itertuples(index=False):
        by_track.setdefault(str(r.track_id), []).append((r.t_start, r.t_interaction))
    for i, e in enumerate(events.itertuples(index=False)):
        if e.kind != "engage":
            continue
        for ts, ti in by_track.get(str(e.track_id), []):
            if ts - 1e-9 <= e.t <= ti + 1e-9:
                adv[i] = ti - e.t
                break
    return adv


def cmd_replay(args) -> int:
    """``replay``: the recording frame by frame through the predictor and the policy."""
    for opt, path in (("--out", args.out), ("--probabilities", getattr(args, "probabilities", None))):
        if path is not None and Path(path).is_dir():     # before the replay, not after it
            raise CLIError(f"{opt} {path} is a directory; give a file name like events.csv")
    problem = model_path_problem(args.model)
    if problem:
        raise CLIError(f"--model {args.model} {problem}")
    bundle = load_model(args.model)
    ds = load_data_arg(args.recording, args, bundle.rate_hz)
    tracks = ds.tracks
    bundle.check_data(tracks, source=f"recording {args.recording}")
    threshold, source = bundle.threshold(args.threshold)
    if args.threshold is not None:
        source = "--threshold"
    if args.release_threshold is not None and args.release_threshold > threshold:
        raise CLIError(f"--release-threshold {args.release_threshold} is above the threshold "
                       f"{threshold} ({source})")
    pred = IntentionPredictor(bundle, on_bad_time=args.on_bad_time, threshold=threshold)
    pred.threshold_source = source
    policy = ReactionPolicy(release_threshold=args.release_threshold, model=pred,
                            min_hold_s=args.min_hold_s, irreversible=args.irreversible)
    t0 = time.perf_counter()
    frames, events = replay(tracks, pred, policy, progress=True)
    wall = time.perf_counter() - t0
    events = events.copy()
    events["advance_s"] = _advance_times(events, ds.data.sequences)
    _print_replay_header(args, bundle, tracks, pred, policy, source, wall)
    _print_engagements(ds.data, frames, events, policy)
    _print_deployment(bundle, ds.data, tracks, policy.threshold)
    _write_replay(args, frames, events)
    return 0


def _print_replay_header(args, bundle, tracks, pred, policy, source: str, wall: float) -> None:
    """What was replayed, with which model and threshold, whom it saw and what it skipped."""
    n_frames = pred.stats["frames"]
    duration = float(tracks["t"].max() - tracks["t"].min()) if len(tracks) else 0.0
    print(f"replayed {args.recording}: {n_frames} frames over {duration:.1f} s of recording in "
          f"{wall:.2f} s ({pred.stats['person_observations'] / max(wall, 1e-9):,.0f} "
          "person-updates/s)")
    cal = bundle.calibration
    print(f"model: {bundle.metadata.get('model_name')} on {bundle.feature_set} at "
          f"{bundle.rate_hz:g} Hz; probabilities "
          f"{'calibrated (' + cal.method + ')' if cal is not None else 'raw (no calibration stored)'}")
    print(f"threshold: {policy.threshold:.3f} from {source}"
          f"{' (irreversible)' if args.irreversible else ''}")
    op = bundle.operating_point if args.threshold is None else None
    n_pos = (op or {}).get("n_positive")
    if n_pos is not None and n_pos < MIN_VALIDATION_POSITIVES:
        print(f"warning: the stored threshold rests on {n_pos} positive validation sequences "
              f"(of {op.get('n_sequences', '?')}), fewer than {MIN_VALIDATION_POSITIVES}: its "
              "precision and recall are rough. Retrain on more data (or a larger --validation), "
              "or give --threshold")
    print(f"people seen: {tracks['track_id'].nunique()} tracks; the predictor started "
          f"{pred.stats['sequences_started']} sequences (one each time a track enters the "
          f"{pred.social_radius_m:g} m social space or returns after a gap)")
    skipped = {k: v for k, v in pred.stats.items()
               if (k.startswith("frames_dropped") or k.startswith("persons_skipped")) and v}
    if skipped:
        print("skipped: " + ", ".join(f"{k} {v}" for k, v in skipped.items()))


def _print_engagements(data, frames, events, policy) -> None:
    """Engagements against the recording's interactions (precision, recall, advance times in
    s; in arrival terms: the share engaged before the person came within 1 m, the distance at
    the engagement), the first engagement of each track (up to ``MAX_LISTED``)."""
    sequences = data.sequences
    eng = events[events["kind"] == "engage"]
    n_int = int(np.isfinite(sequences["t_interaction"]).sum()) \
        if "t_interaction" in sequences else 0
    if n_int and "label" in sequences:
        es = engagement_summary(events, sequences,
                                arrival=arrival_times(data.samples, sequences))
        inside = es["n_engagements"] - es["unmatched_engagements"]
        outside = (f" + {es['unmatched_engagements']} outside every offline sequence "
                   f"({es['engaged_after_interaction']} of them after the person's interaction, "
                   "where an offline sequence ends)" if es["unmatched_engagements"] else "")
        print(f"engagements: {es['n_engagements']} = {inside} in {es['engaged_sequences']} of "
              f"the recording's {len(sequences)} self-labelled sequences (the offline "
              f"segmentation the labels are scored on; a sequence engaged again after a "
              f"release counts each time){outside}; interactions in the recording: {n_int}")
        print(f"  precision {fmt_number(es['precision'])} ({es['engaged_interacting']} of "
              f"{es['engaged_sequences']} engaged sequences end in an interaction); recall "
              f"{fmt_number(es['recall'])} ({es['anticipated']} of {es['interactions']} interactions "
              f"engaged at or before their start; {es['late']} only after)")
        rng = es["distance_range_m"]
        print(f"  in arrival terms: {es['before_arrival']} of {es['interactions']} interactions "
              f"engaged before the person came within 1 m (share "
              f"{fmt_number(es['share_before_arrival'])}); median distance at the engagement "
              f"{fmt_number(es['median_distance_m'], 2)} m"
              + (f" (range {rng[0]:.2f}-{rng[1]:.2f} m)" if rng else ""))
    else:
        print(f"engagements: {len(eng)}; interactions in the recording: {n_int}")
    if not len(eng):
        print(f"  no probability reached the threshold {policy.threshold:.3f}: highest "
              f"{fmt_number(float(frames['probability'].max()) if len(frames) else float('nan'))}")
    show = eng.drop_duplicates("track_id") if len(eng) else eng   # first per track
    for e in show.head(MAX_LISTED).itertuples(index=False):
        adv = "" if not np.isfinite(e.advance_s) else f", {e.advance_s:.1f} s before the " \
                                                     "interaction"
        print(f"  t={e.t:9.2f} s engage {e.track_id!s:>8} p={e.probability:.2f} "
              f"at {e.distance_m:.2f} m{adv}")
    if len(eng) > min(len(show), MAX_LISTED):
        print(f"  ... {len(eng) - min(len(show), MAX_LISTED)} more engagements (first of each "
              f"track listed; all in --out)")
    adv = eng.drop_duplicates("track_id")["advance_s"].to_numpy(float) if len(eng) else []
    if np.isfinite(adv).any():
        print(f"advance time (first engagement of each interacting track, "
              f"{int(np.isfinite(adv).sum())} tracks): mean {np.nanmean(adv):.2f} s, min "
              f"{np.nanmin(adv):.2f} s")


def _print_deployment(bundle, data, tracks, threshold: float) -> None:
    """The share of interacting people alarmed >= 2 s before arrival and the false alarms per
    passer-by and per hour of recording at ``threshold``, on the recording's self-labelled
    sequences scored by the model (the same scores the predictor streams)."""
    seqs = data.sequences
    if not len(seqs) or "label" not in seqs or seqs["label"].nunique() < 2:
        print("as the robot meets people: needs interacting people and passers-by in the "
              "recording's sequences")
        return
    pred = predictions_frame(data, bundle.predict_proba(data.samples))
    hours = recording_hours(data.samples)
    print(deployment_line(deployment_figures(pred, seqs, threshold, hours=hours), indent=""))


def _write_replay(args, frames, events) -> None:
    """The events to --out, the per-frame probabilities to --probabilities (default: next to
    --out)."""
    prob_path = args.probabilities
    if prob_path is None and args.out is not None:
        prob_path = args.out.with_name(args.out.stem + ".probabilities.csv")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        events.to_csv(args.out, index=False)
        print(f"wrote {args.out} ({len(events)} events)")
    if prob_path is not None:
        prob_path.parent.mkdir(parents=True, exist_ok=True)
        frames.to_csv(prob_path, index=False)
        print(f"wrote {prob_path} ({len(frames)} rows)")
