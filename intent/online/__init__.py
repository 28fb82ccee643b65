"""Real-time use: multi-person prediction, the robot's reaction policy, self-supervised loop.

The paper's deployment (sections 2.3, 3.2, 4.2): the classifier runs on every tracked person
at the sensor's frame rate, the robot attends to the closest person predicted to interact, and
it keeps collecting self-labelled sequences and retraining from scratch on all of them.

* :class:`IntentionPredictor` (`predictor`) -- ``update(t, persons) -> {track_id:
  probability}`` once per frame. It reproduces the offline pipeline (:func:`intent.segment`
  -> feature set -> model) *causally*: the same sequences, the same uniform time grid
  ``t0 + k / rate_hz``, the same zero-order hold, the same causal velocity, and for the
  LSTM the same hidden state, stepped in numpy for all people of a frame at once
  (`engines`); per-track state in `slots`, a frame's input and output in `frames`.
* :class:`ReactionPolicy` (`policy`) -- probabilities -> ``engage`` / ``release`` events
  (hysteresis, minimum hold time), or the irreversible decision of
  :func:`intent.evaluate.sequence_metrics`.
* :class:`SequenceStore` (`store`) -- an append-only, crash-safe on-disk store of labelled
  sequences.
* :class:`SelfSupervisedCollector` (`collector`) -- labels each finished track, appends it to
  the store, and ``retrain()`` trains a new model version from scratch on everything stored.
* :func:`replay` (`replay`) -- a recording frame by frame through predictor and policy; the
  engagements scored against the true interactions (`engagement_table`,
  `engagement_summary`); `busy_window`.

The runtime imports neither matplotlib nor the evaluation protocols (only metric functions);
the plots of report 07 are in `intent.study.plots.scenes`. Units: seconds, metres, radians; robot
frame (x forward, y left).
"""
from __future__ import annotations

from .collector import RetrainResult, SelfSupervisedCollector
from .engines import NumpyLSTM
from .frames import FrameResult, OnlineInputError, SequenceEnd
from .policy import ReactionEvent, ReactionPolicy
from .predictor import IntentionPredictor
from .replay import busy_window, engagement_summary, engagement_table, frames_of, replay
from .store import SequenceStore, StoreWarning

__all__ = [
    "OnlineInputError",
    "FrameResult",
    "SequenceEnd",
    "IntentionPredictor",
    "NumpyLSTM",
    "ReactionEvent",
    "ReactionPolicy",
    "SequenceStore",
    "StoreWarning",
    "SelfSupervisedCollector",
    "RetrainResult",
    "replay",
    "frames_of",
    "busy_window",
    "engagement_table",
    "engagement_summary",
]
