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
MODEL = "lstm"
FEATURE_SET = "f5"
N_DAYS = 10  # the paper's 10 days (fewer in quick mode)
N_RUNS = 20  # the paper's 20 shuffled runs (fewer in quick mode)

# %%
N_DAYS, N_RUNS = study.protocol_sizes(QUICK, n_days=N_DAYS, n_runs=N_RUNS)
run = study.start("05-ssl-days", globals(), reads=("00-data",))

# %% [markdown]
# # Self-supervised learning over days
#
# The robot starts untrained (day 0, chance), collects a day of self-labelled encounters, trains a
# new model on everything collected so far, and uses it the next day. The paper (sec. 4.1.3,
# Fig. 5) splits the coffee data into 10 contiguous days of about 340 sequences and repeats the
# experiment 20 times with the days in shuffled order; the score is the mean per-bin AUROC.

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_set = run.feature_set(data, FEATURE_SET)
tab = evaluate.ssl_days(data.labelled, run.model(MODEL), feature_set,
                        n_days=run.setting("n_days", N_DAYS), n_runs=run.setting("n_runs", N_RUNS),
                        seed=SEED)

# %%
plots.figure(plots.ssl_boxplots(tab), "Mean AUROC within the distance bins of each day's model over the shuffled runs (day 0: no model, chance); dashed: the day by which the paper's median rises steeply.")

# %% [markdown]
# The paper gives Fig. 5 only as a graphic with two statements (a steep rise over the first 4
# days, about 1500 sequences, then smaller gains): the comparison is qualitative, marked on the
# plot. The sequences of each day group (in time order; every run collects them in another
# order):

# %%
plots.ssl_day_counts(data.labelled, run.setting("n_days", N_DAYS))

# %% [markdown]
# The paper: "median performance steeply increases in the first 4 days (about 1500 sequences);
# additional training further improves AUROC, with reduced returns". Per day:

# %%
plots.ssl_table(tab)

# %% [markdown]
# ## Controls: the same protocol on scores that learn nothing of intention
# Random scores, time since the sequence began (a logistic regression on it, retrained every
# day like the model), and the presence cues (time within 1 m so far, time standing still within
# 1 m so far; fixed cues, nothing is refitted). A curve of theirs that also "improves" would make
# the model's curve uninformative.

# %%
ctl = study.ssl_controls(data.labelled, n_days=run.setting("n_days", N_DAYS), n_runs=run.setting("n_runs", N_RUNS), seed=SEED)
plots.ssl_controls_table(tab, ctl)

# %% [markdown]
# ## As the robot meets people
# The same runs read as a robot meets people (report 04): each day's model scores the day's
# people at every sample, and each person's maximum over a 2 s window ending 2 s before arrival
# within 1 m (at a random time of a passer-by's track) is ranked: the matched AUROC, whose
# chance level is 0.5 (day 0, with no model, is 0.5 by construction). The controls score the
# same windows; the presence cues are not zero here (a passer-by may have come near before its
# window). Does self-supervision teach the robot to foresee, or only to recognise someone
# already at the machine? Median per day:

# %%
plots.ssl_controls_table(tab, ctl, view="anticipation")

# %%
run.finish(study.headline_ssl(tab, ctl))
