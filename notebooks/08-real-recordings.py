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
from intent.study import realdata, realplaces

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_SEQUENCES = None  # None: the scenario's full size (smaller in quick mode), or all of a recording
PLACES = None  # None means every shipped place with at least 30 positive sequences

# %%
# the ROS4HRI table at the end reads report 07's headline (and waits there for it)
run = study.start("08-real-recordings", globals(), reads_headlines=("07-deployment",))

# %% [markdown]
# # The study on real people: public pedestrian recordings and the robot's own bags
#
# Every other report runs on the simulator. Here the paper's protocol runs on real people: the
# public UCY Zara, UCY students01 and ETH Hotel recordings (hand-annotated, 2.5 Hz) and the
# Edinburgh Informatics Forum (an automatic overhead tracker, about 9 Hz), all in
# `../shared/data`, positions only. A *place* of the scene plays the robot and labels itself as
# the paper's robot does (a shop door or a staircase: "the track ends within 1 m of it", as an
# event; a stand or a bench: the 1 m / 5 s stay). The places, their coordinates and the
# reasoning behind them are sidecars in `intent/places/`. A place is studied only with at least
# 30 positive sequences; the others are listed with their counts (quick mode studies two of
# the qualifying places, which between them take every code path, and says which it leaves). Every result is shown on the
# paper's protocol and on the anticipation view (only what is known before the person arrives
# within 1 m, with the presence and length controls). At the end, the ROS4HRI bags (a real robot,
# head yaw) sit beside them. Anticipation as a robot meets these people, and the predictors
# trained to anticipate, are report `09-anticipation`.
# The recordings have **no orientation**: only f1 (distance) and f3 (position x, y) exist, so
# f2 and f4-f6 and the engagement baseline (which needs head yaw) are not available here. This
# notebook runs on the shipped recordings whatever `DATA` is, and is skipped with a note where
# they are absent.

# %%
counts = realdata.counts_table()
studies = realdata.study_places(run, PLACES, counts=counts, seed=SEED)
counts

# %% [markdown]
# ## How each studied place was chosen, and what moving it does
# A point chosen by a search for the most positives owes part of its count to the exact point:
# the count at the point beside the least, median and most at the 8 neighbours 0.25 m and
# 0.5 m away (world frame; the rest of the sidecar unchanged; in quick mode 0.5 m only).

# %%
realplaces.neighbours_table(studies, quick=QUICK)

# %% [markdown]
# ## What the camera sees of each place
# The share of the 4 m social circle (its area and its edge) and of the 1 m circle inside the
# recording's frame, through its homography. Outside the frame nobody is tracked: people who
# come from there appear inside the circle.

# %%
realplaces.visibility_table(studies)

# %% [markdown]
# How each sequence enters the social circle, by label: at its edge (the entry was seen), at
# the image border (from the unobserved part), already there when the recording starts, or a
# track that begins inside the circle (a tracker start or break).

# %%
realplaces.entries_table(studies)

# %% [markdown]
# The recordings' time base: the interval between a track's annotations and the median
# walking speed of moving people (about 1.3-1.4 m/s for walkers; a clock off by a factor shows
# as a speed off by it, and stretches the 10 s window and every advance time by it).

# %%
realplaces.time_base_table(studies)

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
# What the unobserved entries do: the LSTM on f3's sequence AUROC (its out-of-fold
# predictions, no refit) over every sequence and over those whose entry was seen, on the
# paper's protocol and before arrival.

# %%
realplaces.entry_sensitivity(studies)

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
# Trained on every sequence of one place, tested untouched on another (every ordered pair of
# studied places from different recordings), as the paper moves its model from the waiter to
# the information robot, beside the same controls, on the paper's protocol and before arrival.

# %%
tr = realdata.transfer_study(run, studies, seed=SEED)
realdata.transfer_table(tr)

# %% [markdown]
# What transfers, in one sentence computed from the table:

# %%
run.say(realplaces.transfer_summary(tr))

# %% [markdown]
# ## The paper's position-only claims on real people
# The same rules and controls as the simulated study (`intent.claims`): f1 near chance within
# a bin for the static models (positive control: the same models on f3), the LSTM above
# chance on f1, (x, y) adding to distance, the advance falling as the threshold rises, SSL
# improving over the days; each on the paper's protocol and before arrival within 1 m. The
# index page shows them beside the simulated verdicts.

# %%
realdata.claims_table(studies)

# %% [markdown]
# ## The real robot beside the places: the ROS4HRI engagement bags
# One or two people in front of a robot's camera, engaging or not (`../shared/data/ros4hri_engagement`,
# Apache-2.0; the only real recordings here with a robot and head yaw). The AUROC of ranking
# the ENGAGED persons above the DISENGAGED ones (the levels the ROS4HRI package's own test
# expects) by our engagement baseline, beside distance alone and random scores (and the range a
# random ranking of so few persons reaches by accident), and the model trained on the simulated
# information robot when report 07 ran in this run.

# %%
bags = realplaces.ros4hri_table(run, seed=SEED)
bags

# %%
run.finish(realdata.headline(studies, counts, tr, realdata.missing_data_message(), bags))
