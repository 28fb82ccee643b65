# ---
# jupyter:
#   jupytext:
#     notebook_metadata_filter: kernelspec,-jupytext.text_representation.jupytext_version
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %%
import tempfile

from intent import study
from intent.study import deployment, plots
from intent.study import deployment_tables as tables

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording with a day column
SEED = 0
QUICK = False  # small data, few days and epochs: as make reproduce QUICK 1 and the tests (caps: deployment.QUICK_CAPS)
THRESHOLD = None  # None: the operating point chosen at training time (stored with the model)
FEATURE_SET = "f5"  # the paper's; a recording without yaw uses f3 (said in a note)
N_SEQUENCES = None  # None: the scenario's paper size
MAX_EPOCHS = 100  # the LSTM's epoch bound (the protocol's; early stopping ends fits sooner)
N_SSL_RUNS = 3  # the self-supervised loop is repeated with this many model seeds
N_SSL_DAYS = None  # None: every day of the recording
WAITER_SEQUENCES = None  # None: the paper's 200 waiter walks
CROWDED_WALKS = 60  # walks of the crowded waiter recording (one every 5 s)

# %%
run = study.start("07-deployment", globals(), reads=("00-data", "06-robot-scenarios"))
cfg = deployment.settings(QUICK, n_sequences=N_SEQUENCES, max_epochs=MAX_EPOCHS, n_ssl_runs=N_SSL_RUNS,
                      n_ssl_days=N_SSL_DAYS, waiter_sequences=WAITER_SEQUENCES)
ds = deployment.load(DATA, seed=SEED, n_sequences=cfg["n_sequences"])
feature_set = run.feature_set(ds, FEATURE_SET)
tables.settings_table(cfg, ds)

# %% [markdown]
# # Deployment: the predictor on every tracked person, the reaction policy, the self-supervised loop
#
# The paper runs the classifier on every tracked person at the sensor's frame rate and the robot attends to the *closest person predicted to interact* (sec. 3.2, 4.2; Figs. 6-8). Here an LSTM on f5 is trained on the first half of the days (`deployment.split_days`) as `python -m intent train` does (80 % of those sequences fitted, 20 % held out to calibrate the probabilities and choose the threshold: the highest with sequence recall >= 0.95). The table is that operating point on the held-out sequences.

# %%
train, later, train_days, later_days = deployment.split_days(ds.data)
bundle = deployment.train_deployment_model(train, feature_set=feature_set, seed=SEED, max_epochs=cfg["max_epochs"])
tables.operating_point_table(bundle)

# %% [markdown]
# A busy 30 s of a later day that ends at an interaction (`online.busy_window`), replayed frame by frame through `IntentionPredictor` and `ReactionPolicy`. The first table says the threshold in use and where it came from, and scores the engagements against the true interactions; the second lists every engagement and release (time in seconds from the window's start) with its reason and the other people above the threshold at that moment.

# %%
sc = deployment.scene(bundle, ds.tracks, later, length_s=30.0, threshold=THRESHOLD)
display(tables.scene_summary_table(sc))
tables.attention_view(deployment.attention_table(sc["frames"], sc["events"], sc["policy"].threshold), sc["t0"])

# %% [markdown]
# The floor plan at six moments (robot = black square at the origin, dotted circle = the 4 m social space, dashed = 1 m; x forward, y left, metres). Colour = P(interact) (cividis), star = a person who truly interacts, orange ring = the person attended, tick = head direction; people inside 4 m carry a number, and the panel's key lists number, id and probability.

# %%
plots.figure(plots.plot_filmstrip(sc["frames"], sc["window"], sc["events"], n_panels=6, interacting=sc["table"].loc[sc["table"]["label"] == 1, "track_id"]),
             "The replayed coffee scene at six moments: floor plan in metres, colour = P(interact), star = a person who truly interacts, ring = the person attended.")

# %% [markdown]
# Who is attended and when: probability over time of the people with the highest peaks, the threshold (dashed), the engaged spans (bar at the top) and the true interactions (triangles).

# %%
plots.figure(plots.plot_timeline(sc, title="Coffee machine: who is attended, when (bar) and the true interactions (triangles)"),
             "Coffee machine: probability over time of the people with the highest peaks, the threshold, the engaged spans and the true interactions.")

# %% [markdown]
# ## The waiter robot among several people (paper Fig. 6)
#
# The simulated waiter recording has one walk every 30 s, never two people in view at once. The waiter model (trained on it as above) is run over a *crowded* waiter recording of new people (`deployment.crowded_waiter`: a walk every 5 s, up to three walkers in the social space at once), all along as on the robot; the page shows the 30 s around the engagement chosen by `deployment.choose_crowded_engagement` (rule in the first table). The second says who is attended, when, why, and who else was above the threshold then.

# %%
wds = deployment.load("waiter", seed=SEED, n_sequences=cfg["waiter_sequences"])
wbundle = deployment.train_deployment_model(wds.data, seed=SEED, max_epochs=cfg["max_epochs"])
crowd, crowd_tracks = deployment.crowded_waiter(SEED, CROWDED_WALKS)
wsc = deployment.crowded_scene(wbundle, crowd_tracks, crowd, length_s=30.0)
display(tables.scene_summary_table(wsc, {"window chosen": wsc["rule"], "most people tracked at once": wsc["max_together"]}))
tables.attention_view(wsc["attention"], wsc["t0"])

# %% [markdown]
# The same window over time: each walker's probability, the threshold, who is attended (bar) and the true interactions (triangles).

# %%
plots.figure(plots.plot_timeline(wsc, title="Crowded waiter: who is attended, when (bar) and the true interactions (triangles)"),
             "Crowded waiter (paper Fig. 6): each walker's probability over time, the threshold, who is attended and the true interactions.")

# %% [markdown]
# ## An interacting and a passing participant at the information robot (paper Fig. 8)
#
# The waiter model, untouched, on two info-robot participants (one touching the robot's head, one walking past), each replayed alone; the table gives each one's peak probability, when it first crossed the threshold and how long before the interaction:

# %%
ids = deployment.load("info", seed=SEED)
fig, traces = deployment.info_traces(wbundle, ids.data, ids.tracks, seed=SEED)
plots.figure(fig, "Information robot (paper Fig. 8): probability over time of an interacting and a passing participant, the waiter model untouched.")
traces

# %% [markdown]
# ## Real ROS 2 recordings: the 16 ROS4HRI engagement bags
#
# One or two real people in front of a robot's camera, engaging or not (`../shared/data/ros4hri_engagement`, Apache-2.0). The ROS4HRI package's own test expected the level shown (ENGAGED / DISENGAGED). Our engagement baseline (Webb-Lemaignan visual social engagement) and a model trained on the simulated information robot (LSTM f5, torso yaw taken from the head: the bags hold no body frames), replayed online over every bag; AUROC of ranking the ENGAGED persons above the DISENGAGED ones by the mean over the recording (first table), and per person (second). In the two-person bags `camera_color_optical_frame` has two parents in tf; the reader keeps the first listed and records it in the load report.

# %%
bag_auc, bag_tab = deployment.ros4hri_comparison(deployment.train_deployment_model(ids.data, seed=SEED, max_epochs=cfg["max_epochs"]))
display(tables.auroc_table(bag_auc))
bag_tab.round(3)

# %% [markdown]
# ## The online self-supervised loop over the days, over several runs
#
# Day 0: no model, the robot does not react (AUROC 0.5 by construction). At the end of each day the collector's store holds every self-labelled sequence so far (`deployment.ssl_labeller`: the distance heuristic for coffee) and `retrain()` trains a new version from scratch; the number shown for a day is the AUROC of the version deployed *during* that day, on that day's people (prospective). The loop is repeated with `N_SSL_RUNS` model seeds on one store (the labels do not depend on the model); the table gives per day the median and min-max over runs. Paper, Fig. 5: steep improvement over the first days, then reduced returns.

# %%
with tempfile.TemporaryDirectory() as store:
    spread = deployment.ssl_spread(deployment.ssl_runs(deployment.ssl_tracks(ds.tracks, cfg["n_ssl_days"]), store, seeds=range(cfg["n_ssl_runs"]), labeller=deployment.ssl_labeller(ds), feature_set=feature_set, model_params={"max_epochs": cfg["max_epochs"]}))
run.skipped(spread.attrs.get("skipped"))
spread

# %% [markdown]
# The same as a figure: the line is the median, the band the min-max over runs.

# %%
fig, width = plots.plot_ssl_spread(spread)
plots.figure(fig, "The online self-supervised loop: median mean per-bin AUROC per day and its min-max band over runs.")
print(width)

# %%
run.finish(deployment.headline(sc, wsc, bag_auc, spread, cfg["n_ssl_runs"]))
