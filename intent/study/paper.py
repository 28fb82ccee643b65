"""The paper's own reference numbers, in one place, labelled as the paper's.

Every value here is transcribed from Abbate et al. (2023), "Self-Supervised Prediction of the
Intention to Interact with a Service Robot" (section 4); nothing is computed. Notebooks and
reports print these next to the figures this package measures, never in place of them.

Units: AUROC and precision/recall are fractions in [0, 1]; times in seconds; distances in
metres; counts are numbers of sequences.
"""
from __future__ import annotations

import pandas as pd


#: Citation used in captions.
PAPER = ("Abbate et al. (2023), Self-Supervised Prediction of the Intention to Interact with a "
         "Service Robot")

#: Model keys in the order of the paper's Table 2 rows, and their display labels.
PAPER_MODELS = ("lc", "rf", "mlp", "lstm")
MODEL_LABELS = {"lc": "LC", "rf": "RF", "mlp": "MLP", "lstm": "LSTM", "engagement": "Engagement"}
#: Feature-set keys in the order of the Table 2 columns.
PAPER_FEATURE_SETS = ("f1", "f2", "f3", "f4", "f5", "f6")

#: Paper, Table 2: AUROC on all coffee-break samples pooled (5-fold CV by sequence groups).
TABLE2_POOLED_AUROC = {
    "lc": {"f1": 0.909, "f2": 0.663, "f3": 0.897, "f4": 0.901, "f5": 0.901, "f6": 0.906},
    "rf": {"f1": 0.838, "f2": 0.559, "f3": 0.872, "f4": 0.896, "f5": 0.905, "f6": 0.931},
    "mlp": {"f1": 0.908, "f2": 0.666, "f3": 0.914, "f4": 0.925, "f5": 0.921, "f6": 0.940},
    "lstm": {"f1": 0.919, "f2": 0.659, "f3": 0.894, "f4": 0.906, "f5": 0.895, "f6": 0.913},
}

#: Paper, sec. 4.1.1: the seven distance bins (metres) of Fig. 3: d < 0.75, [0.75, 1),
#: [1, 1.25), [1.25, 2), [2, 2.5), [2.5, 3), d >= 3 (the figure caption says 3.5 m; the text,
#: followed here, says 3 m).
PAPER_BIN_EDGES_M = (0.75, 1.0, 1.25, 2.0, 2.5, 3.0)

#: Paper, Table 1 and sec. 3: data set sizes (sequences).
COFFEE_SEQUENCES = 3422          # "3422 unique sequences", "more than 12 hours"
COFFEE_HOURS_MIN = 12.0          # hours of recording, lower bound
COFFEE_SEQUENCES_PER_DAY = 340   # sec. 4.1.3: "each group contains about 340 sequences"
WAITER_SEQUENCES = 200           # half interacting, half not, one actor
INFO_SEQUENCES = 72              # 12 participants x (3 interacting + 3 not)
INFO_PARTICIPANTS = 12

#: Paper, sec. 3.1: distance-based self-labelling of the coffee data.
LABEL_RADIUS_M = 1.0
LABEL_DWELL_S = 5.0
LABEL_WINDOW_S = 10.0

#: Paper, sec. 3.3: MLP 2 x 30 sigmoid units, LSTM 2 cells with a 10-d hidden state, both
#: "approximately 1500 trainable parameters"; classifier runs at 30 FPS (sensor maximum).
MODEL_PARAMETERS_APPROX = 1500
SENSOR_RATE_HZ = 30.0

#: Paper, sec. 4.1.3 (Fig. 5): SSL on the coffee data: 10 days, 20 runs with shuffled day
#: order; only qualitative statements are given (no table): "median performance steeply
#: increases in the first 4 days (about 1500 sequences); additional training further improves
#: AUROC, with reduced returns".
SSL_N_DAYS = 10
SSL_N_RUNS = 20
SSL_STEEP_DAYS = 4
SSL_STEEP_SEQUENCES = 1500

#: Paper, sec. 4.2.1: waiter robot, AUROC per day (3 days of data; day 0 untrained).
WAITER_DAY_AUROC = {0: 0.500, 1: 0.871, 2: 0.927, 3: 0.944}

#: Paper, sec. 4.2.2 (Fig. 7): waiter model tested on the info-robot data, sequence level.
TRANSFER_SEQUENCE_AUROC = 0.99        # "approximately equal to 0.99"
TRANSFER_THRESHOLD = 0.86             # "for a threshold of about 0.86"
TRANSFER_RECALL = 1.0                 # "we get a recall of 1"
TRANSFER_PRECISION = 0.90             # "and a precision of about 0.90"
TRANSFER_MIN_ADVANCE_S = 3.0          # "an average advance detection time of more than 3 s"

#: Paper, abstract and sec. 4.3: headline claims.
HEADLINE_AUROC_MIN = 0.9              # "accurate classification (i.e. AUROC greater than 0.9)"
HEADLINE_MIN_ADVANCE_S = 3.0          # "advance of more than 3 s" / "always > 3 s"
WALKING_SPEED_M_S = 1.35              # sec. 4.3, average human walking speed cited

#: Paper, sec. 4.1.2: the configuration used for sequence-level, SSL and robot experiments.
PAPER_CHOICE = ("lstm", "f5")


def table2() -> pd.DataFrame:
    """The paper's Table 2 as a DataFrame: rows ``lc, rf, mlp, lstm``, columns ``f1..f6``
    (pooled sample AUROC, coffee-break data, as published)."""
    df = pd.DataFrame(TABLE2_POOLED_AUROC).T.loc[list(PAPER_MODELS), list(PAPER_FEATURE_SETS)]
    df.index.name = "model"
    df.columns.name = "feature_set"
    df.attrs["source"] = PAPER + ", Table 2"
    return df


def waiter_days() -> pd.DataFrame:
    """The paper's waiter-robot AUROC per day (sec. 4.2.1) as a DataFrame ``day, auroc``."""
    df = pd.DataFrame({"day": list(WAITER_DAY_AUROC), "auroc": list(WAITER_DAY_AUROC.values())})
    df.attrs["source"] = PAPER + ", sec. 4.2.1"
    return df


__all__ = [
    "PAPER", "PAPER_MODELS", "MODEL_LABELS", "PAPER_FEATURE_SETS", "TABLE2_POOLED_AUROC",
    "PAPER_BIN_EDGES_M", "COFFEE_SEQUENCES", "COFFEE_HOURS_MIN", "COFFEE_SEQUENCES_PER_DAY",
    "WAITER_SEQUENCES", "INFO_SEQUENCES", "INFO_PARTICIPANTS", "LABEL_RADIUS_M", "LABEL_DWELL_S",
    "LABEL_WINDOW_S", "MODEL_PARAMETERS_APPROX", "SENSOR_RATE_HZ", "SSL_N_DAYS", "SSL_N_RUNS",
    "SSL_STEEP_DAYS", "SSL_STEEP_SEQUENCES", "WAITER_DAY_AUROC", "TRANSFER_SEQUENCE_AUROC",
    "TRANSFER_THRESHOLD", "TRANSFER_RECALL", "TRANSFER_PRECISION", "TRANSFER_MIN_ADVANCE_S",
    "HEADLINE_AUROC_MIN", "HEADLINE_MIN_ADVANCE_S", "WALKING_SPEED_M_S", "PAPER_CHOICE",
    "table2", "waiter_days",
]
