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
from intent.study import placedays, realdata, realmeeting

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_SEQUENCES = None  # None: the scenario's full size (smaller in quick mode), or all of a recording
PLACES = None  # None means every shipped place with at least 30 positive sequences

# %%
run = study.start("09-anticipation", globals())

# %% [markdown]
# # Seconds before: predictors that anticipate, on real people, against training-free forecasts
#
# The product's promise is to know that a person will interact *before* they arrive. This
# report measures it as a robot meets people, on the real places of report
# `08-real-recordings` (the public UCY and Edinburgh recordings in `../shared/data`, positions
# only): the paper's models, predictors trained to anticipate, and six training-free or
# place-prior controls, each scored on every person at every sample. It asks where a learned
# predictor beats the best forecast that learns nothing, trained at the place, at other
# places, in simulation, and day by day as a robot arriving at a new place would collect its
# own data; and, where it does not, by how much and what data would close it. Like report 08,
# it runs on the shipped recordings whatever `DATA` is, and is skipped with a note where they
# are absent.

# %%
counts = realdata.counts_table()
names = realdata.studied_names(run, PLACES, counts=counts)

# %% [markdown]
# ## The places, within the visible radius
# The paper's 4 m social radius starts a person's sequence where the robot's social space
# begins, which caps the lead: few people are seen 5 s before they arrive. A robot sees
# further. Here each place's recording is segmented within its visible radius (8 m unless its
# sidecar says otherwise; where part of that circle lies outside the recorded area, the table
# says how much), the labels follow the same rule on the same tracks, and the paper's models
# are trained on that segmentation (out of fold, by person) and on the other places
# (transfer). Every person is scored at every sample, causally: an interacting person is
# detected at h when the first alarm comes at least h s before arrival within 1 m; a
# passer-by with any sample above the threshold is a false alarm. Beside the models, the six
# controls: random, elapsed, the closest approach so far, the constant-velocity closest
# approach, the heading toward the robot and the entry position (a place prior fitted on the
# training folds). The interacting people each horizon leaves, at 4 m and within the visible
# radius:

# %%
measured = realmeeting.place_measurements(run, names, seed=SEED)
pairs = realdata.transfer_pairs(measured)
transferred = realmeeting.transfer_measurements(run, measured, pairs, seed=SEED)
from_sim = realmeeting.sim_to_real_measurements(run, measured, seed=SEED)
realmeeting.reach_table(measured)

# %% [markdown]
# Beside the paper's models, predictors trained to anticipate: gradient-boosted trees
# (`hgb`) and the LSTM on the look-ahead cues (`fa`: speed toward and around the robot, heading
# toward it, the constant-velocity closest approach and the time to it, the time to 1 m), with
# the position (`f3a`), trained on a target that asks about the future: an interacting
# person's samples up to 2 s before arrival are positive, the later ones train nothing
# (`intent.label.horizon_target`). They are trained in place (out of fold by person), on the
# other real places pooled, and on the three simulated scenarios (`from simulation`, the cues
# only); their settings are fixed in the package, never read off a test place.

# %%
realmeeting.figures(measured, transferred, from_sim)

# %% [markdown]
# The records at h = 0, 2 and 3 s (matched AUROC on 2 s windows: chance 0.5; the share
# detected at 10 % false alarms, the median lead and the false alarms per hour of recording
# there; for the in-place models the same at the threshold each fold stored from the other
# folds). `enough` False: fewer than 10 interacting people in the windows, no verdict.

# %%
realmeeting.records_tables(measured, transferred, from_sim)

# %% [markdown]
# Which cues carry the trees' decision: the drop in the held-out samples' AUROC (2 s-ahead
# target, folds by person) when one cue is shuffled (permutation importance), per place,
# beside the largest drop of the same trees under nulls that keep every person's samples and
# permute only who interacts (`above null`: the cue carries more than the null does).

# %%
realmeeting.cue_importance(measured, n_folds=run.setting("n_folds"), seed=SEED)

# %% [markdown]
# Does a predictor trained on the other places beat the best training-free control of each
# place, over the real places pooled? The paired person-bootstrap difference of matched AUROC
# at 2 s (the anticipator minus, on each place, the control with the highest matched AUROC
# there; places weigh the same), with its 90 % interval: the rule holds where the interval
# lies above 0. The same rule on its controls: random scores in place of the anticipator, and
# each control in place of it against the best of the others.

# %%
pooled = realmeeting.pooled_difference(measured, transferred, n_boot=run.setting("n_boot_seq"), seed=SEED)
realmeeting.pooled_table(pooled)

# %% [markdown]
# ## A robot arriving at a new place, day by day
# Each place's recording is cut into five slices in time order. The people first seen in the
# last two are the test days' people: every predictor below is scored on them. Over the first
# three slices the robot collects its own self-labelled days and retrains the trees on the 2
# s-ahead target after each, on what was recorded by then: on its days alone (`... days
# here`) and on the other real places pooled with them (`from elsewhere + ...`; after 0
# days, the transferred model). Each is compared with the best training-free control on the
# test days' people (the place prior would be fitted on them; paired person bootstrap, 90 %
# interval; picking the best control there favours the control). With 40 % of a place's
# people to score, few places hold enough interacting people for a verdict (`enough`).

# %%
days = placedays.days_at_place(run, measured, pairs, seed=SEED)
days_tab = placedays.days_table(days, n_boot=run.setting("n_boot_seq"), seed=SEED)
days_tab

# %% [markdown]
# ## Where a learned predictor does not beat a training-free one
# Per place, computed from the pooled rule and the days above for predictors named in advance
# (the trees on the cues from the other places, on the cues and the position in place, and on
# the cues from the other places with every collected day; the tables hold the others): by
# how much the transferred one misses the place's best control, with its interval; what the
# place's own data give in place; and what data would close the gap (at a positive
# difference, the interacting people at which its interval's lower end, narrowing as one over
# the square root of their number, would reach 0).

# %%
closing = placedays.closing_lines(pooled, days_tab, measured, n_folds=run.setting("n_folds"))
for line in closing:
    run.say(line)

# %%
run.finish(placedays.headline(measured, transferred, from_sim, pooled, days_tab, closing,
                              realdata.missing_data_message()))
