"""The paper's claims, checked against the numbers a run measured -- and against controls.

Each notebook's last cell writes a headline JSON (``reports/NN-topic.json``, see
:meth:`intent.study.Run.finish`). :func:`evaluate_claims` turns the headlines into the claims
table of ``reports/index.html`` and ``reports/claims.json``.

A claim is a *rule* on measured numbers. The same rule is evaluated on the study's numbers and
on every *control* named with it -- numbers computed from the same samples and folds by a score
that could have produced the result by accident:

* "better than chance" claims: uniformly random scores (``random``);
* sample-level claims (pooled, per-bin, per-day AUROCs): also time since the sequence began,
  alone (``time_since_start``, its sign learnt), and the presence cues that know only "already
  there": the time within 1 m so far (``dwell_so_far``) and the time standing still within 1 m
  so far (``still_near``) (:data:`intent.evaluate.controls.SAMPLE_CONTROLS`);
* sequence-level claims: random, ``elapsed`` (time since the sequence began with a fixed
  positive sign: its sequence maximum is the duration, the length cue), the closest approach so
  far (``closest_approach``) and the two presence cues
  (:data:`intent.evaluate.controls.SEQUENCE_CONTROLS`); on the robots also the LSTM on f1;
* "needs more than distance" claims: the same model family on f1 and, at sequence level, every
  distance-only rule (closest approach, the presence cues);
* "near chance" claims: a positive control (a rich-feature model) that must *not* be near
  chance.

A control that cannot pass is no control: one whose sequence scores are all equal, or take one
value per fold (:func:`intent.evaluate.controls.sequence_score_degeneracy`), is refused by name
and the claim is ``not available`` until it is mended.

Verdicts: ``holds`` (the rule holds on the study's numbers and fails on every control),
``not informative`` (it holds, but so does a control: the data cannot tell), ``fails`` (the rule
fails on the study's numbers), ``not available`` (a number or a control is missing, e.g. no
ground truth in a recording, or no intervals in quick mode).

"About X" is two-sided: ``|measured - X| <= tolerance``. Every claim with a paper number shows
measured, paper, difference, our 95% interval and whether the paper's value lies inside it.
The tolerances below are this study's reading of the paper's words; each is printed next to its
rule.
"""
from __future__ import annotations

from .base import (CHANCE_TOL, ABOUT_TOL, MARGIN, SSL_MIN_GAIN, SSL_KNEE_MAX_RESIDUAL,
                   SSL_KNEE_MAX_SLOPE_RATIO, KNEE_REL_TOL, EQUIVALENCE_MARGIN,
                   LABEL_MIN_PRECISION, LABEL_MIN_RECALL, TABLE2_MIN_SHARE_IN_CI, OPERATING_RECALL,
                   STATIC_MODELS, DISTANCE_SETS, RICH_SETS, POOR_SETS, NEAR_BINS, FAR_BINS,
                   CONTROL, VERDICTS, HEADLINE_KEYS, format_p)
from .sample import (c_static_distance_chance, c_static_distance_chance_positions,
                     c_position_adds_lstm, c_position_adds_every_model, c_richer_features_per_bin,
                     c_richer_features_mean, c_lstm_f1, c_close_harder, c_pooled, c_table2_cells,
                     c_velocity, c_lstm_far, c_labels)
from .sequence_level import (c_sequence_auroc, c_advance_decreases, c_ssl, c_ssl_knee, c_waiter,
                       c_transfer_auroc, c_transfer_recall, c_transfer_advance, c_waiter_distance,
                       c_info_distance, c_advance_everywhere)
from .ahead import c_coffee_ahead, c_waiter_ahead, c_info_ahead
from .table import (CLAIMS, REAL_CLAIMS, EXPLANATIONS, evaluate_claims, paper_numbers,
                    side_by_side, verdict_counts, anticipation_headlines, ANTICIPATION_KEY,
                    NO_ANTICIPATION, ANTICIPATION_FIELDS)

__all__ = ["CLAIMS", "REAL_CLAIMS", "EXPLANATIONS", "evaluate_claims", "paper_numbers",
           "side_by_side", "verdict_counts", "CHANCE_TOL", "ABOUT_TOL", "MARGIN", "SSL_MIN_GAIN",
           "SSL_KNEE_MAX_RESIDUAL", "SSL_KNEE_MAX_SLOPE_RATIO", "KNEE_REL_TOL",
           "EQUIVALENCE_MARGIN", "LABEL_MIN_PRECISION", "LABEL_MIN_RECALL",
           "TABLE2_MIN_SHARE_IN_CI", "OPERATING_RECALL", "STATIC_MODELS", "DISTANCE_SETS",
           "RICH_SETS", "POOR_SETS", "NEAR_BINS", "FAR_BINS", "CONTROL", "VERDICTS",
           "HEADLINE_KEYS", "format_p", "c_static_distance_chance",
           "c_static_distance_chance_positions", "c_position_adds_lstm",
           "c_position_adds_every_model", "c_richer_features_per_bin", "c_richer_features_mean",
           "c_lstm_f1", "c_close_harder", "c_pooled", "c_table2_cells", "c_velocity", "c_lstm_far",
           "c_labels", "c_sequence_auroc", "c_advance_decreases", "c_ssl", "c_ssl_knee",
           "c_waiter", "c_transfer_auroc", "c_transfer_recall", "c_transfer_advance",
           "c_waiter_distance", "c_info_distance", "c_advance_everywhere", "c_coffee_ahead",
           "c_waiter_ahead", "c_info_ahead", "anticipation_headlines", "ANTICIPATION_KEY",
           "NO_ANTICIPATION", "ANTICIPATION_FIELDS"]

from ..._lazy import moved_modules  # noqa: E402

__getattr__ = moved_modules(__name__, {"meeting": "ahead", "sequence": "sequence_level"})
