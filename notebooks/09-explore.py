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
from intent.study import explore

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario or the path of a recording
SEED = 0
QUICK = False  # True means the small data of the quick run
N_SEQUENCES = None
MODELS = ["lc", "rf", "mlp", "lstm"]
FEATURE_SETS = ["f1", "f3", "f5"]
CONFIG = ("lstm", "f5")  # the model whose decision the threshold sets
N_FOLDS = 5  # the paper's 5 folds (fewer in quick mode)

# %%
N_FOLDS = study.protocol_sizes(QUICK, n_folds=N_FOLDS)
run = study.start("09-explore", globals())

# %% [markdown]
# # Explore: pick an operating point for your robot
#
# Interactive, for JupyterLab only (`make lab`, then open this notebook and run all cells); `make reproduce` does not run or export it. The sliders set the decision threshold and the distance bins; the figure redraws precision, recall and the mean advance time of the irreversible decision (report 04) and the AUROC within each bin for every model and feature set (report 03). The predictions are the cross-validated ones of report 02, read from the cache when the same `DATA`, `SEED`, `QUICK` and protocol were rendered before (otherwise they are fitted now, which takes as long as report 02). The logic is `intent.explore.explore`, callable without widgets.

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

# %%
run.finish({"summary": {"threshold": res.threshold, "recall": res.at["tpr"],
                        "precision": res.at["precision"],
                        "advance_s": res.at["advance_time_s"]}})
