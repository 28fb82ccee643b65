"""The 16 ROS4HRI engagement bags (``../shared/data/ros4hri_engagement``) against what the
ROS4HRI package's own test expected: our training-free engagement baseline and a trained
model, per bag and person, and how well each ranks the ENGAGED persons above the DISENGAGED
ones (report 07)."""
from __future__ import annotations

import hashlib
import math
from pathlib import Path

import joblib
import numpy as np
import pandas as pd

from .. import cores
from ..config import CACHE_DIR
from ..cache import code_key, memory
from ..evaluate.metrics import auroc
from ..models import engagement_score
from ..models.model_file import load_model
from ..online import IntentionPredictor, replay
from ..rosbag import (ROS4HRI_ENGAGEMENT_DIR, is_ros2_bag, read_ros4hri_bag,
                      ros4hri_expected_levels)

__all__ = ["ros4hri_engagement_table", "ros4hri_model_table", "ros4hri_ranking_auroc"]


def _bags_version(data_dir: Path) -> str:
    """Identity of the bags (every file's path, size and modification time) and of the code
    that reads them (:func:`intent.cache.code_key` of the table's builder)."""
    h = hashlib.sha1()
    for f in sorted(p for p in Path(data_dir).rglob("*") if p.is_file()):
        st = f.stat()
        h.update(f"{f.relative_to(data_dir)}|{st.st_size}|{st.st_mtime_ns}".encode())
    h.update(code_key(_engagement_table).encode())
    return h.hexdigest()[:16]


def ros4hri_engagement_table(data_dir=ROS4HRI_ENGAGEMENT_DIR, frame: str = "camera_link", *,
                             max_distance_m: float = 4.0, field_of_view_deg: float = 60.0,
                             cache: bool = True) -> pd.DataFrame:
    """Per bag and person: the ROS4HRI expected level beside our engagement baseline.

    Reads every bag folder of ``data_dir`` with :func:`intent.rosbag.read_ros4hri_bag` and scores every
    sample with :func:`intent.models.engagement_score` (Webb-Lemaignan visual social
    engagement, from x, y, head_yaw). Columns: ``bag, person_id, expected_level, expected``
    (from ``list_of_bags.json``; NaN/"" for a person it does not list), ``mean_score,
    max_score, final_score`` (mean over the last second), ``n_frames``, ``duration_s``,
    ``mean_distance_m``.

    Kept in the reports' disk cache (``cache``), keyed by the bags' files, the arguments and
    this code: reports 07 and 08 both show it, and the second reads what the first built (one
    builder at a time, :func:`intent.cores.building`).
    """
    data_dir = Path(data_dir).resolve()
    args = (str(data_dir), frame, float(max_distance_m), float(field_of_view_deg))
    if not cache:
        return _engagement_table(*args)
    key = _bags_version(data_dir)
    fn = memory("report-data", CACHE_DIR).cache(_engagement_table_of)
    with cores.building(CACHE_DIR / "locks", "ros4hri-" + joblib.hash((args, key))):
        return fn(*args, key)


def _engagement_table_of(data_dir: str, frame: str, max_distance_m: float,
                         field_of_view_deg: float, version: str) -> pd.DataFrame:
    """:func:`_engagement_table` of the bags' ``version`` (the disk cache's key)."""
    return _engagement_table(data_dir, frame, max_distance_m, field_of_view_deg)


def _engagement_table(data_dir, frame: str, max_distance_m: float,
                      field_of_view_deg: float) -> pd.DataFrame:
    data_dir = Path(data_dir)
    expected = ros4hri_expected_levels(data_dir).set_index(["bag", "person_id"])
    rows = []
    for bag in sorted(p for p in data_dir.iterdir() if is_ros2_bag(p)):
        df = read_ros4hri_bag(bag, frame)
        df["score"] = engagement_score(df["x"], df["y"], df["head_yaw"],
                                       max_distance_m=max_distance_m,
                                       field_of_view_rad=math.radians(field_of_view_deg))
        for tid, g in df.groupby("track_id", sort=True):
            key = (bag.name, g["person_id"].iloc[0])
            exp = expected.loc[key] if key in expected.index else None
            last = g[g["t"] >= g["t"].max() - 1.0]
            rows.append({
                "bag": bag.name, "person_id": key[1] or tid,
                "expected_level": exp["expected_level"] if exp is not None else np.nan,
                "expected": exp["expected"] if exp is not None else "",
                "mean_score": float(g["score"].mean()), "max_score": float(g["score"].max()),
                "final_score": float(last["score"].mean()), "n_frames": int(len(g)),
                "duration_s": float(g["t"].max() - g["t"].min()),
                "mean_distance_m": float(np.hypot(g["x"], g["y"]).mean()),
            })
    return pd.DataFrame(rows)


def ros4hri_model_table(model, data_dir=ROS4HRI_ENGAGEMENT_DIR, frame: str = "camera_link",
                        ) -> pd.DataFrame:
    """Per bag and person: the ROS4HRI expected level beside a TRAINED model's probabilities.

    ``model`` is a `ModelBundle` or model file. Every bag is read with
    :func:`intent.rosbag.read_ros4hri_bag` (``torso_from_head=True`` when the model's features need a torso
    yaw, since these bags hold no body frames) and replayed frame by frame through
    `intent.online.IntentionPredictor` (its sequences, its calibration). Columns: ``bag,
    person_id, expected_level, expected, mean_proba, max_proba, final_proba`` (mean over the
    last second), ``n_steps`` (model steps; 0 when the person never came within the social
    radius: then the probabilities are NaN, counted, never dropped).
    """
    bundle = model if hasattr(model, "feature_set") else load_model(model)
    data_dir = Path(data_dir)
    expected = ros4hri_expected_levels(data_dir).set_index(["bag", "person_id"])
    rows = []
    for bag in sorted(p for p in data_dir.iterdir() if is_ros2_bag(p)):
        df = read_ros4hri_bag(bag, frame, torso_from_head="torso_yaw" in bundle.needs)
        bundle.check_data(df, source=f"bag {bag.name}")
        frames, _ = replay(df, IntentionPredictor(bundle))
        for tid, g in df.groupby("track_id", sort=True):
            key = (bag.name, g["person_id"].iloc[0])
            exp = expected.loc[key] if key in expected.index else None
            f = frames[frames["track_id"].astype(str) == str(tid)]
            last = f[f["t"] >= f["t"].max() - 1.0] if len(f) else f
            rows.append({
                "bag": bag.name, "person_id": key[1] or tid,
                "expected_level": exp["expected_level"] if exp is not None else np.nan,
                "expected": exp["expected"] if exp is not None else "",
                "mean_proba": float(f["probability"].mean()) if len(f) else np.nan,
                "max_proba": float(f["probability"].max()) if len(f) else np.nan,
                "final_proba": float(last["probability"].mean()) if len(f) else np.nan,
                "n_steps": int(len(f)),
            })
    return pd.DataFrame(rows)


def ros4hri_ranking_auroc(table: pd.DataFrame, score: str = "mean_score") -> float:
    """AUROC of ``score`` ranking ENGAGED (level 3) above DISENGAGED (level 1) persons of
    :func:`ros4hri_engagement_table` (persons with another or no expected level left out)."""
    t = table[table["expected_level"].isin([1, 3])]
    return auroc((t["expected_level"] == 3).astype(int), t[score])
