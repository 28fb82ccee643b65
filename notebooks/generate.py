"""Write the study's notebooks 00-06 (outputs-free, ``parameters`` cell tagged) with nbformat.

    .venv/bin/python notebooks/generate.py        # rewrites notebooks/00-*.ipynb ... 06-*.ipynb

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
from intent import paper, plots, report"""
IMPORTS_EVAL = """\
import intent
from intent import evaluate, paper, plots, report"""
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
        _code("plots.trajectory_map(data, seed=SEED);"),
        _md("""
## Walking speed and gaze
The paper cites a mean human walking speed of 1.35 m/s; people who are about to interact slow
down and look at the machine more, the cues the richer feature sets carry.
"""),
        _code("plots.distributions(data);"),
        _code("plots.example_sequences(data, seed=SEED);"),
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
    "",
    [
        _code("data = run.load(DATA, n_sequences=N_SEQUENCES)\nsegments = data.segments()"),
        _code("plots.labeling_timeline(segments, data.labelled, radius_m=paper.LABEL_RADIUS_M, "
              "dwell_s=paper.LABEL_DWELL_S, window_s=paper.LABEL_WINDOW_S, seed=SEED);"),
        _md("""
## What the labelling kept
Positive sequences are cut at the interaction and, as in the paper, only their last 10 s are
kept, so that every sample of a sequence carries the sequence's label.
"""),
        _code("plots.label_report(data)"),
        _md("""
## Agreement with the simulator's ground truth
Each simulated person has an intent (interact, pass, linger, visit the tap or fridge, ...).
The heuristic is not told it; the table shows which intents it labels as interacting. People
chatting within 1 m for more than 5 s are the heuristic's false positives the paper's setting
implies; a recording has no ground truth, and says so.
"""),
        _code("plots.label_agreement(data)"),
        _code("plots.label_agreement_summary(data)"),
        _code("run.finish(report.headline_labeling(data))"),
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
table, preds = run.ablation(data, MODELS, feature_sets, n_folds=run.setting("n_folds", N_FOLDS),
                            n_boot=run.setting("n_boot", N_BOOT), return_predictions=True)"""

NOTEBOOKS["02-feature-ablation"] = notebook(
    "02-feature-ablation", "Which cues matter: models x feature sets, all samples pooled",
    """
The paper's Table 2: 5-fold cross-validation by groups of sequences (no person in both the
training and the test folds), every sample of every sequence scored out of fold, and the AUROC
over all samples pooled, for four classifiers (LC, RF, MLP, LSTM) and six feature sets
(f1 distance, f2 torso yaw, f3 position, f4 + torso yaw, f5 + head yaw, f6 + velocity). Beyond
the paper: a 95% bootstrap interval over sequences, and the training-free engagement heuristic
(Webb-Lemaignan visual social engagement, on f5's pose) as a baseline.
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
        _code("plots.pooled_bars(table);"),
        _md("## Average precision (beyond the paper)"),
        _code("plots.auroc_table(table, \"average_precision\")"),
        _md("""
## Training: until the validation loss stops improving (beyond the paper)

The LSTM and the MLP train until the loss on a held-out 15% (LSTM: of the training
sequences) or 10% (MLP: of the training samples) stops improving, and keep the best epoch's
weights; the epoch bound is a safety net that a converged fit does not reach. Below: the
validation loss per epoch of each fold's fit (f5), then the stopping epochs of every fit.
"""),
        _code("plots.training_curves(preds);"),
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
        _code("plots.per_bin_grid(table);"),
        _md("""
The paper observes: f1 alone is near chance within a bin for the static models (LC, RF, MLP);
richer features are better for every model; the LSTM beats chance even on f1, because it sees
how the distance changes; with rich features close range is harder than far range (people
mingle near the machine). The claims table on the index page checks each on these numbers.
"""),
        _code("plots.auroc_table(table, \"mean_bin_auroc\")"),
        _md("""
## The best configuration against the paper's choice (beyond the paper)
A paired bootstrap over sequences: is the best model / feature set of this run really better
than the LSTM on f5 that the paper carries forward?
"""),
        _code("plots.best_vs_paper_choice(table, preds, n_boot=run.setting(\"n_boot_seq\"), "
              "seed=SEED)"),
        _code("run.finish(report.headline_per_bin(table))"),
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
pred = evaluate.cross_val_predict_sequences(run.model(MODEL), data.labelled, feature_set,
                                            n_folds=run.setting("n_folds", N_FOLDS), seed=SEED)
sm = evaluate.sequence_metrics(pred, data.labelled.sequences)
ci = evaluate.bootstrap_ci(pred, "sequence_auroc", n_boot=run.setting("n_boot_seq", N_BOOT),
                           seed=SEED)"""),
        _code("plots.sequence_level(sm, title=f\"{MODEL.upper()} on {feature_set}, "
              "cross-validated\");"),
        _md("""
The paper reports a sequence AUROC "well above 0.5" and an advance time that shrinks as the
threshold rises (the decision comes later, when the person is closer). The operating points:
"""),
        _code("plots.operating_points(sm, {\"paper's robot threshold\": "
              "paper.TRANSFER_THRESHOLD})"),
        _code("run.finish(report.headline_sequence_level(sm, ci))"),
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
        _code("plots.ssl_boxplots(tab);"),
        _md("""
The paper: "median performance steeply increases in the first 4 days (about 1500 sequences);
additional training further improves AUROC, with reduced returns". Per day:
"""),
        _code("plots.ssl_table(tab)"),
        _code("run.finish(report.headline_ssl(tab))"),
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
days = evaluate.waiter_days(waiter.labelled, run.model(MODEL), feature_set,
                            n_days=run.setting("waiter_days", WAITER_DAYS), seed=SEED)"""),
        _code("plots.waiter_curve(days);"),
        _code("plots.waiter_table(days)"),
        _md("""
## Transfer: waiter model on the information robot
Trained on every waiter sequence, tested on every info-robot sequence (no retraining).
"""),
        _code("""\
tr = evaluate.transfer(waiter.labelled, info.labelled, run.model(MODEL), feature_set, seed=SEED,
                       threshold=paper.TRANSFER_THRESHOLD)
ci = evaluate.bootstrap_ci(tr.predictions, "sequence_auroc",
                           n_boot=run.setting("n_boot_seq", N_BOOT), seed=SEED)
plots.sequence_level(tr.sequence, title="Waiter model on the information robot",
                     mark_threshold=paper.TRANSFER_THRESHOLD,
                     paper_auroc=paper.TRANSFER_SEQUENCE_AUROC);"""),
        _code("plots.operating_points(tr.sequence, {\"paper's threshold\": "
              "paper.TRANSFER_THRESHOLD})"),
        _md("""
The claims table on the index page compares the transfer AUROC, the precision where recall
reaches 1 and the advance time there with the paper's.
"""),
        _code("run.finish(report.headline_robot(days, tr, ci))"),
    ], imports=IMPORTS_EVAL)


def write_all(out_dir: Path = HERE) -> list[Path]:
    paths = []
    for name, nb in NOTEBOOKS.items():
        nbformat.validate(nb)
        p = out_dir / f"{name}.ipynb"
        nbformat.write(nb, str(p))
        paths.append(p)
    return paths


if __name__ == "__main__":
    for p in write_all():
        print("wrote", p.relative_to(HERE.parent))
