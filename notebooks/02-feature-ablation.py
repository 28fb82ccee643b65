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
from intent import evaluate, study
from intent.study import paper, plots

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_SEQUENCES = None  # None: the scenario's full size (smaller in quick mode), or all of a recording
MODELS = ["lc", "rf", "mlp", "lstm", "engagement"]
FEATURE_SETS = ["f1", "f2", "f3", "f4", "f5", "f6"]
N_FOLDS = 5  # the paper's 5 folds (fewer in quick mode)
N_BOOT = 200  # bootstrap replicates over sequences for the 95 percent intervals (none in quick mode)

# %%
N_FOLDS, N_BOOT = study.protocol_sizes(QUICK, n_folds=N_FOLDS, n_boot=N_BOOT)
run = study.start("02-feature-ablation", globals(), reads=("00-data",))

# %% [markdown]
# # Which cues matter: models x feature sets, all samples pooled
#
# The paper's Table 2: 5-fold cross-validation, every sample of every sequence scored out of
# fold, and the AUROC over all samples pooled, for four classifiers (LC, RF, MLP, LSTM) and six
# feature sets (f1 distance, f2 torso yaw, f3 position, f4 + torso yaw, f5 + head yaw, f6 +
# velocity). The paper forms its folds from groups of sequences; one person may then have
# sequences in both the training and the test folds. Where the data know who is who (the
# simulator does), the folds here group by person instead, so that no person is in both, and the
# 95% bootstrap intervals resample persons; the paper's sequence folds are compared below.
# Beyond the paper: the training-free engagement heuristic (Webb-Lemaignan visual social
# engagement, on f5's pose) as a baseline, and six controls scored by the same protocol: random
# scores; time since the sequence began, alone (its sign learnt, and `elapsed` with a fixed
# positive sign); the closest approach so far; and two that know only "already there": the time
# spent within 1 m so far (`dwell_so_far`) and the time spent standing still within 1 m so far
# (`still_near`).

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_sets = run.feature_sets(data, FEATURE_SETS)
n_folds = run.setting("n_folds", N_FOLDS)
table, preds = run.ablation(data, MODELS, feature_sets, n_folds=n_folds,
                            n_boot=run.setting("n_boot", N_BOOT), return_predictions=True)

# %%
plots.auroc_table(table, "pooled_auroc")

# %% [markdown]
# Pooled over all distances, every feature set that carries the distance scores high, because
# distance alone says a lot about who ends up at the machine; the paper finds 0.84-0.94 with
# them and 0.56-0.67 with the torso yaw alone (f2).

# %%
plots.figure(plots.pooled_bars(table), "Pooled sample-level AUROC per model and feature set with 95% intervals; black diamonds: the paper's Table 2.")

# %% [markdown]
# ## Controls
# The same protocol on scores that know nothing of intention. A claim about these numbers counts
# only where the controls fall short of it (the claims table on the index page checks each).

# %%
plots.controls_table(table)

# %% [markdown]
# ## Before the person arrives (beyond the paper)
# The same models and controls scored only on the samples before the person first comes within
# 1 m (both classes; arrival as in report 04): what a robot could know before someone stands at
# the machine. The presence controls are zero there by construction and are left out.

# %%
view_table = study.anticipation_ablation(preds, data.labelled, n_boot=run.setting("n_boot", N_BOOT), seed=SEED)
plots.auroc_table(view_table, "pooled_auroc")

# %% [markdown]
# ## Folds by person against the paper's folds by sequence
# How much the grouping changes the numbers (the same seed and fold count; a change means the
# models had learnt something about the persons themselves).

# %%
study.grouping_comparison(data.labelled, [(run.model("lstm"), "f5", "LSTM f5"), ("rf", "f5", "RF f5"), ("lc", "f1", "LC f1")], n_folds=n_folds, seed=SEED)

# %% [markdown]
# ## Average precision (beyond the paper)
# Its chance level is not 0.5 but the share of positive samples (last row).

# %%
plots.auroc_table(table, "average_precision")

# %% [markdown]
# ## Training: until the validation loss stops improving (beyond the paper)
#
# The LSTM and the MLP train until the loss on a held-out 15% (LSTM: of the training
# sequences) or 10% (MLP: of the training samples) stops improving, and keep the best epoch's
# weights; the epoch bound is a safety net that a converged fit does not reach. Below: the
# validation loss per epoch of each fold's fit (f5), then the stopping epochs of every fit.

# %%
plots.figure(plots.training_curves(preds), "Validation (solid) and training (dashed) loss per epoch of every fold's fit on f5; dot: the epoch kept.")

# %%
plots.stopping_table(preds)

# %%
run.finish(study.headline_ablation(table, view_table))
