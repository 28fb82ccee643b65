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
from intent.study import realdata

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_SEQUENCES = None  # None: the scenario's full size (smaller in quick mode), or all of a recording
PLACES = None  # None means every shipped place with at least 30 positive sequences

# %%
run = study.start("08-real-recordings", globals())

# %% [markdown]
# # The study on real people: public pedestrian recordings
#
# Every other report runs on the simulator. Here the paper's protocol runs on real people: the
# public UCY Zara and ETH Hotel recordings (`../shared/data`, positions only, 2.5 Hz), where a
# *place* of the scene plays the robot and labels itself as the paper's robot does (a shop door:
# "the track ends within 1 m of the door", as an event; a bench: the 1 m / 5 s stay). The places,
# their coordinates and the reasoning behind them are sidecars in `intent/places/`. A place is
# studied only with at least 30 positive sequences; the others are listed with their counts.
# The recordings have **no orientation**: only f1 (distance) and f3 (position x, y) exist, so
# f2 and f4-f6 and the engagement baseline (which needs head yaw) are not available here. This
# notebook runs on the shipped recordings whatever `DATA` is, and is skipped with a note where
# they are absent.

# %%
counts = realdata.counts_table()
studies = realdata.study_places(run, PLACES, counts=counts, seed=SEED)
counts

# %% [markdown]
# ## Where people walk, by label
# Each place's sequences in its own robot frame (x toward where people come from, y left,
# metres): people who go through the door (positive) and those who walk past.

# %%
realdata.trajectories(studies, seed=SEED);

# %% [markdown]
# ## Distance bins
# The paper's seven bins, unless the place's range leaves one of them without a class; then
# neighbouring bins are merged, as the table says.

# %%
realdata.bins_table(studies)

# %% [markdown]
# ## f1 and f3 for LC, RF, MLP and LSTM: pooled and within the bins
# Cross-validated by sequence (the recordings do not say who is who across tracks), 95%
# bootstrap intervals over sequences (none in quick mode). The paper's Table 2 beside the
# pooled AUROC.

# %%
realdata.auroc_tables(studies, "pooled_auroc")

# %%
realdata.per_bin_figures(studies);

# %%
realdata.auroc_tables(studies, "mean_bin_auroc")

# %% [markdown]
# ## Controls
# Random scores, time since the sequence began (learnt sign; `elapsed` with a fixed sign), the
# closest approach so far and the presence cues (time within 1 m so far, time standing still
# within 1 m so far), by the same protocol: a result that a control also reaches could have come
# by accident.

# %%
realdata.controls_tables(studies)

# %% [markdown]
# ## Sequence level: the irreversible decision
# The LSTM on f3 (the richest set the recordings support): sequence ROC, precision, recall and
# advance time against the threshold, beside the controls. Here the interaction is the
# person's track ending at the door, so the advance time is the time from the decision to
# going through the door.

# %%
realdata.sequence_figures(studies);

# %%
realdata.sequence_tables(studies)

# %% [markdown]
# ## Self-supervised "days"
# Consecutive time slices of the recordings (recording after recording, each in time order)
# play the days; as in `05-ssl-days`, each day's model is trained on the slices before it, in
# shuffled order, and scored by the mean per-bin AUROC, beside the controls.

# %%
realdata.ssl_figures(studies);

# %%
realdata.ssl_tables(studies)

# %% [markdown]
# ## Transfer across places
# Trained on every sequence of one place, tested on another, as the paper moves its model
# from the waiter to the information robot. With a single studied place that pools two
# recordings, the transfer goes from one recording's door to the other's (each part alone has
# fewer than 30 positives: read the numbers with that in mind).

# %%
tr = realdata.transfer_study(run, studies, seed=SEED)
realdata.transfer_table(tr)

# %% [markdown]
# ## The paper's position-only claims on real people
# The same rules and controls as the simulated study (`intent.claims`): f1 near chance within
# a bin for the static models (positive control: the same models on f3), the LSTM above
# chance on f1, (x, y) adding to distance, the advance falling as the threshold rises, SSL
# improving over the days. The index page shows them beside the simulated verdicts.

# %%
realdata.claims_table(studies)

# %%
run.finish(realdata.headline(studies, counts, tr, realdata.missing_data_message()))
