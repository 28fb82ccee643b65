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
from intent.study import paper, plots

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_SEQUENCES = None  # None: the scenario's full size (smaller in quick mode), or all of a recording
SENSITIVITY_SEQUENCES = 1200  # coffee sequences per setting of the label-noise table (fewer in quick mode)

# %%
SENSITIVITY_SEQUENCES = study.protocol_sizes(QUICK, sensitivity_sequences=SENSITIVITY_SEQUENCES)
run = study.start("01-labeling", globals(), reads=("00-data",))

# %% [markdown]
# # Self-labelling: the robot labels its encounters in hindsight
#
# The paper labels the coffee data with a distance heuristic: an interaction is detected when a
# person stays within 1 m of the machine for 5 s without interruption; it takes place at the end
# of that stay, and the samples of the preceding 10 s are positive. The robot scenarios use their
# own signal instead (the chocolate taken, the head touched). Here: the heuristic at work, what
# it kept and dropped, and, on simulated data, how well it agrees with what the simulated people
# actually intended (a check the paper could only make by eye: "we empirically verified that
# such criterion is very effective").

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
segments = data.segments()

# %%
plots.figure(plots.labeling_timeline(segments, data.labelled, radius_m=paper.LABEL_RADIUS_M, dwell_s=paper.LABEL_DWELL_S, window_s=paper.LABEL_WINDOW_S, seed=SEED, intents=plots.true_intents(data)),
    "Distance to the machine over time for three self-labelled interacting sequences, each titled with its person's true intent (simulator): the 1 m radius, the 5 s stay that fires the label and the 10 s window of positive samples.")

# %% [markdown]
# ## What the labelling kept
# Positive sequences are cut at the interaction; the samples of their last 10 s are positive.
# Their earlier samples are kept as *history*: the sequence models see every sequence from its
# real start, but these samples are left out of the training loss and of every sample-level
# metric (`early_positive="history"`; the paper's readings, dropping them or labelling them 0,
# are options of the labellers).

# %%
plots.label_report(data)

# %% [markdown]
# ## Why history, not cutting: the length cue
# Cutting positive sequences to their last 10 s while negative ones keep their whole length
# hands the classifier a cue that says nothing about intention: time since the sequence began.
# Below, that time used alone as the score (a logistic regression on it, 5-fold), with positive
# sequences cut as in the paper ("drop") and fed from their real start ("history", this
# study's default). The same time is a control of every per-bin and sequence claim.

# %%
cue = study.length_cue(data, n_folds=run.setting("n_folds"), seed=SEED)
cue

# %% [markdown]
# ## Agreement with the simulator's ground truth
# Each simulated person has an intent (interact, pass, linger, visit the tap or fridge, ...).
# The heuristic is not told it; the table shows which intents it labels as interacting. People
# chatting within 1 m for more than 5 s are the heuristic's false positives the paper's setting
# implies; a recording has no ground truth, and says so.

# %%
plots.label_agreement(data)

# %%
plots.label_agreement_summary(data)

# %% [markdown]
# ## Is the heuristic "very effective"? Its precision and recall, beside two control labellers
# The paper "empirically verified that such criterion is very effective". Measured against the
# simulator's truth, beside labellers that must do worse if the 5 s stay matters: any approach
# within 1 m, and random labels at the same positive rate.

# %%
quality = study.label_quality(data, seed=SEED)
study.label_quality_table(quality)

# %% [markdown]
# ## How label noise moves the results
# The same measurements on coffee data simulated at the default settings and with the world
# before this study tightened it: people mingling near the machine (inside 1 m) and ID switches
# at close range turned back up. A reader sees how much the self-labels' precision moves the
# AUROCs of the LSTM on f5 and of the best static model.

# %%
sensitivity = study.label_noise_sensitivity(data, seed=SEED, n_sequences=run.setting("sensitivity_sequences", SENSITIVITY_SEQUENCES),
    n_folds=run.setting("n_folds"), lstm=run.model("lstm"), mlp=run.model("mlp"))
sensitivity

# %%
run.finish(study.headline_labeling(data, quality, cue, sensitivity))
