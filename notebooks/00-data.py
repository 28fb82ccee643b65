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

# %%
run = study.start("00-data", globals())

# %% [markdown]
# # The data: who walks past the machine, and who uses it
#
# The scenario (or the recording) the study runs on: counts and class balance, where people
# walk around the robot, how fast they walk and where they look, and a few sequences over time.
# The paper's coffee-break data hold 3422 sequences recorded over more than 12 hours; they were
# never published, so by default everything here is simulated (`intent.simulate`).

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
plots.data_summary(data)

# %% [markdown]
# The counts above are what the self-labelling kept (see `01-labeling`); the paper's sizes are
# 3422 (coffee), 200 (waiter, half interacting) and 72 (info robot, 36 interacting) sequences.

# %%
plots.compare_sizes(data)

# %%
plots.per_day_table(data)

# %% [markdown]
# ## Where people walk
# Interacting people end within 1 m of the machine (they are cut at the interaction); the others
# pass, linger or visit something else nearby, including inside the 1 m circle: distance alone
# cannot separate every case, which is what the paper's per-bin analysis is about.

# %%
plots.figure(plots.trajectory_map(data, seed=SEED), "Trajectories in the robot frame (metres; the robot at the origin, x forward, y left), by self-label, with the 1 m labelling radius and the 4 m social space.")

# %% [markdown]
# ## Walking speed and gaze
# The paper cites a mean human walking speed of 1.35 m/s; people who are about to interact slow
# down and look at the machine more, the cues the richer feature sets carry.

# %%
plots.figure(plots.distributions(data), "Speed of every sample from 0 m/s (left; the 0.3 m/s standing threshold and the paper's 1.35 m/s marked) and head yaw relative to the bearing of the robot (right), by label.")

# %%
plots.figure(plots.example_sequences(data, seed=SEED), "Four example sequences over time: distance to the robot (top) and torso / head yaw relative to the bearing of the robot, unwrapped (bottom).")

# %% [markdown]
# ## Simulated people beside real pedestrians
#
# Walking speed, path straightness and stop durations of the tracks above next to real
# pedestrians (UCY zara01/zara02 and ETH hotel, position only, 2.5 Hz; every track is resampled to
# the same 0.4 s grid first), with the simulator parameter that sets each quantity. Where the
# real data (`../shared/data`) are absent the table says so and the section is skipped.

# %%
walk_table, walk_params, walk_fig = plots.walking_comparison(data)
plots.figure(walk_fig, "Walking speed, path straightness and stop durations of the simulated people beside real pedestrians (UCY zara01/02, ETH hotel).")

# %%
walk_table

# %%
walk_params

# %% [markdown]
# ## The simulator's assumptions, each a range with a source
#
# Every verdict on simulated data is a statement about the world the simulator draws, and some of
# its parameters were set with a claim in view (the coffee non-users were moved beyond 1.1 m of
# the machine until the self-labels were 85 % precise; the robots' difficult passers were added
# until the closest approach alone no longer separated the classes). Each parameter a claim can
# depend on: the value used here, a plausible range, where the range comes from (a quotation of
# the paper with its number, a statistic of the real recordings computed now with the range
# it gives, or our judgement with its reason: the sensor evaluations could not be re-read here)
# and the claims its value was set with in view. The table describes the simulator whatever
# `DATA` is (`intent.simulate.assumptions`).

# %%
study.assumptions_table()

# %%
run.finish(study.headline_data(data))
