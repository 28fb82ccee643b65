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
import tempfile
from pathlib import Path

import intent
from intent import evaluate, study
from intent.evaluate import amoc
from intent.study import deployment, deployment_tables, meeting, plots, tutorial

# %% tags=["parameters"]
DATA = "coffee"  # not read: this notebook works on RECORDING (the tutorial's own input)
SEED = 0
QUICK = False  # small data and few epochs: make reproduce QUICK 1, and the tests
PLACE = "students01_stand"  # a shipped place: where the robot stands in the recording, and its rule
RECORDING = None  # None: the place's recording in ../shared/data; else a trajectory file of yours
FPS = None  # frames per second of RECORDING's frame numbers (None: the place's)
MODEL = "lstm"
FEATURE_SET = "f3"  # positions only: f1, f3, or the look-ahead cues fa / f3a
MAX_EPOCHS = 100  # the LSTM's epoch bound (4 in quick mode)
TRAIN_SHARE = 0.6  # the first 60 % of the recording's time trains; the rest is replayed

# %%
run = study.start("11-own-recording", globals())
workdir = tempfile.mkdtemp()
raw, place, fps, stand_in = tutorial.tutorial_input(PLACE, RECORDING, FPS, workdir=workdir, seed=SEED)
run.skipped(stand_in)
epochs = min(MAX_EPOCHS, 4) if QUICK else MAX_EPOCHS

# %% [markdown]
# # Your own recording, step by step
#
# From a raw trajectory file to a robot's figures, one call a step, on a real recording: the
# UCY students01 square with the poster stand of `intent/places/students01_stand.json` playing
# the robot. Set `RECORDING` (any ETH/UCY `obsmat.txt`, 4-column `frame id x y` text, TrajNet++
# `.ndjson` or CSV) and `PLACE` (or your own place sidecar) to run it on yours; `python -m intent
# convert` does steps 1 and 2 from the command line.
#
# **1. Read the file** (`intent.read_trajectories`: the format is detected; the frame rate is the
# place's, or `FPS`). World frame, metres and seconds (without `../shared`, a simulated
# position-only recording stands in, and the report says so):

# %%
traj = intent.read_trajectories(raw, fps=fps)
traj.head()

# %% [markdown]
# **2. Into the robot's frame** (`intent.to_robot_frame`: x forward, y left, the robot at the
# place's origin facing its heading), a validated track table:

# %%
tracks = intent.to_robot_frame(traj, robot_xy=place.origin_xy_m, robot_yaw_rad=place.heading_rad, world_right_handed=place.world_right_handed)
tracks.describe().loc[["count", "min", "max"]]

# %% [markdown]
# **3. Sequences and labels**: each person from where they first come within the robot's
# visible radius (8 m), resampled causally at 10 Hz (`intent.segment`); the place's rule labels
# them (`tutorial.place_labels`: a stand's 5 s stay within 1 m, or a door's track ends within
# 1 m, as `intent.label_by_distance` and `intent.label_by_events` do), and every count of what
# was kept and dropped is in the report:

# %%
data = tutorial.place_labels(intent.segment(tracks, social_radius_m=place.visible_radius_m), tracks, place)
data.report

# %% [markdown]
# **4. Train** on the people of the first 60 % of the recording, as `python -m intent train`
# does (80 % fitted, 20 % held out to calibrate the probabilities and to store the threshold at
# which at most 10 % of the held-out passers-by get an alarm), and **save and load** the model
# file (`intent.save_model`, `intent.load_model`):

# %%
earlier, later = tutorial.split_by_time(data, TRAIN_SHARE)
bundle = deployment.train_deployment_model(earlier, model=MODEL, feature_set=FEATURE_SET, seed=SEED, rule="false_alarms=0.1", social_radius_m=place.visible_radius_m, **({"max_epochs": epochs} if MODEL == "lstm" else {}))
with tempfile.TemporaryDirectory() as d:
    model = intent.load_model(intent.save_model(bundle, Path(d) / "model.pt"))
deployment_tables.operating_point_table(model)

# %% [markdown]
# **5. Replay** the busiest 30 s of the later people (none of whom trained the model) that ends
# at an interaction, frame by frame through the online predictor and the reaction policy
# (`deployment.scene`): each person's probability, the threshold, who is attended and the true
# interactions.

# %%
sc = deployment.scene(model, tracks[tracks["track_id"].isin(later.sequences["track_id"])], later, length_s=30.0)
plots.figure(plots.plot_timeline(sc, title=f"{PLACE}: who is attended, when (bar) and the true interactions (triangles)"),
    "The later people of the recording replayed online: probability over time of the people with the highest peaks, the threshold, the engaged spans and the true interactions.")

# %% [markdown]
# **6. The anticipation curve** on the later people, as the robot meets them
# (`intent.study.meeting`): the share of interacting people alarmed at least h s before they
# arrive within 1 m against the share of passers-by with a false alarm, beside the six
# training-free controls; and what the stored threshold does.

# %%
pred = evaluate.predictions_frame(later, model.predict_proba(later.samples))
meet = meeting.measure(later, {f"{MODEL}_{FEATURE_SET}": pred}, place=PLACE, source="real", setting="in_place", n_boot=run.setting("n_boot"), seed=SEED)
plots.figure(plots.amoc_curves(meet, title=f"{PLACE}, later people: detected against passers-by with a false alarm"),
    "AMOC of the trained model on the later people at h = 0, 2, 3 s, with the six controls; 10 % false alarms dotted.")

# %%
deployed = amoc.deployment_figures(pred, later.sequences, model.threshold()[0], hours=amoc.recording_hours(later.samples))
run.say(amoc.deployment_line(deployed, indent="At the stored threshold, "))

# %%
run.finish({"summary": {"place": PLACE, "sequences": int(len(data.sequences)), "interacting": int(data.sequences["label"].sum()),
                        "detected >= 2 s at the stored threshold": deployed["detected"], "false alarms per passer-by": deployed["false_alarm_share"]},
            "deployment": deployed, "anticipation": meet["records"]})
