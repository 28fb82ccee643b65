# ---
# jupyter:
#   jupytext:
#     notebook_metadata_filter: kernelspec,-jupytext.text_representation.jupytext_version
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3 (intent .venv)
#     language: python
#     name: python3
# ---

# %%
import intent
from intent import study
from intent.study import explore, plots

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario or the path of a recording
SEED = 0
QUICK = False  # True means the small data of the quick run
N_SEQUENCES = None
MODELS = ["lc", "rf", "mlp", "lstm"]
FEATURE_SETS = ["f1", "f3", "f5"]
CONFIG = ("lstm", "f5")  # the model whose decision the threshold sets
LEAD_S = 3.0  # anticipation view: the decision at least this many seconds before arrival within 1 m
N_FOLDS = 5  # the paper's 5 folds (fewer in quick mode)

# %%
N_FOLDS = study.protocol_sizes(QUICK, n_folds=N_FOLDS)
run = study.start("12-explore", globals(), reads=("02-feature-ablation",))

# %% [markdown]
# # Explore: pick an operating point for your robot
#
# Interactive, for JupyterLab only (`make lab`, then open this notebook and run all cells); `make reproduce` does not run or export it. The sliders set the decision threshold, the view (the paper's protocol, or **anticipation**: only what comes at least `lead` seconds before the person first enters 1 m, as in reports 04 and 06) and the distance bins; the figure redraws precision, recall and the mean advance time of the irreversible decision (report 04) and the AUROC within each bin for every model and feature set (report 03). The predictions are the cross-validated ones of report 02, read from the cache when the same `DATA`, `SEED`, `QUICK` and protocol were rendered before (otherwise they are fitted now, which takes as long as report 02). The logic is `intent.explore.explore`, callable without widgets.

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_sets = run.feature_sets(data, FEATURE_SETS)
table, preds = run.ablation(data, MODELS, feature_sets, n_folds=run.setting("n_folds", N_FOLDS),
                            n_boot=0, return_predictions=True)
preds = {k: v for k, v in preds.items() if k[0] in MODELS}

# %%
explore.explorer(preds, data.labelled.sequences, config=CONFIG)

# %% [markdown]
# Without widgets, the same numbers for one choice (here the paper's robot threshold and the paper's bins):

# %%
res = explore.explore(preds, data.labelled.sequences, config=CONFIG, threshold=0.86)
res.grid.round(3)

# %% [markdown]
# The same threshold on the anticipation view: the decision must come at least `LEAD_S` seconds before the person's arrival within 1 m (the bins below 1 m are empty there), with the positives kept and left out:

# %%
ahead = explore.explore(preds, data.labelled.sequences, config=CONFIG, threshold=0.86, view="anticipation", lead_s=LEAD_S)
explore.decision_table(res, ahead)

# %% [markdown]
# Person by person, as the robot meets them: the configuration's score over time for a few
# interacting people (time relative to their arrival within 1 m, dashed) and passers-by, with
# each one's alarm at the threshold (the dot: their first sample above it; on a passer-by, a
# false alarm).

# %%
plots.figure(plots.alarm_timelines(preds[tuple(CONFIG)], data.labelled.sequences, 0.86, seed=SEED),
    "Scores of four interacting people (top, time relative to arrival within 1 m) and four passers-by (bottom), the first sample above 0.86 marked.")

# %%
run.finish({"summary": {"threshold": res.threshold, "recall": res.at["tpr"],
                        "precision": res.at["precision"],
                        "advance_s": res.at["advance_time_s"],
                        "share_decided_before_arrival": res.at["share_decided_before_arrival"],
                        f"recall {LEAD_S:g} s before arrival": ahead.at["tpr"]}})
