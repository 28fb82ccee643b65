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
WAITER = "waiter"  # scenario name or recording of the waiter robot
INFO = "info"  # scenario name or recording of the information robot
MODEL = "lstm"
FEATURE_SET = "f5"
WAITER_DAYS = 3  # the paper's 3 days
N_BOOT = 1000  # bootstrap replicates of the sequence-level intervals (fewer in quick mode)

# %%
WAITER_DAYS, N_BOOT = study.protocol_sizes(QUICK, waiter_days=WAITER_DAYS, n_boot_seq=N_BOOT)
run = study.start("06-robot-scenarios", globals())

# %% [markdown]
# # The robots: a waiter that learns in 3 days, and a transfer
#
# Two robot scenarios of the paper (sec. 4.2). The waiter robot offers chocolate; its 200
# sequences (fewer in quick mode) are split into 3 days, and each day a model is trained by
# cross-validation over the days available (paper: AUROC 0.500, 0.871, 0.927, 0.944 on days
# 0-3). The model trained on all
# waiter data then runs, untouched, on the information robot's 72 sequences with other people in
# another place (paper: sequence AUROC about 0.99; at threshold 0.86 recall 1, precision about
# 0.90 and a mean advance of more than 3 s). This notebook uses its own `WAITER` and `INFO`
# parameters, not `DATA`.

# %%
waiter = run.load(WAITER)
info = run.load(INFO)
feature_set = run.feature_set(waiter, FEATURE_SET)
rs = study.robot_study(waiter, info, run.model(MODEL), feature_set,
                       n_days=run.setting("waiter_days", WAITER_DAYS), seed=SEED,
                       n_boot=run.setting("n_boot_seq", N_BOOT),
                       threshold=paper.TRANSFER_THRESHOLD)
days, tr = rs["days"], rs["transfer"]

# %%
plots.figure(plots.waiter_curve(days), "Waiter robot: AUROC of the model of each day (this run) and the paper's four values (crosses).")

# %%
plots.waiter_table(days)

# %% [markdown]
# ## Transfer: waiter model on the information robot
# Trained on every waiter sequence, tested on every info-robot sequence (no retraining).

# %%
plots.figure(plots.sequence_level(tr.sequence, title="Waiter model on the information robot",
                                  mark_threshold=paper.TRANSFER_THRESHOLD,
                                  mark_label=f"paper's threshold {paper.TRANSFER_THRESHOLD:g}",
                                  paper_auroc=paper.TRANSFER_SEQUENCE_AUROC,
                                  paper_point=plots.paper_transfer_point()),
             "Transfer to the information robot: sequence ROC with the paper's operating point "
             "(star), recall, precision and advance time against the threshold with the paper's "
             "values at 0.86 (stars, triangle: more than 3 s), distance at the decision.")

# %%
plots.operating_points(tr.sequence, {"paper's threshold": paper.TRANSFER_THRESHOLD})

# %% [markdown]
# ## Is distance enough? The model beside the LSTM on distance alone and the controls
# The paper recorded "difficult sequences in which people approach the robot just to pass by it",
# where "the use of only distance-based features would not be sufficient". Sequence AUROC on the
# waiter's last day (cross-validated over the days) and on the transfer, for the model, the same
# LSTM on f1, and the controls; advance at each operating threshold (the highest with recall
# >= 0.95). The presence cues (time within 1 m so far, time standing still within 1 m so far) are
# distance-only scores too, and `elapsed` (the time since the track began, fixed sign) is the
# length cue; the learnt-sign time control cannot rank sequences (its maximum is every
# sequence's first sample's score) and is shown but refused by the claims.

# %%
study.robot_controls_table(rs)

# %% [markdown]
# ## Anticipation: decisions before the person arrives
# Robot sequences start at the 4 m social radius, so a decision well before arrival has only the
# approach to go on. As in report 04, only the samples before the person's first entry within 1 m
# count (for an info-robot toucher the touch if it comes first); a negative is scored up to its
# own first entry, the whole track if it never comes that close; sequences with no sample before
# arrival are left out and counted, and the presence controls are zero there by construction.
# Waiter (last day, cross-validated over the days) and transfer, on the paper's protocol and at
# 0 and 3 s before arrival:

# %%
study.anticipation_table(rs, scenario="waiter")

# %%
study.anticipation_table(rs, scenario="transfer")

# %% [markdown]
# The lead-time curves (hollow points: fewer than 10 positives, no verdict; few robot tracks
# start more than 5 s before arrival):

# %%
plots.figure(plots.lead_time(rs["lead_time"], scenario="waiter", title="Waiter robot: decisions before arrival within 1 m"),
    "Waiter robot, last day: sequence AUROC (left) and recall at the operating threshold (right) when the decision must come at least h s before arrival within 1 m.")

# %%
plots.figure(plots.lead_time(rs["lead_time"], scenario="transfer", title="Transfer to the info robot: decisions before arrival within 1 m"),
    "Transfer to the information robot: sequence AUROC (left) and recall at the operating threshold (right) when the decision must come at least h s before arrival within 1 m.")

# %% [markdown]
# ## Anticipation as a robot meets people
# As in report 04: every person scored at every sample, causally; an interacting person detected
# at h when their first alarm comes at least h s before arrival, a passer-by a false alarm when
# any sample of their track is above the threshold; the matched AUROC on 2 s windows (chance
# 0.5), beside the six controls (random, elapsed, closest approach so far, constant-velocity
# closest approach, heading toward the robot, entry position). On the waiter the model is read
# on its last day's leave-one-day-out predictions (in place; the stored threshold is that of the
# other days' passers-by); on the info robot it is the waiter model, untouched (transfer).
# The paper's static models on the same features (LC, RF, MLP) are read the same way.

# %%
static = study.static_predictions(waiter, info, {m: run.model(m) for m in study.robots.STATIC_MODELS}, feature_set,
                                  n_days=run.setting("waiter_days", WAITER_DAYS), seed=SEED)
meet_waiter = study.meeting.measure(waiter.labelled, {**rs["predictions"]["waiter"], **static["waiter"]}, place="waiter",
    source="simulated", n_boot=run.setting("n_boot"), seed=SEED, n_folds=run.setting("n_folds"))
meet_info = study.meeting.measure(info.labelled, {**rs["predictions"]["transfer"], **static["transfer"]}, place="info", source="simulated",
    setting="transfer", n_boot=run.setting("n_boot"), seed=SEED, n_folds=run.setting("n_folds"))
plots.figure(plots.amoc_curves(meet_waiter, title="Waiter robot: detected people against passers-by with a false alarm"),
    "Waiter robot, last day: AMOC at h = 0, 2, 3 s for the model, the LSTM on distance alone and the six controls; the 10 % false-alarm budget dotted.")

# %%
plots.figure(plots.amoc_curves(meet_info, title="Info robot (transfer): detected people against passers-by with a false alarm"),
    "Information robot, the waiter model untouched: AMOC at h = 0, 2, 3 s with the six controls; the 10 % false-alarm budget dotted.")

# %% [markdown]
# The records at h = 0, 2 and 3 s, waiter then info robot (`enough` False: fewer than 10
# interacting people in the windows, no verdict):

# %%
study.meeting.records_table(meet_waiter)

# %%
study.meeting.records_table(meet_info)

# %% [markdown]
# ## Does 0.86 mean the same on another robot?
# Reliability of the waiter model's probabilities on the information robot (raw: nothing of the
# info robot is used to calibrate), with the Brier score. Compare with the coffee model's diagram
# in report 04: where the curves differ, one threshold cannot mean the same in both scenarios,
# which is why `python -m intent train` chooses and stores a threshold per model.

# %%
plots.figure(plots.reliability({"waiter model on the info robot, raw": tr.predictions}),
    "Reliability of the waiter model's raw probabilities on the information robot, with samples per bin (below).")

# %% [markdown]
# The claims table on the index page compares the transfer AUROC, the precision where recall
# reaches 1 and the advance time there with the paper's, each beside these controls.

# %% [markdown]
# ## Beyond the paper: the positive window ending at arrival
# As in report 04, the waiter model trained with the paper's window (the 10 s before the event)
# and with the window ending at the person's first entry within 1 m before the event (the event
# still the robot's own signal), applied untouched to the information robot, both scored against
# the info robot's labels, on the paper's protocol and before arrival (the controls that learn
# nothing appear once):

# %%
anchoring = study.anchoring_comparison(waiter.labelled, study.anchoring_configs(run.model(MODEL), feature_set, name=MODEL),
    n_folds=0, seed=SEED, test=info.labelled)
study.anchoring_table(anchoring)

# %%
plots.figure(plots.lead_time(anchoring["lead_time"], title="Transfer to the info robot: the window at the event or at arrival"),
    "Transfer to the information robot, each configuration trained on the waiter with the paper's window (interaction) and with the window ending at arrival: sequence AUROC (left) and recall at the operating threshold (right) when the decision must come at least h s before arrival.")

# %%
run.finish(study.headline_robot(days, tr, study=rs, anchoring=anchoring, meetings=[meet_waiter, meet_info]))
