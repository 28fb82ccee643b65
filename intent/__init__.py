"""intent: predict whether a person near a service robot is about to interact with it.

A reproduction and toolkit of Abbate et al. (2023), "Self-Supervised Prediction of the
Intention to Interact with a Service Robot". The package follows the data:

load -> segment -> label -> features -> models -> evaluate -> study -> report, plus simulate
and online.

Units everywhere: metres, seconds, radians. Robot frame: x forward, y left, yaw
counter-clockwise from +x. Heavy modules (torch models, simulator) are imported on first use.
"""
from __future__ import annotations


# First, before numpy and torch load: pin the arithmetic (the kernels and thread counts that
# decide the floating-point bits), so that a seed gives the same numbers on the x86-64 machines
# with AVX2 of one CPU vendor ($INTENT_ARITHMETIC=native turns it off; see intent.arithmetic).
from . import arithmetic as _arithmetic

_arithmetic.pin()

from .features import (FEATURE_SETS, VELOCITY_TAU_S, FeatureSet, VelocityFilter, add_velocity,
                       available_feature_sets, causal_velocity, distance, feature_matrix,
                       get_feature_set)
from .config import SCENARIOS
from .dataset import Dataset, label_simulation, load_dataset
from .label import LabelledData, anchor_window, label_by_distance, label_by_events
from .load import read_events, read_kinect_json, read_tracks, read_ucy, write_tracks
from .schema import (COLUMN_UNITS, KINECT_JOINTS, REQUIRED_COLUMNS, YAW_COLUMNS, SensorPose,
                     TrackTableError, validate_tracks, wrap_angle)
from .segment import segment
# The simulator is a package named like its entry point: import the function eagerly so that
# ``intent.simulate`` is always the function (a lazy import would rebind it to the module).
from .simulate import (CoffeeWorld, InfoWorld, Sensor, Simulation, TrackerNoise, WaiterWorld,
                       simulate, write_kinect_json)

__version__ = "0.1.0"

# name -> module, imported lazily (keeps `import intent` light: no torch until needed).
_LAZY: dict[str, str] = {
    "make_model": "models",
    "MODEL_NAMES": "models",
    "StaticClassifier": "models",
    "LSTMClassifier": "models",
    "EngagementScore": "models",
    "engagement_score": "models",
    "sequence_slices": "models",
    "n_parameters": "models",
    "read_trajectories": "formats",
    "load_place": "places",
    "to_robot_frame": "formats",
    "save_model": "models.bundle",
    "load_model": "models.model_file",
    "ModelBundle": "models.bundle",
    "IntentionPredictor": "online",
    "ReactionPolicy": "online",
    "replay": "online",
    "read_ros4hri_bag": "rosbag",
    "ros4hri_engagement_table": "study.ros4hri",
    "PAPER_BINS": "evaluate",
    "BIN_LABELS": "evaluate",
    "DEFAULT_THRESHOLDS": "evaluate",
    "fold_assignment": "evaluate",
    "cross_val_predict_sequences": "evaluate",
    "predictions_frame": "evaluate",
    "fit_predict": "evaluate",
    "auroc": "evaluate",
    "pooled_auroc": "evaluate",
    "average_precision": "evaluate",
    "per_bin_auroc": "evaluate",
    "mean_bin_auroc": "evaluate",
    "sequence_table": "evaluate",
    "SequenceMetrics": "evaluate",
    "sequence_metrics": "evaluate",
    "day_groups": "evaluate",
    "ssl_days": "evaluate",
    "ssl_summary": "evaluate",
    "waiter_days": "evaluate",
    "TransferResult": "evaluate",
    "transfer": "evaluate",
    "bootstrap_ci": "evaluate",
    "paired_bootstrap_test": "evaluate",
    "ablation_predictions": "evaluate",
    "run_feature_ablation": "evaluate",
    "ablation_table": "evaluate",
    "best_configuration": "evaluate",
    "clear_cache": "evaluate",
    "default_n_jobs": "evaluate",
}


#: sub-packages and modules reached as ``intent.X`` (imported on first use); paper, plots,
#: claims, realdata and explore live in intent.study
_SUBMODULES = {"online": "online", "models": "models", "evaluate": "evaluate", "report": "report",
               "places": "places", "study": "study",
               "paper": "study.paper", "plots": "study.plots", "claims": "study.claims",
               "realdata": "study.realdata", "explore": "study.explore"}


from ._lazy import lazy_attributes, moved_modules  # noqa: E402

__getattr__, __dir__ = lazy_attributes(__name__, globals(), _LAZY, _SUBMODULES)
__getattr__ = moved_modules(__name__, {"sources": "cache"}, then=__getattr__)


__all__ = [
    "FEATURE_SETS", "VELOCITY_TAU_S", "FeatureSet", "VelocityFilter", "add_velocity",
    "available_feature_sets", "causal_velocity", "distance", "feature_matrix",
    "get_feature_set", "LabelledData", "label_by_distance", "label_by_events", "anchor_window",
    "KINECT_JOINTS", "SensorPose", "read_kinect_json", "read_tracks", "read_ucy", "read_events",
    "write_tracks", "COLUMN_UNITS", "REQUIRED_COLUMNS", "YAW_COLUMNS", "TrackTableError",
    "validate_tracks", "wrap_angle", "segment", "Dataset", "load_dataset", "label_simulation", "SCENARIOS",
    "CoffeeWorld", "InfoWorld", "Sensor", "Simulation", "TrackerNoise", "WaiterWorld",
    "simulate", "write_kinect_json", *_LAZY,
]
