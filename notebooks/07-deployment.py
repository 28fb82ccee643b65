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

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import intent
from intent import deploy, online, report, rosbag
from intent.dataset import load_dataset

# %% tags=["parameters"]
DATA = "coffee"  # simulator scenario coffee / waiter / info, or the path of a recording with a day column
SEED = 0
QUICK = False  # small data, few days and epochs: as make reproduce QUICK 1 and the tests
THRESHOLD = None  # None: the operating point chosen at training time (stored with the model)
N_DAYS_QUICK = 4
N_SSL_RUNS = 3  # the self-supervised loop is repeated with this many model seeds

# %%
run = report.start("07-deployment", globals())
N_SEQUENCES = 200 if QUICK else None
n_ssl_runs = min(N_SSL_RUNS, 2) if QUICK else N_SSL_RUNS  # quick: 2 runs of the loop
MAX_EPOCHS = 4 if QUICK else intent.models.LSTMClassifier().max_epochs  # full: the protocol's LSTM
ds = load_dataset(DATA, seed=SEED, n_sequences=N_SEQUENCES)
data, tracks = ds.data, ds.tracks
print(ds.description, "|", data)

# %% [markdown]
# # Deployment: the predictor on every tracked person, the reaction policy, the self-supervised loop
#
# The paper runs the classifier on every tracked person at the sensor's frame rate and the robot attends to the *closest person predicted to interact* (sec. 3.2, 4.2; Figs. 6-8). Here an LSTM on f5 is trained on the first half of the days as `python -m intent train` does (80 % of those sequences fitted, 20 % held out to calibrate the probabilities and choose the threshold: the highest with sequence recall >= 0.95), and a busy stretch of a later day that contains interactions (`online.busy_window`) is replayed frame by frame through `IntentionPredictor` and `ReactionPolicy`.

# %%
days = sorted(data.sequences["day"].unique()) if "day" in data.sequences else [0]
train_days = days[: max(1, len(days) // 2)]
by_day = lambda keep: data.subset(data.sequences.loc[data.sequences["day"].isin(keep), "sequence_id"])
train, later = (by_day(train_days), by_day(days[len(train_days):] or days)) if "day" in data.sequences else (data, data)
bundle = deploy.train_deployment_model(train, seed=SEED, max_epochs=MAX_EPOCHS)
pd.Series(bundle.operating_point).to_frame("operating point (validation sequences)")

# %%
sc = deploy.scene(bundle, tracks, later, length_s=30.0, threshold=THRESHOLD)
print(sc["policy"].describe())
print(f"{sc['window'].track_id.nunique()} people in {sc['t1'] - sc['t0']:.0f} s; engagements scored against the true interactions:", sc["summary"])
print(sc["note"] or "events:")
sc["events"]

# %%
fig = online.plot_filmstrip(sc["frames"], sc["window"], sc["events"], n_panels=6,
                            interacting=sc["table"].loc[sc["table"]["label"] == 1, "track_id"])
fig.suptitle("Replayed scene (robot = black square, 1 m and 4 m circles): colour = P(interact), star = person who truly interacts, orange ring = engaged, tick = head direction", fontsize=8);

# %%
deploy.plot_timeline(sc, title="Coffee machine: who is attended, when (bar) and the true interactions (triangles)");

# %% [markdown]
# ## The waiter robot among several people (paper Fig. 6)
#
# The waiter model (trained on the simulated waiter data the same way) replayed over the busiest 30 s of its own recording that ends at an interaction: the robot attends the *closest* person above the threshold; the events table gives the reason of each engagement and release.

# %%
wds = load_dataset("waiter", seed=SEED, n_sequences=80 if QUICK else None)
wbundle = deploy.train_deployment_model(wds.data, seed=SEED, max_epochs=MAX_EPOCHS)
wsc = deploy.scene(wbundle, wds.tracks, wds.data, length_s=30.0)
print(wsc["policy"].describe()); print(wsc["summary"]); print(wsc["note"])
deploy.plot_timeline(wsc, title="Waiter: who is attended, when (bar) and the true interactions (triangles)")
wsc["events"]

# %% [markdown]
# ## An interacting and a passing participant at the information robot (paper Fig. 8)
#
# The waiter model, untouched, on two info-robot participants (one touching the robot's head, one walking past), each replayed alone:

# %%
ids = load_dataset("info", seed=SEED)
fig, traces = deploy.info_traces(wbundle, ids.data, ids.tracks, seed=SEED)
traces

# %% [markdown]
# ## Real ROS 2 recordings: the 16 ROS4HRI engagement bags
#
# One or two real people in front of a robot's camera, engaging or not (`../shared/data/ros4hri_engagement`, Apache-2.0). The ROS4HRI package's own test expected the level shown (ENGAGED / DISENGAGED). Our engagement baseline (Webb-Lemaignan visual social engagement) and a model trained on the simulated information robot (LSTM f5, torso yaw taken from the head: the bags hold no body frames), replayed online over every bag; AUROC of ranking the ENGAGED persons above the DISENGAGED ones by the mean over the recording. In the two-person bags `camera_color_optical_frame` has two parents in tf; the reader keeps the first listed and records it in the load report (its warning is silenced here).

# %%
import logging
logging.getLogger("intent").setLevel(logging.ERROR)  # the 2p bags' tf has one frame with two parents: kept the first, as each table's load report says
base = rosbag.ros4hri_engagement_table()
model_tab = rosbag.ros4hri_model_table(deploy.train_deployment_model(ids.data, seed=SEED, max_epochs=MAX_EPOCHS))
bag_tab = base[["bag", "person_id", "expected", "mean_score"]].merge(model_tab[["bag", "person_id", "mean_proba", "max_proba"]], on=["bag", "person_id"])
bag_auc = {"engagement baseline (mean score)": rosbag.ros4hri_ranking_auroc(base, "mean_score"),
           "info-trained LSTM f5 (mean probability)": rosbag.ros4hri_ranking_auroc(model_tab, "mean_proba"),
           "info-trained LSTM f5 (max probability)": rosbag.ros4hri_ranking_auroc(model_tab, "max_proba")}
display(pd.Series(bag_auc, name="AUROC, ENGAGED above DISENGAGED (20 persons)").round(3))
bag_tab.round(3)

# %% [markdown]
# ## The online self-supervised loop over the days, over several runs
#
# Day 0: no model, the robot does not react (AUROC 0.5 by construction). At the end of each day the collector's store holds every self-labelled sequence so far and `retrain()` trains a new version from scratch; the number shown for a day is the AUROC of the version deployed *during* that day, on that day's people (prospective). The loop is repeated with `N_SSL_RUNS` model seeds: the band is the min-max over runs, the line the median. Paper, Fig. 5: steep improvement over the first days, then reduced returns.

# %%
ssl_tracks = tracks[tracks["day"].isin(days[:N_DAYS_QUICK])] if (QUICK and "day" in tracks) else tracks
labeller = "distance" if DATA == "coffee" or not ds.simulated else (lambda seg, ev: intent.label_by_events(seg, ds.simulation.events))
with tempfile.TemporaryDirectory() as store:
    runs = deploy.ssl_runs(ssl_tracks, store, seeds=range(n_ssl_runs), labeller=labeller, model_params={"max_epochs": MAX_EPOCHS})
spread = deploy.ssl_spread(runs)
spread

# %%
fig, ax = plt.subplots(figsize=(5, 3))
ax.fill_between(spread["day"], spread["min"], spread["max"], color="#56B4E9", alpha=0.4, label=f"min-max over {n_ssl_runs} runs")
ax.plot(spread["day"], spread["median"], "o-", color="#0072B2", label="median mean per-bin AUROC")
ax.axhline(0.5, color="0.6", ls=":")
ax.set_xlabel("day (model version deployed = all earlier days)")
ax.set_ylabel("AUROC on that day")
ax.legend(fontsize=8);
width = float((spread["max"] - spread["min"]).iloc[1:].max()) if len(spread) > 1 else float("nan")
print(f"widest spread over runs on a day: {width:.3f} AUROC; a day-to-day change smaller than this is not evidence of learning or forgetting")

# %%
eng = sc["events"][sc["events"]["kind"] == "engage"]
last = spread["median"].iloc[-1]
run.finish({"summary": f"{sc['window'].track_id.nunique()} people replayed, {len(eng)} engagements (precision {sc['summary']['precision']:.2f}, recall {sc['summary']['recall']:.2f}) at threshold {sc['policy'].threshold:.2f}; ROS4HRI bags AUROC baseline {bag_auc['engagement baseline (mean score)']:.2f}, trained model {bag_auc['info-trained LSTM f5 (mean probability)']:.2f}; SSL last-day median mean per-bin AUROC {last:.3f}",
            "people_in_scene": int(sc["window"].track_id.nunique()), "engagements": int(len(eng)),
            "threshold": float(sc["policy"].threshold), "scene": {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in sc["summary"].items()},
            "waiter_scene": {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in wsc["summary"].items()},
            "ros4hri_auroc": {k: float(v) for k, v in bag_auc.items()},
            "ssl_days": int(spread["day"].nunique()), "ssl_runs": int(N_SSL_RUNS),
            "ssl_mean_bin_auroc": [None if not np.isfinite(v) else float(v) for v in spread["median"]],
            "ssl_spread": [None if not np.isfinite(v) else float(v) for v in (spread["max"] - spread["min"])]})
