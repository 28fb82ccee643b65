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
MODEL = "lstm"  # the paper's choice for the sequence-level experiments
FEATURE_SET = "f5"
N_FOLDS = 5  # the paper's 5 folds (fewer in quick mode)
N_BOOT = 1000  # bootstrap replicates of the sequence-level intervals and tests (fewer in quick mode)
COMPARE_MODELS = ["lc", "rf", "mlp", "lstm", "engagement"]  # the grid of report 02, for the best configuration
COMPARE_FEATURE_SETS = ["f1", "f2", "f3", "f4", "f5", "f6"]

# %%
N_FOLDS, N_BOOT = study.protocol_sizes(QUICK, n_folds=N_FOLDS, n_boot_seq=N_BOOT)
run = study.start("04-sequence-level", globals(), reads=("02-feature-ablation",))

# %% [markdown]
# # Sequence level: an irreversible decision, as early as possible
#
# In deployment the robot decides once per person: it reacts the first time the probability
# exceeds a threshold. The paper (sec. 4.1.2, Fig. 4) scores this decision per sequence for the
# LSTM on f5: recall, precision and the advance time (from the decision to the interaction)
# against the threshold, and the sequence ROC. The out-of-fold predictions are those of the
# ablation (cached).

# %%
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_set = run.feature_set(data, FEATURE_SET)
grid = run.predictions(data, COMPARE_MODELS, run.feature_sets(data, COMPARE_FEATURE_SETS), n_folds=run.setting("n_folds", N_FOLDS))
best = study.best_of(grid)
pred, sm, seq, controls = study.sequence_study(
    data.labelled, run.model(MODEL), feature_set, n_folds=run.setting("n_folds", N_FOLDS),
    seed=SEED, n_boot=run.setting("n_boot_seq", N_BOOT), label=f"{MODEL}_{feature_set}",
    extra={f"best_{best[0]}_{best[1]}": grid[best], f"{MODEL}_f1": grid[(MODEL, "f1")]})

# %%
plots.figure(plots.sequence_level(sm, title=f"{MODEL.upper()} on {feature_set}, cross-validated", controls=controls,
    mark_threshold=paper.TRANSFER_THRESHOLD, mark_label=f"paper's robot threshold {paper.TRANSFER_THRESHOLD:g} (sec. 4.2.2)"),
    "Sequence level: ROC with the controls (left); recall, precision and the mean advance time against the threshold, the paper's robot threshold 0.86 marked (middle); distance at the decision (right).")

# %% [markdown]
# The paper gives Fig. 4 only as a graphic (no numbers for the coffee data beyond "well above
# 0.5"): the comparison with it is qualitative. Its only numbers at sequence level are those of
# the transfer to the information robot (report 06), where they are drawn on the plot.

# %% [markdown]
# The paper reports a sequence AUROC "well above 0.5" and an advance time that shrinks as the
# threshold rises (the decision comes later, when the person is closer). Two cautions the
# controls make visible. The sequence score is the maximum over a sequence, so its chance level
# is not 0.5 when interacting and passing sequences differ in length: random scores (dotted)
# reach it too. And with the distance heuristic the interaction is the *end* of a 5 s stay
# within 1 m, so the advance to the interaction includes that stay; the advance before the
# person first enters 1 m (dash-dot) is what a robot gains before the person is at the machine.
# The presence controls make that blind spot a number: the time spent within 1 m so far
# (`dwell_so_far`) and standing still there (`still_near`) learn nothing of intention, yet they see
# the stay. `elapsed` (the time since the sequence began, fixed sign; its sequence maximum is the
# duration) is the length cue. The learnt-sign time control is listed but refused at sequence
# level: its learnt slope is negative, so every sequence's maximum is its first sample's score.
# The model and the controls at their operating threshold (the highest with sequence recall
# >= 0.95, chosen on these predictions):

# %%
study.controls_sequence_table(seq)

# %% [markdown]
# The model's operating points:

# %%
plots.operating_points(sm, {"paper's robot threshold": paper.TRANSFER_THRESHOLD})

# %% [markdown]
# ## Do the probabilities mean what they say?
# A threshold such as the paper's 0.86 is only portable if a probability of 0.86 means that about
# 86 % of such samples belong to people who interact. The reliability diagram of the
# cross-validated probabilities, raw and after an isotonic calibration fitted on the *other*
# folds (what `python -m intent train` does on its validation sequences), with the Brier score
# (mean squared error of the probability; lower is better):

# %%
plots.figure(plots.reliability({f"{MODEL.upper()} {feature_set}, raw": pred, "isotonic, cross-fitted": plots.cross_fitted_calibration(pred)}),
    "Reliability of the cross-validated probabilities, raw and isotonic-calibrated on the other folds, with samples per bin (below).")

# %% [markdown]
# ## Anticipation: what the robot knows before the person arrives
# The paper's protocol above scores the whole sequence, and its coffee interaction is the end of
# the 5 s stay within 1 m: the last seconds of every positive are the person already at the
# machine. The anticipation view keeps only what comes before the person's **arrival** (the first
# sample within 1 m): a positive counts as detected only if the threshold is crossed before it; a
# negative is scored up to its own first entry within 1 m (the whole sequence if it never comes
# that close); sequences with no sample before arrival are left out and counted. On this view the
# presence controls (time within 1 m so far, standing still there) are zero by construction. The
# paper's model, the best configuration of report 02 (by mean per-bin AUROC), the same model on
# distance alone and the controls, on the paper's protocol and at 0 and 3 s before arrival
# (recall at each one's operating threshold above):

# %%
study.anticipation_table(seq)

# %% [markdown]
# The lead-time curve: the same readings when the decision must come at least h = 0, 1, 2, 3, 5 s
# before arrival, with the positives left at each h (a positive needs more than h s of track
# before it arrives; hollow points have fewer than 10 positives and decide nothing).

# %%
plots.figure(plots.lead_time(seq["lead_time"], title="Coffee: decisions before arrival within 1 m"),
    "Lead-time curve: sequence AUROC (left) and recall at the operating threshold (right) when the decision must come at least h s before the person first enters 1 m; hollow points: fewer than 10 positives.")

# %% [markdown]
# ## Anticipation as a robot meets people
# The views above cut every positive at arrival - h and keep passers-by whole, so their chance
# level is not 0.5, and a passer-by who walks close is cut before its false alarms count. Here
# every person is scored at every sample, causally, as the robot would. At a threshold, a
# person's alarm is their first sample above it; an interacting person is *detected at h* when
# the alarm comes at least h s before arrival (the first sample within 1 m); a passer-by with
# any sample above it is a *false alarm*. Sweeping the threshold gives the activity-monitoring
# operating characteristic (AMOC). Beside every model of the grid (out of fold, by person) stand
# six controls: random, the time since first seen (`elapsed`), the closest approach so far
# (`closest_fixed`), the constant-velocity predicted closest approach (`cv_min_distance`), the
# heading toward the robot (`heading`) and where the track first appears (`entry_position`,
# fitted on the training folds). The matched AUROC scores each person on a window of the same
# length (2 s): ending at arrival - h, or at a seeded time of a passer-by's track, so random
# scores rank at 0.5.

# %%
meet = study.meeting.measure(data.labelled, grid, place=str(DATA), source="simulated" if data.simulated else "real",
    n_boot=run.setting("n_boot"), seed=SEED, n_folds=run.setting("n_folds", N_FOLDS))
plots.figure(plots.amoc_curves(meet, models=[f"{MODEL}_{feature_set}", f"{MODEL}_f1", "_".join(best)], title=f"{DATA}: detected people against passers-by with a false alarm"),
    "AMOC at h = 0, 2, 3 s: the share of interacting people whose first alarm comes at least h s before arrival against the share of passers-by with any alarm, as the threshold sweeps; the 10 % false-alarm budget dotted; in the legend, the share detected there.")

# %% [markdown]
# The records at h = 0, 2 and 3 s (the headline keeps h = 0, 1, 2, 3, 5 s): matched AUROC with
# its person-bootstrap interval (random: the mean of 100 draws, its interval the spread of the
# draws), the share detected at 10 % false alarms, the median lead there, false alarms per hour
# of recording at that threshold and, for the trained models, the same at the threshold each
# fold would have stored from the other folds' passers-by. `enough` is False with fewer than 10
# interacting people in the windows: such a row decides nothing.

# %%
study.meeting.records_table(meet)

# %%
plots.figure(plots.matched_auroc_by_horizon(meet, models=[f"{MODEL}_{feature_set}", f"{MODEL}_f1", "_".join(best)], title=f"{DATA}: matched AUROC against the horizon"),
    "Matched AUROC (each person's maximum over a 2 s window ending h s before arrival, or at a random time of a passer-by's track) against h; chance 0.5 dotted; hollow markers: fewer than 10 interacting people.")

# %%
plots.figure(plots.lead_distribution(meet, models=[f"{MODEL}_{feature_set}", f"{MODEL}_f1", "_".join(best)]),
    "Leads (arrival minus first alarm, s) of the interacting people detected at least 2 s ahead at each predictor's 10 % false-alarm threshold; bar: median.")

# %% [markdown]
# ## Beyond the paper: labels that teach anticipation
# The paper's positive window is the 10 s before the interaction, which here is the end of the
# 5 s stay within 1 m: half of it is the person already at the machine, so the model is taught
# to recognise arrival as much as to foresee it. The alternative anchoring ends the same 10 s
# window at **arrival** (the first sample within 1 m); the interaction is still the self-labeller's
# 1 m / 5 s event, so the labels stay free, and the samples after arrival train nothing. The same
# model, the same model on distance alone and the controls, trained under each anchoring on the
# same folds, are all scored against the paper's labels: on the paper's protocol, in arrival terms
# at the operating threshold chosen as above (the share of all interactions decided before the
# person came within 1 m, the distance and the time to arrival at the decision) and on the
# anticipation view. The controls that learn nothing (random, `elapsed`, the presence cues) score
# the same under both and appear once:

# %%
anchoring = study.anchoring_comparison(data.labelled, study.anchoring_configs(run.model(MODEL), feature_set, name=MODEL),
    n_folds=run.setting("n_folds", N_FOLDS), seed=SEED)
study.anchoring_table(anchoring)

# %% [markdown]
# The lead-time curves of both anchorings (the paper's window: "interaction"; the window ending at
# arrival: "arrival"):

# %%
plots.figure(plots.lead_time(anchoring["lead_time"], title="Coffee: the positive window at the interaction or at arrival"),
    "Lead-time curve of each configuration trained with the paper's window (interaction) and with the window ending at arrival: sequence AUROC (left) and recall at the operating threshold (right) when the decision must come at least h s before arrival within 1 m.")

# %%
run.finish(study.headline_sequence_level(sm, study=seq, anchoring=anchoring, meeting=meet))
