"""Write the study's notebooks 00-06 and 08 (outputs-free, ``parameters`` cell tagged) with nbformat.

    .venv/bin/python notebooks/generate.py        # rewrites notebooks/00-*.ipynb ... 06-*.ipynb, 08-*.ipynb

The notebooks are thin on purpose: cell 1 imports, cell 2 holds the parameters (plain
UPPER_CASE defaults that papermill overrides), cell 3 derives what depends on them, then each
section is one call into ``intent`` that returns a figure or a table, and the last cell writes
the headline numbers (``run.finish``).  Loops, metrics and table building live in the package
(``intent.evaluate``, ``intent.plots``, ``intent.report``).  Edit this file, not the notebooks,
then re-run it; ``07-deployment`` belongs to the online predictor and is not generated here.
"""
from __future__ import annotations

from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
IMPORTS = """\
import intent
from intent import paper, plots, report, study"""
IMPORTS_EVAL = """\
import intent
from intent import evaluate, paper, plots, report, study"""
COMMON_PARAMS = '''\
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording
SEED = 0
QUICK = False  # small data and few runs: make reproduce QUICK 1, and the tests
N_SEQUENCES = None  # None means the full size of the scenario, a smaller one in quick mode'''


def _md(text: str):
    return nbformat.v4.new_markdown_cell(text.strip())


def _code(text: str, **meta):
    return nbformat.v4.new_code_cell(text.strip(), metadata=meta)


def notebook(name: str, title: str, intro: str, params: str, cells: list, imports=IMPORTS):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (intent .venv)",
                                 "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    nb.cells = [
        _code(imports),
        _code(COMMON_PARAMS + ("\n" + params.strip() if params.strip() else ""),
              tags=["parameters"]),
        _code(f'run = report.start("{name}", globals())'),
        _md(f"# {title}\n\n{intro.strip()}"),
        *cells,
    ]
    return nb


NOTEBOOKS = {}

# ---------------------------------------------------------------------------------- 00-data
NOTEBOOKS["00-data"] = notebook(
    "00-data", "The data: who walks past the machine, and who uses it",
    """
The scenario (or the recording) the study runs on: counts and class balance, where people
walk around the robot, how fast they walk and where they look, and a few sequences over time.
The paper's coffee-break data hold 3422 sequences recorded over more than 12 hours; they were
never published, so by default everything here is simulated (`intent.simulate`).
""",
    "",
    [
        _code("data = run.load(DATA, n_sequences=N_SEQUENCES)\nplots.data_summary(data)"),
        _md("""
The counts above are what the self-labelling kept (see `01-labeling`); the paper's sizes are
3422 (coffee), 200 (waiter, half interacting) and 72 (info robot, 36 interacting) sequences.
"""),
        _code("plots.compare_sizes(data)"),
        _code("plots.per_day_table(data)"),
        _md("""
## Where people walk
Interacting people end within 1 m of the machine (they are cut at the interaction); the others
pass, linger or visit something else nearby, including inside the 1 m circle: distance alone
cannot separate every case, which is what the paper's per-bin analysis is about.
"""),
        _code('plots.figure(plots.trajectory_map(data, seed=SEED), "Trajectories in the robot frame '
              '(metres; the robot at the origin, x forward, y left), by self-label, with the 1 m '
              'labelling radius and the 4 m social space.")'),
        _md("""
## Walking speed and gaze
The paper cites a mean human walking speed of 1.35 m/s; people who are about to interact slow
down and look at the machine more, the cues the richer feature sets carry.
"""),
        _code('plots.figure(plots.distributions(data), "Speed of every sample from 0 m/s (left; '
              'the 0.3 m/s standing threshold and the paper\'s 1.35 m/s marked) and head yaw '
              'relative to the bearing of the robot (right), by label.")'),
        _code('plots.figure(plots.example_sequences(data, seed=SEED), "Four example sequences over '
              'time: distance to the robot (top) and torso / head yaw relative to the bearing of '
              'the robot, unwrapped (bottom).")'),
        _md("""
## Simulated people beside real pedestrians

Walking speed, path straightness and stop durations of the tracks above next to real
pedestrians (UCY zara01/zara02 and ETH hotel, position only, 2.5 Hz; every track is resampled to
the same 0.4 s grid first), with the simulator parameter that sets each quantity. Where the
real data (`../shared/data`) are absent the table says so and the section is skipped.
"""),
        _code("walk_table, walk_params, walk_fig = plots.walking_comparison(data)\n"
              'plots.figure(walk_fig, "Walking speed, path straightness and stop durations of the '
              'simulated people beside real pedestrians (UCY zara01/02, ETH hotel).")'),
        _code("walk_table"),
        _code("walk_params"),
        _code("run.finish(report.headline_data(data))"),
    ])


# ------------------------------------------------------------------------------ 01-labeling
NOTEBOOKS["01-labeling"] = notebook(
    "01-labeling", "Self-labelling: the robot labels its encounters in hindsight",
    """
The paper labels the coffee data with a distance heuristic: an interaction is detected when a
person stays within 1 m of the machine for 5 s without interruption; it takes place at the end
of that stay, and the samples of the preceding 10 s are positive. The robot scenarios use their
own signal instead (the chocolate taken, the head touched). Here: the heuristic at work, what
it kept and dropped, and, on simulated data, how well it agrees with what the simulated people
actually intended (a check the paper could only make by eye: "we empirically verified that
such criterion is very effective").
""",
    "SENSITIVITY_SEQUENCES = None  # coffee sequences per setting of the label-noise table; None means 1200, fewer in quick mode",
    [
        _code("data = run.load(DATA, n_sequences=N_SEQUENCES)\nsegments = data.segments()"),
        _code("plots.figure(plots.labeling_timeline(segments, data.labelled, "
              "radius_m=paper.LABEL_RADIUS_M, dwell_s=paper.LABEL_DWELL_S, "
              "window_s=paper.LABEL_WINDOW_S, seed=SEED, intents=plots.true_intents(data)),\n"
              '    "Distance to the machine over time for three self-labelled interacting '
              'sequences, each titled with its person\'s true intent (simulator): the 1 m radius, '
              'the 5 s stay that fires the label and the 10 s window of positive samples.")'),
        _md("""
## What the labelling kept
Positive sequences are cut at the interaction; the samples of their last 10 s are positive.
Their earlier samples are kept as *history*: the sequence models see every sequence from its
real start, but these samples are left out of the training loss and of every sample-level
metric (`early_positive="history"`; the paper's readings, dropping them or labelling them 0,
are options of the labellers).
"""),
        _code("plots.label_report(data)"),
        _md("""
## Why history, not cutting: the length cue
Cutting positive sequences to their last 10 s while negative ones keep their whole length
hands the classifier a cue that says nothing about intention: time since the sequence began.
Below, that time used alone as the score (a logistic regression on it, 5-fold), with positive
sequences cut as in the paper ("drop") and fed from their real start ("history", this
study's default). The same time is a control of every per-bin and sequence claim.
"""),
        _code("cue = study.length_cue(data, n_folds=run.setting(\"n_folds\"), seed=SEED)\ncue"),
        _md("""
## Agreement with the simulator's ground truth
Each simulated person has an intent (interact, pass, linger, visit the tap or fridge, ...).
The heuristic is not told it; the table shows which intents it labels as interacting. People
chatting within 1 m for more than 5 s are the heuristic's false positives the paper's setting
implies; a recording has no ground truth, and says so.
"""),
        _code("plots.label_agreement(data)"),
        _code("plots.label_agreement_summary(data)"),
        _md("""
## Is the heuristic "very effective"? Its precision and recall, beside two control labellers
The paper "empirically verified that such criterion is very effective". Measured against the
simulator's truth, beside labellers that must do worse if the 5 s stay matters: any approach
within 1 m, and random labels at the same positive rate.
"""),
        _code("quality = study.label_quality(data, seed=SEED)\nstudy.label_quality_table(quality)"),
        _md("""
## How label noise moves the results
The same measurements on coffee data simulated at the default settings and with the world
before this study tightened it: people mingling near the machine (inside 1 m) and ID switches
at close range turned back up. A reader sees how much the self-labels' precision moves the
AUROCs of the LSTM on f5 and of the best static model.
"""),
        _code("sensitivity = study.label_noise_sensitivity(data, seed=SEED, n_sequences=run.setting("
              "\"sensitivity_sequences\", SENSITIVITY_SEQUENCES),\n    n_folds=run.setting(\"n_folds\"), "
              "lstm=run.model(\"lstm\"))\nsensitivity"),
        _code("run.finish(report.headline_labeling(data, quality, cue, sensitivity))"),
    ])

# ---------------------------------------------------------------------- 02-feature-ablation
ABLATION_PARAMS = '''\
MODELS = ["lc", "rf", "mlp", "lstm", "engagement"]
FEATURE_SETS = ["f1", "f2", "f3", "f4", "f5", "f6"]
N_FOLDS = None  # None means the paper's 5 folds, fewer in quick mode
N_BOOT = None  # bootstrap replicates over sequences for the 95 percent intervals, none in quick mode'''
ABLATION_DERIVED_PREDS = """\
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_sets = run.feature_sets(data, FEATURE_SETS)
n_folds = run.setting("n_folds", N_FOLDS)
table, preds = run.ablation(data, MODELS, feature_sets, n_folds=n_folds,
                            n_boot=run.setting("n_boot", N_BOOT), return_predictions=True)"""

NOTEBOOKS["02-feature-ablation"] = notebook(
    "02-feature-ablation", "Which cues matter: models x feature sets, all samples pooled",
    """
The paper's Table 2: 5-fold cross-validation, every sample of every sequence scored out of
fold, and the AUROC over all samples pooled, for four classifiers (LC, RF, MLP, LSTM) and six
feature sets (f1 distance, f2 torso yaw, f3 position, f4 + torso yaw, f5 + head yaw, f6 +
velocity). The paper forms its folds from groups of sequences; one person may then have
sequences in both the training and the test folds. Where the data know who is who (the
simulator does), the folds here group by person instead, so that no person is in both, and the
95% bootstrap intervals resample persons; the paper's sequence folds are compared below.
Beyond the paper: the training-free engagement heuristic (Webb-Lemaignan visual social
engagement, on f5's pose) as a baseline, and three controls (random scores; time since the
sequence began, alone; the closest approach so far, alone) scored by the same protocol.
""",
    ABLATION_PARAMS,
    [
        _code(ABLATION_DERIVED_PREDS),
        _code("plots.auroc_table(table, \"pooled_auroc\")"),
        _md("""
Pooled over all distances, every feature set that carries the distance scores high, because
distance alone says a lot about who ends up at the machine; the paper finds 0.84-0.94 with
them and 0.56-0.67 with the torso yaw alone (f2).
"""),
        _code('plots.figure(plots.pooled_bars(table), "Pooled sample-level AUROC per model and '
              'feature set with 95% intervals; black diamonds: the paper\'s Table 2.")'),
        _md("""
## Controls
The same protocol on scores that know nothing of intention. A claim about these numbers counts
only where the controls fall short of it (the claims table on the index page checks each).
"""),
        _code("plots.controls_table(table)"),
        _md("""
## Folds by person against the paper's folds by sequence
How much the grouping changes the numbers (the same seed and fold count; a change means the
models had learnt something about the persons themselves).
"""),
        _code("study.grouping_comparison(data.labelled, [(run.model(\"lstm\"), \"f5\", \"LSTM f5\"), "
              "(\"rf\", \"f5\", \"RF f5\"), (\"lc\", \"f1\", \"LC f1\")], n_folds=n_folds, seed=SEED)"),
        _md("""
## Average precision (beyond the paper)
Its chance level is not 0.5 but the share of positive samples (last row).
"""),
        _code("plots.auroc_table(table, \"average_precision\")"),
        _md("""
## Training: until the validation loss stops improving (beyond the paper)

The LSTM and the MLP train until the loss on a held-out 15% (LSTM: of the training
sequences) or 10% (MLP: of the training samples) stops improving, and keep the best epoch's
weights; the epoch bound is a safety net that a converged fit does not reach. Below: the
validation loss per epoch of each fold's fit (f5), then the stopping epochs of every fit.
"""),
        _code('plots.figure(plots.training_curves(preds), "Validation (solid) and training '
              '(dashed) loss per epoch of every fold\'s fit on f5; dot: the epoch kept.")'),
        _code("plots.stopping_table(preds)"),
        _code("run.finish(report.headline_ablation(table))"),
    ], imports=IMPORTS_EVAL)

# ------------------------------------------------------------------------- 03-per-bin-auroc
NOTEBOOKS["03-per-bin-auroc"] = notebook(
    "03-per-bin-auroc", "Intention independent of distance: AUROC within distance bins",
    """
The pooled AUROC rewards knowing the distance. The paper's Fig. 3 therefore scores each model
within seven distance bins (d < 0.75, 0.75-1, 1-1.25, 1.25-2, 2-2.5, 2.5-3, >= 3 m), where
distance alone is no longer informative, and averages the bins. The same cross-validated
predictions as in `02-feature-ablation` (read from the cache), plus the engagement heuristic.
""",
    ABLATION_PARAMS,
    [
        _code(ABLATION_DERIVED_PREDS),
        _code('plots.figure(plots.per_bin_grid(table), "AUROC within each distance bin (columns) '
              'and their mean, per model (rows) and feature set (colours), with 95% intervals '
              'where computed; dotted: chance.")'),
        _md("""
The paper gives Fig. 3 only as a graphic, without its numbers: the comparison with it is
qualitative (the statements below), not number by number.

## Counts and intervals per bin
Scored samples, positives and sequences in each bin (the paper chose its bins for about equal
counts), then the AUROC of every model and feature set in every bin with its 95% bootstrap
interval (persons resampled where known; the bins' intervals come from the replicates of the
mean's). Quick mode computes no intervals.
"""),
        _code("plots.per_bin_counts(table)"),
        _code("plots.per_bin_auroc_table(table)"),
        _md("""
The paper observes: f1 alone is near chance within a bin for the static models (LC, RF, MLP);
richer features are better for every model; the LSTM beats chance even on f1, because it sees
how the distance changes; with rich features close range is harder than far range (people
mingle near the machine). The claims table on the index page checks each on these numbers.
"""),
        _code("plots.auroc_table(table, \"mean_bin_auroc\")"),
        _md("""
## Controls, within the bins
Random scores, time since the sequence began and the closest approach so far, scored within
the same bins: a claim that also holds for one of them is not informative.
"""),
        _code("plots.controls_table(table)"),
        _md("""
## Does the LSTM benefit from explicit velocity?
The paper: the LSTM "does not benefit" from f6's velocity (it infers motion from the positions).
A paired bootstrap of f6 - f5; the MLP, which has no history, is the positive control: for it
the velocity is new information.
"""),
        _code("vt = study.velocity_tests(preds, n_boot=run.setting(\"n_boot_seq\"), seed=SEED)\n"
              "plots.velocity_table(vt)"),
        _md("""
## The best configuration against the paper's choice (beyond the paper)
A paired bootstrap over sequences: is the best model / feature set of this run really better
than the LSTM on f5 that the paper carries forward?
"""),
        _code("plots.best_vs_paper_choice(table, preds, n_boot=run.setting(\"n_boot_seq\"), "
              "seed=SEED)"),
        _code("run.finish(report.headline_per_bin(table, vt))"),
    ], imports=IMPORTS_EVAL)

# ------------------------------------------------------------------------ 04-sequence-level
NOTEBOOKS["04-sequence-level"] = notebook(
    "04-sequence-level", "Sequence level: an irreversible decision, as early as possible",
    """
In deployment the robot decides once per person: it reacts the first time the probability
exceeds a threshold. The paper (sec. 4.1.2, Fig. 4) scores this decision per sequence for the
LSTM on f5: recall, precision and the advance time (from the decision to the interaction)
against the threshold, and the sequence ROC. The out-of-fold predictions are those of the
ablation (cached).
""",
    '''\
MODEL = "lstm"  # the paper's choice for the sequence-level experiments
FEATURE_SET = "f5"
N_FOLDS = None
N_BOOT = None''',
    [
        _code("""\
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_set = run.feature_set(data, FEATURE_SET)
pred, sm, seq, controls = study.sequence_study(
    data.labelled, run.model(MODEL), feature_set, n_folds=run.setting("n_folds", N_FOLDS),
    seed=SEED, n_boot=run.setting("n_boot_seq", N_BOOT))"""),
        _code("plots.figure(plots.sequence_level(sm, title=f\"{MODEL.upper()} on {feature_set}, "
              "cross-validated\", controls=controls,\n    mark_threshold=paper.TRANSFER_THRESHOLD, "
              "mark_label=f\"paper's robot threshold {paper.TRANSFER_THRESHOLD:g} (sec. 4.2.2)\"),\n"
              '    "Sequence level: ROC with the controls (left); recall, precision and the mean '
              'advance time against the threshold, the paper\'s robot threshold 0.86 marked '
              '(middle); distance at the decision (right).")'),
        _md("""
The paper gives Fig. 4 only as a graphic (no numbers for the coffee data beyond "well above
0.5"): the comparison with it is qualitative. Its only numbers at sequence level are those of
the transfer to the information robot (report 06), where they are drawn on the plot.
"""),
        _md("""
The paper reports a sequence AUROC "well above 0.5" and an advance time that shrinks as the
threshold rises (the decision comes later, when the person is closer). Two cautions the
controls make visible. The sequence score is the maximum over a sequence, so its chance level
is not 0.5 when interacting and passing sequences differ in length: random scores (dotted)
reach it too. And with the distance heuristic the interaction is the *end* of a 5 s stay
within 1 m, so the advance to the interaction includes that stay; the advance before the
person first enters 1 m (dash-dot) is what a robot gains before the person is at the machine.
The model and the controls at their operating threshold (the highest with sequence recall
>= 0.95, chosen on these predictions):
"""),
        _code("study.controls_sequence_table(seq)"),
        _md("The model's operating points:"),
        _code("plots.operating_points(sm, {\"paper's robot threshold\": "
              "paper.TRANSFER_THRESHOLD})"),
        _md("""
## Do the probabilities mean what they say?
A threshold such as the paper's 0.86 is only portable if a probability of 0.86 means that about
86 % of such samples belong to people who interact. The reliability diagram of the
cross-validated probabilities, raw and after an isotonic calibration fitted on the *other*
folds (what `python -m intent train` does on its validation sequences), with the Brier score
(mean squared error of the probability; lower is better):
"""),
        _code("plots.figure(plots.reliability({f\"{MODEL.upper()} {feature_set}, raw\": pred, "
              "\"isotonic, cross-fitted\": plots.cross_fitted_calibration(pred)}),\n"
              '    "Reliability of the cross-validated probabilities, raw and isotonic-calibrated '
              'on the other folds, with samples per bin (below).")'),
        _code("run.finish(report.headline_sequence_level(sm, study=seq))"),
    ], imports=IMPORTS_EVAL)

# ------------------------------------------------------------------------------ 05-ssl-days
NOTEBOOKS["05-ssl-days"] = notebook(
    "05-ssl-days", "Self-supervised learning over days",
    """
The robot starts untrained (day 0, chance), collects a day of self-labelled encounters, trains a
new model on everything collected so far, and uses it the next day. The paper (sec. 4.1.3,
Fig. 5) splits the coffee data into 10 contiguous days of about 340 sequences and repeats the
experiment 20 times with the days in shuffled order; the score is the mean per-bin AUROC.
""",
    '''\
MODEL = "lstm"
FEATURE_SET = "f5"
N_DAYS = None  # None means the paper's 10 days, fewer in quick mode
N_RUNS = None  # None means the paper's 20 shuffled runs, fewer in quick mode''',
    [
        _code("""\
data = run.load(DATA, n_sequences=N_SEQUENCES)
feature_set = run.feature_set(data, FEATURE_SET)
tab = evaluate.ssl_days(data.labelled, run.model(MODEL), feature_set,
                        n_days=run.setting("n_days", N_DAYS), n_runs=run.setting("n_runs", N_RUNS),
                        seed=SEED)"""),
        _code('plots.figure(plots.ssl_boxplots(tab), "Mean AUROC within the distance bins of each '
              'day\'s model over the shuffled runs (day 0: no model, chance); dashed: the day by '
              'which the paper\'s median rises steeply.")'),
        _md("""
The paper gives Fig. 5 only as a graphic with two statements (a steep rise over the first 4
days, about 1500 sequences, then smaller gains): the comparison is qualitative, marked on the
plot. The sequences of each day group (in time order; every run collects them in another
order):
"""),
        _code("plots.ssl_day_counts(data.labelled, run.setting(\"n_days\", N_DAYS))"),
        _md("""
The paper: "median performance steeply increases in the first 4 days (about 1500 sequences);
additional training further improves AUROC, with reduced returns". Per day:
"""),
        _code("plots.ssl_table(tab)"),
        _md("""
## Controls: the same protocol on scores that learn nothing of intention
Random scores, and time since the sequence began (a logistic regression on it, retrained every
day like the model). A curve of theirs that also "improves" would make the model's curve
uninformative.
"""),
        _code("ctl = study.ssl_controls(data.labelled, n_days=run.setting(\"n_days\", N_DAYS), "
              "n_runs=run.setting(\"n_runs\", N_RUNS), seed=SEED)\nplots.ssl_controls_table(tab, ctl)"),
        _code("run.finish(report.headline_ssl(tab, ctl))"),
    ], imports=IMPORTS_EVAL)

# ----------------------------------------------------------------------- 06-robot-scenarios
NOTEBOOKS["06-robot-scenarios"] = notebook(
    "06-robot-scenarios", "The robots: a waiter that learns in 3 days, and a transfer",
    """
Two robot scenarios of the paper (sec. 4.2). The waiter robot offers chocolate; its 200
sequences (fewer in quick mode) are split into 3 days, and each day a model is trained by
cross-validation over the days available (paper: AUROC 0.500, 0.871, 0.927, 0.944 on days
0-3). The model trained on all
waiter data then runs, untouched, on the information robot's 72 sequences with other people in
another place (paper: sequence AUROC about 0.99; at threshold 0.86 recall 1, precision about
0.90 and a mean advance of more than 3 s). This notebook uses its own `WAITER` and `INFO`
parameters, not `DATA`.
""",
    '''\
WAITER = "waiter"  # scenario name or recording of the waiter robot
INFO = "info"  # scenario name or recording of the information robot
MODEL = "lstm"
FEATURE_SET = "f5"
WAITER_DAYS = None  # None means the paper's 3 days
N_BOOT = None''',
    [
        _code("""\
waiter = run.load(WAITER)
info = run.load(INFO)
feature_set = run.feature_set(waiter, FEATURE_SET)
rs = study.robot_study(waiter, info, run.model(MODEL), feature_set,
                       n_days=run.setting("waiter_days", WAITER_DAYS), seed=SEED,
                       n_boot=run.setting("n_boot_seq", N_BOOT),
                       threshold=paper.TRANSFER_THRESHOLD)
days, tr = rs["days"], rs["transfer"]"""),
        _code('plots.figure(plots.waiter_curve(days), "Waiter robot: AUROC of the model of each '
              'day (this run) and the paper\'s four values (crosses).")'),
        _code("plots.waiter_table(days)"),
        _md("""
## Transfer: waiter model on the information robot
Trained on every waiter sequence, tested on every info-robot sequence (no retraining).
"""),
        _code("""\
plots.figure(plots.sequence_level(tr.sequence, title="Waiter model on the information robot",
                                  mark_threshold=paper.TRANSFER_THRESHOLD,
                                  mark_label=f"paper's threshold {paper.TRANSFER_THRESHOLD:g}",
                                  paper_auroc=paper.TRANSFER_SEQUENCE_AUROC,
                                  paper_point=plots.paper_transfer_point()),
             "Transfer to the information robot: sequence ROC with the paper's operating point "
             "(star), recall, precision and advance time against the threshold with the paper's "
             "values at 0.86 (stars, triangle: more than 3 s), distance at the decision.")"""),
        _code("plots.operating_points(tr.sequence, {\"paper's threshold\": "
              "paper.TRANSFER_THRESHOLD})"),
        _md("""
## Is distance enough? The model beside the LSTM on distance alone and the controls
The paper recorded "difficult sequences in which people approach the robot just to pass by it",
where "the use of only distance-based features would not be sufficient". Sequence AUROC on the
waiter's last day (cross-validated over the days) and on the transfer, for the model, the same
LSTM on f1, and the controls; advance at each operating threshold (the highest with recall
>= 0.95).
"""),
        _code("study.robot_controls_table(rs)"),
        _md("""
## Does 0.86 mean the same on another robot?
Reliability of the waiter model's probabilities on the information robot (raw: nothing of the
info robot is used to calibrate), with the Brier score. Compare with the coffee model's diagram
in report 04: where the curves differ, one threshold cannot mean the same in both scenarios,
which is why `python -m intent train` chooses and stores a threshold per model.
"""),
        _code("plots.figure(plots.reliability({\"waiter model on the info robot, raw\": "
              "tr.predictions}),\n    \"Reliability of the waiter model's raw probabilities on the "
              "information robot, with samples per bin (below).\")"),
        _md("""
The claims table on the index page compares the transfer AUROC, the precision where recall
reaches 1 and the advance time there with the paper's, each beside these controls.
"""),
        _code("run.finish(report.headline_robot(days, tr, study=rs))"),
    ], imports=IMPORTS_EVAL)

# ----------------------------------------------------------------------- 08-real-recordings
NOTEBOOKS["08-real-recordings"] = notebook(
    "08-real-recordings", "The study on real people: public pedestrian recordings",
    """
Every other report runs on the simulator. Here the paper's protocol runs on real people: the
public UCY Zara and ETH Hotel recordings (`../shared/data`, positions only, 2.5 Hz), where a
*place* of the scene plays the robot and labels itself as the paper's robot does (a shop door:
"the track ends within 1 m of the door", as an event; a bench: the 1 m / 5 s stay). The places,
their coordinates and the reasoning behind them are sidecars in `intent/places/`. A place is
studied only with at least 30 positive sequences; the others are listed with their counts.
The recordings have **no orientation**: only f1 (distance) and f3 (position x, y) exist, so
f2 and f4-f6 and the engagement baseline (which needs head yaw) are not available here. This
notebook runs on the shipped recordings whatever `DATA` is, and is skipped with a note where
they are absent.
""",
    'PLACES = None  # None means every shipped place with at least 30 positive sequences',
    [
        _code("""\
counts = realdata.counts_table()
studies = realdata.study_places(run, PLACES, counts=counts, seed=SEED)
counts"""),
        _md("""
## Where people walk, by label
Each place's sequences in its own robot frame (x toward where people come from, y left,
metres): people who go through the door (positive) and those who walk past.
"""),
        _code("realdata.trajectories(studies, seed=SEED);"),
        _md("""
## Distance bins
The paper's seven bins, unless the place's range leaves one of them without a class; then
neighbouring bins are merged, as the table says.
"""),
        _code("realdata.bins_table(studies)"),
        _md("""
## f1 and f3 for LC, RF, MLP and LSTM: pooled and within the bins
Cross-validated by sequence (the recordings do not say who is who across tracks), 95%
bootstrap intervals over sequences (none in quick mode). The paper's Table 2 beside the
pooled AUROC.
"""),
        _code('realdata.auroc_tables(studies, "pooled_auroc")'),
        _code("realdata.per_bin_figures(studies);"),
        _code('realdata.auroc_tables(studies, "mean_bin_auroc")'),
        _md("""
## Controls
Random scores, time since the sequence began and the closest approach so far, by the same
protocol: a result that a control also reaches could have come by accident.
"""),
        _code("realdata.controls_tables(studies)"),
        _md("""
## Sequence level: the irreversible decision
The LSTM on f3 (the richest set the recordings support): sequence ROC, precision, recall and
advance time against the threshold, beside the controls. Here the interaction is the
person's track ending at the door, so the advance time is the time from the decision to
going through the door.
"""),
        _code("realdata.sequence_figures(studies);"),
        _code("realdata.sequence_tables(studies)"),
        _md("""
## Self-supervised "days"
Consecutive time slices of the recordings (recording after recording, each in time order)
play the days; as in `05-ssl-days`, each day's model is trained on the slices before it, in
shuffled order, and scored by the mean per-bin AUROC, beside the controls.
"""),
        _code("realdata.ssl_figures(studies);"),
        _code("realdata.ssl_tables(studies)"),
        _md("""
## Transfer across places
Trained on every sequence of one place, tested on another, as the paper moves its model
from the waiter to the information robot. With a single studied place that pools two
recordings, the transfer goes from one recording's door to the other's (each part alone has
fewer than 30 positives: read the numbers with that in mind).
"""),
        _code("tr = realdata.transfer_study(run, studies, seed=SEED)\nrealdata.transfer_table(tr)"),
        _md("""
## The paper's position-only claims on real people
The same rules and controls as the simulated study (`intent.claims`): f1 near chance within
a bin for the static models (positive control: the same models on f3), the LSTM above
chance on f1, (x, y) adding to distance, the advance falling as the threshold rises, SSL
improving over the days. The index page shows them beside the simulated verdicts.
"""),
        _code("realdata.claims_table(studies)"),
        _code("run.finish(realdata.headline(studies, counts, tr, realdata.missing_data_message()))"),
    ], imports="import intent\nfrom intent import realdata, report")


def write_all(out_dir: Path = HERE) -> list[Path]:
    paths = []
    for name, nb in NOTEBOOKS.items():
        for i, cell in enumerate(nb.cells):
            cell["id"] = f"cell-{i:02d}"           # stable ids: a re-run changes no line
        nbformat.validate(nb)
        p = out_dir / f"{name}.ipynb"
        nbformat.write(nb, str(p))
        paths.append(p)
    return paths


if __name__ == "__main__":
    for p in write_all():
        print("wrote", p.relative_to(HERE.parent))
