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
from intent.study import plots

# %% tags=["parameters"]
DATA = "coffee"  # the main run's data (the worlds are simulated whatever it is)
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_WORLDS = 24  # worlds drawn over the assumption ranges (2 in quick mode)
COFFEE_SEQUENCES = 250  # coffee sequences per world (40 in quick mode)
N_FOLDS = 2  # folds per world (the main run: 5)
N_BOOT = 20  # bootstrap replicates of a world's ablation intervals (10 in quick mode)
N_BOOT_SEQ = 50  # replicates of a world's sequence-level intervals and tests (20 in quick mode)
REFERENCE_SEEDS = 5  # training seeds of world 0, the defaults at these sizes (about 100 CPU-s each; 2 in quick mode)
N_NOISE_DRAWS = 1000  # noise draws of the check of "decided by" (50 in quick mode)

# %%
protocol = study.family_protocol(QUICK, n_worlds=N_WORLDS, coffee_sequences=COFFEE_SEQUENCES,
                                 n_folds=N_FOLDS, n_boot=N_BOOT, n_boot_seq=N_BOOT_SEQ,
                                 reference_seeds=REFERENCE_SEEDS)
# the worlds first; then the main run's headlines, every report before it (waits there for them)
run = study.start("10-worlds", globals(),
                  reads_headlines=("00-data", "01-labeling", "02-feature-ablation", "03-per-bin-auroc", "04-sequence-level",
                         "05-ssl-days", "06-robot-scenarios", "07-deployment", "08-real-recordings"))

# %% [markdown]
# # Every claim over a family of simulated worlds
#
# Every verdict on simulated data is a statement about one world that we designed, and some of
# the simulator's parameters were set with a verdict in view (report 00 lists them: the coffee
# non-users kept beyond about 1.1 m, the robots' difficult passers). Here the same claims are
# judged again in a family of worlds drawn over the plausible range of every such assumption
# (a Latin hypercube over the 21 assumptions of report 00), each world with its own simulation
# and training seeds, on both views: the paper's protocol and the samples before arrival within
# 1 m. The readings before arrival use the measurement of reports 04 and 06: every person scored
# at every sample as the robot meets them, the LSTM on f5 and on f1 beside the six anticipation
# controls on the coffee room, the waiter and the info robot (matched AUROC, chance 0.5; the
# share detected at 10 % false alarms), so claims 19a-c are read in the worlds too. A claim
# that holds in the default world but fails in most others is a property of our tuning, not of
# the paper's method; a claim decided by one assumption says which fact about the real scene
# would settle it.
#
# Each world runs a reduced protocol (its sizes are in the table below): fewer coffee
# sequences and folds than the main run, so its models are weaker and its intervals wider.
# World 0 joins them: the default world at the same reduced sizes, simulated with the main
# run's seed and trained with `REFERENCE_SEEDS` training seeds (the first the main run's): the
# reference that separates what the reduced protocol changes from what the world changes,
# with the spread of each claim's statistic over the seeds. Beside the counts stands the main
# run's verdict (the default world at the full protocol). The SSL days (claims 8 and 8b) are not
# run in the worlds. The training-seed spread of the main configurations, which tells a
# difference between configurations from noise in the default world, is in report 03.

# %%
study.family_protocol_table(protocol)

# %%
family = study.family_study(protocol, seed=SEED, quick=QUICK)
summary = study.claims_over_worlds(family, seed=SEED)
main = study.main_run_claims(run)

# %% [markdown]
# ## The worlds
# One row per world: the values drawn for each assumption (blank: world 0, the defaults), the
# seeds, a few of its numbers, how many claims hold and fail on each view, and its run time.

# %%
study.world_table(family)

# %% [markdown]
# What the family costs: its CPU seconds from an empty cache (each run's own, with the fits it
# read back from the cache counted at the CPU seconds they took when they ran) against its
# budget. A claim the reduced protocol cannot judge would need a larger protocol for that
# claim, which adds to this cost.

# %%
study.family_cost_table(family)

# %% [markdown]
# ## Per claim: the main run, world 0, and how often it holds over the worlds
# "holds / NI / fails / NA of N": the number of worlds in which the claim holds, is not
# informative (a control passes too), fails, or cannot be judged; beside it the share of worlds
# in which it holds with its 95% Clopper-Pearson interval. "World 0": in how many of its
# training seeds the claim holds, and the range of its statistic over them; "family protocol":
# whether world 0 gives the main run's verdict in most of its seeds (where it does not, the
# reduced protocol cannot judge the claim: "not judged in the family"). "Decided by": among
# the assumptions the claim's scenarios read, the one whose value best predicts the claim's
# statistic across the worlds (Spearman's rank correlation; p under permutations of the worlds,
# corrected for the assumptions swept), named only when its Benjamini-Hochberg q over every
# claim and view tested is below 0.05, with the value at which its verdict flips (where a
# logistic fit of "holds" against that assumption crosses 0.5, with a bootstrap interval over
# the worlds); a claim whose verdict never turns is not tested. "Beside world 0's seed
# spread": for a claim whose rule is one threshold on its statistic, the worlds counted again,
# a world holding or failing only where its statistic clears the threshold by more than half
# world 0's range over its training seeds, "within seed noise" otherwise. Every world's
# statistic and verdict per claim and view (with, for those claims, the statistic's distance
# from the threshold) are in the headline (`per_world`).

# %%
study.over_worlds_table(summary, main)

# %%
for group, caption in study.FAMILY_FIGURES:
    plots.figure(plots.world_figures.claims_over_worlds(summary, group, main), caption)

# %% [markdown]
# ## What decides a claim
# For each claim (and view) whose statistic one assumption decides, the statistic in each
# world against that assumption's value, coloured by the world's verdict.

# %%
plots.figure(plots.world_figures.decided_by(study.readings_table(family), family["design"], summary),
             "The claims' statistics across the worlds against the assumption that decides them (rank correlation and permutation p-value in each title), coloured by the world's verdict.")

# %% [markdown]
# ## Would "decided by" name an assumption by accident?
# The same claim x view tests on this design, each on the same candidates and worlds, with every
# statistic replaced by independent noise (`N_NOISE_DRAWS` draws): the share of draws in which
# the Benjamini-Hochberg step names at least one assumption (with every null true it should be
# at most about 0.05), and the share of single tests with p < 0.05 before the correction (about
# 0.05 for a valid permutation test). A share well above these would make the names above
# unreliable.

# %%
false_hits = study.decided_by_false_hits(family, summary, n_draws=N_NOISE_DRAWS, quick=QUICK,
                                         seed=SEED)
study.false_hits_table(false_hits)

# %%
run.finish(study.headline_worlds(family, summary, main, false_hits))
