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
SPREAD_SEEDS = [0, 1, 2]  # training seeds of the main configurations' spread (0 is this report's fit; 0 and 1 in quick mode)

# %%
N_FOLDS, N_BOOT = study.protocol_sizes(QUICK, n_folds=N_FOLDS, n_boot=N_BOOT)
SPREAD_SEEDS = SPREAD_SEEDS[:2] if QUICK else SPREAD_SEEDS
run = study.start("03-per-bin-auroc", globals(), reads=("02-feature-ablation",))

# %% [markdown]
# # Intention independent of distance: AUROC within distance bins
#
# The pooled AUROC rewards knowing the distance. The paper's Fig. 3 therefore scores each model
# within seven distance bins (d < 0.75, 0.75-1, 1-1.25, 1.25-2, 2-2.5, 2.5-3, >= 3 m), where
# distance alone is no longer informative, and averages the bins. The same cross-validated
# predictions as in `02-feature-ablation` (read from the cache), plus the engagement heuristic.

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_sets = run.feature_sets(data, FEATURE_SETS)
n_folds = run.setting("n_folds", N_FOLDS)
table, preds = run.ablation(data, MODELS, feature_sets, n_folds=n_folds,
                            n_boot=run.setting("n_boot", N_BOOT), return_predictions=True)

# %%
plots.figure(plots.per_bin_grid(table), "AUROC within each distance bin (columns) and their mean, per model (rows) and feature set (colours), with 95% intervals where computed; dotted: chance.")

# %% [markdown]
# The paper gives Fig. 3 only as a graphic, without its numbers: the comparison with it is
# qualitative (the statements below), not number by number.
#
# ## Counts and intervals per bin
# Scored samples, positives and sequences in each bin (the paper chose its bins for about equal
# counts), then the AUROC of every model and feature set in every bin with its 95% bootstrap
# interval (persons resampled where known; the bins' intervals come from the replicates of the
# mean's). Quick mode computes no intervals.

# %%
plots.per_bin_counts(table)

# %%
plots.per_bin_auroc_table(table)

# %% [markdown]
# The paper observes: f1 alone is near chance within a bin for the static models (LC, RF, MLP);
# richer features are better for every model; the LSTM beats chance even on f1, because it sees
# how the distance changes; with rich features close range is harder than far range (people
# mingle near the machine). The claims table on the index page checks each on these numbers.

# %%
plots.auroc_table(table, "mean_bin_auroc")

# %% [markdown]
# ## Controls, within the bins
# Random scores, time since the sequence began (learnt sign; `elapsed` with a fixed sign), the
# closest approach so far, and the presence cues (time within 1 m so far, time standing still
# within 1 m so far), scored within the same bins: a claim that also holds for one of them is not
# informative.

# %%
plots.controls_table(table)

# %% [markdown]
# ## Does the LSTM benefit from explicit velocity?
# The paper: the LSTM "does not benefit" from f6's velocity (it infers motion from the positions).
# A paired bootstrap of f6 - f5; the MLP, which has no history, is the positive control: for it
# the velocity is new information. "Does not benefit" is read as an equivalence: two one-sided
# tests that the difference lies within +/-0.02 AUROC (the 90% interval inside the margin);
# both intervals are shown, so a reader can apply another margin.

# %%
vt = study.velocity_tests(preds, n_boot=run.setting("n_boot_seq"), seed=SEED)
plots.velocity_table(vt)

# %% [markdown]
# ## How far a training seed moves the main configurations (beyond the paper)
# The same data and folds, only the training seed changed (weights, shuffling and validation
# split) for the LSTM and the MLP on f5 and f6: a difference between two configurations smaller
# than this spread is not a difference (e.g. a three times longer LSTM schedule moved f5's mean
# per-bin AUROC by +0.012). Seed 0 is this report's own fit, read from the cache.

# %%
spread = study.seed_spread_study(DATA, n_sequences=study.resolve_n_sequences(DATA, N_SEQUENCES, QUICK), seeds=SPREAD_SEEDS, n_folds=n_folds, fold_seed=SEED, quick=QUICK, feature_sets=feature_sets)
run.skipped(spread.attrs.get("skipped"))
study.spread_summary(spread)

# %%
plots.figure(plots.world_figures.seed_spread(spread, study.spread_reference(table)), "Mean AUROC within the distance bins (left) and sequence AUROC (right) of the main configurations for each training seed; crosses: this report's value (seed 0).")

# %% [markdown]
# ## Before the person arrives (beyond the paper)
# The same bins scored only on the samples before the person first comes within 1 m (both
# classes; arrival as in report 04): the bins below 1 m are empty there, so the claims that live
# in them have no reading before arrival. The presence controls are zero there by construction
# and are left out; the velocity test is repeated on these samples.

# %%
view_table = study.anticipation_ablation(preds, data.labelled, n_boot=run.setting("n_boot", N_BOOT), seed=SEED)
plots.figure(plots.per_bin_grid(view_table), "Before arrival within 1 m: AUROC within each distance bin and their mean, per model and feature set, with 95% intervals where computed (the bins below 1 m are empty).")

# %%
view_vt = study.velocity_tests(evaluate.anticipation_predictions(preds, data.labelled.sequences), n_boot=run.setting("n_boot_seq"), seed=SEED)
plots.velocity_table(view_vt)

# %% [markdown]
# ## The best configuration against the paper's choice (beyond the paper)
# A paired bootstrap over sequences: is the best model / feature set of this run really better
# than the LSTM on f5 that the paper carries forward?

# %%
plots.best_vs_paper_choice(table, preds, n_boot=run.setting("n_boot_seq"), seed=SEED)

# %%
run.finish(study.headline_per_bin(table, vt, view_table, view_vt, spread))
