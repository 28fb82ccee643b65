"""What each real place is, beside what the protocol measures on it (report 08): how its count
depends on the exact point, which part of its social circle the camera sees and how people
enter it, the recording's time base, and what that does to the result; what transfers between
places; and the real robot's bags (ROS4HRI) beside the places, so every real result sits on
one page. The studies come from :func:`intent.study.realdata.study_places`."""
from __future__ import annotations


import numpy as np
import pandas as pd

from .. import evaluate as ev
from .. import places as _places
from ..progress import quiet_log
from .run import run_headlines

#: the neighbour distances of the point's count table (m): an inner ring and an outer one
NEIGHBOUR_STEPS_M = (0.25, 0.5)
#: quick mode: the outer ring only (each neighbour reloads the whole recording)
QUICK_NEIGHBOUR_STEPS_M = (0.5,)
#: random scores drawn for the range a random ranking of the bags reaches by accident
N_RANDOM_DRAWS = 1000


def _empty(studies) -> pd.DataFrame | None:
    if studies:
        return None
    return pd.DataFrame({"note": ["no place studied (recordings absent or no place with "
                                  f"{_places.MIN_POSITIVES} positive sequences)"]})


def neighbours_table(studies, steps_m=None, *, quick: bool = False) -> pd.DataFrame:
    """Per place: how it was chosen, its positives at the point and the least / median /
    most at the 8 neighbours ``steps_m`` (m) away (:func:`intent.places.neighbour_counts`;
    default :data:`NEIGHBOUR_STEPS_M`, in ``quick`` mode :data:`QUICK_NEIGHBOUR_STEPS_M`)."""
    empty = _empty(studies)
    if empty is not None:
        return empty
    if steps_m is None:
        steps_m = QUICK_NEIGHBOUR_STEPS_M if quick else NEIGHBOUR_STEPS_M
    rows = {}
    for name, s in studies.items():
        place = s.info["place"]
        nb = _places.neighbour_counts(place, steps_m)
        chosen = getattr(place, "chosen_by", "") or next(
            (p.chosen_by for p in getattr(place, "parts", ()) if p.chosen_by), "")
        row = {"chosen by": chosen or "by hand, from the scene",
               "positives at the point": int(nb.loc[nb["step_m"] == 0, "positives"].iloc[0])}
        for r in steps_m:
            v = nb.loc[nb["step_m"] == r, "positives"]
            row[f"{r:g} m away: least / median / most"] = \
                f"{int(v.min())} / {v.median():g} / {int(v.max())}"
        rows[name] = row
    return pd.DataFrame(rows).T


def visibility_table(studies) -> pd.DataFrame:
    """Per recording of each place: the share of the social circle (area, edge) and of the
    interaction circle the camera sees (:func:`intent.places.visible_share`)."""
    empty = _empty(studies)
    if empty is not None:
        return empty
    return pd.concat({name: _places.visible_share(s.info["place"]).round(3)
                      for name, s in studies.items()}, names=["place", "part"])


def entries_table(studies) -> pd.DataFrame:
    """Per place and label: how the sequences enter the social circle (the edge, seen;
    the image border; already there at the recording's start; a track begun inside)."""
    empty = _empty(studies)
    if empty is not None:
        return empty
    out = {}
    for name, s in studies.items():
        e = s.entries.assign(label=s.entries["label"].map({1: "positive", 0: "negative"}))
        out[name] = pd.crosstab(e["entry"], e["label"])
    return pd.concat(out, names=["place", "entry"]).fillna(0).astype(int)


def time_base_table(studies) -> pd.DataFrame:
    """Per recording of each place: the annotation interval, the walking speed of moving
    people (a clock off by a factor shows as a speed off by it) and the short tracks
    (:func:`intent.places.recording_quirks`)."""
    empty = _empty(studies)
    if empty is not None:
        return empty
    return pd.concat({name: _places.recording_quirks(s.info["place"]).round(3)
                      for name, s in studies.items()}, names=["place", "part"])


def _sequence_auroc(pred: pd.DataFrame, sequences: pd.DataFrame, keep) -> tuple[float, int, int]:
    p = pred[pred["sequence_id"].isin(keep)]
    tab = ev.sequence_table(p, sequences)
    return (ev.auroc(tab["label"], tab["max_proba"]), int(tab["label"].sum()),
            int((tab["label"] == 0).sum()))


def entry_sensitivity(studies) -> pd.DataFrame:
    """What the unobserved entries do to the result: the sequence AUROC of the LSTM on f3 (its
    out-of-fold predictions, no refit), on the paper's protocol and before arrival within 1 m,
    over every sequence and over those whose entry into the social circle was seen (first
    sample at its edge). A large gap means the result leans on people who appear inside."""
    empty = _empty(studies)
    if empty is not None:
        return empty
    rows = {}
    for name, s in studies.items():
        seqs = s.data.labelled.sequences
        ent = s.entries.set_index("sequence_id")["entry"]
        view, _ = ev.anticipation_view(s.sequence_pred, seqs)
        for subset, keep in (("every sequence", ent.index), ("entry seen", ent.index[ent == "edge"])):
            a, npos, nneg = _sequence_auroc(s.sequence_pred, seqs, keep)
            av, vpos, vneg = _sequence_auroc(view, seqs, keep)
            rows[(name, subset)] = {"sequences (pos)": f"{npos + nneg} ({npos})",
                                    "sequence AUROC": round(a, 3),
                                    "before arrival: sequences (pos)": f"{vpos + vneg} ({vpos})",
                                    "before arrival: sequence AUROC": round(av, 3)}
    out = pd.DataFrame(rows).T
    out.index.names = ["place", "sequences"]
    return out


def transfer_summary(tr: dict) -> str:
    """One sentence on what transfers between places: the pairs where the LSTM on f3 trained on
    one place ranks the other's sequences above every sequence-level control (its interval's
    lower bound above each control's AUROC), on the paper's protocol and before arrival."""
    if not tr:
        return "No transfer was computed (fewer than two studied places)."
    said = []
    for view in ("paper", "anticipation"):
        won = []
        for pair, block in tr.items():
            m = block.get("lstm_f3") or {}
            m = m if view == "paper" else (m.get("anticipation_view") or {})
            ci = m.get("auroc_ci")
            rivals = [(b if view == "paper" else (b.get("anticipation_view") or {})).get("auroc")
                      for n, b in block.items() if n in ev.SEQUENCE_CONTROLS]
            rivals = [r for r in rivals if r is not None and np.isfinite(r)]
            if ci and rivals and ci[0] > max(rivals):
                won.append(pair)
        where = ("on the paper's protocol" if view == "paper"
                 else "before arrival within 1 m")
        said.append(f"{where}, {len(won)} of {len(tr)} ordered pairs"
                    + (f" ({'; '.join(won)})" if won else ""))
    return ("The LSTM on f3 trained on one place ranks another place's sequences above every "
            "sequence-level control (the lower bound of its 95% interval above each control's "
            f"AUROC) {said[0]}, and {said[1]}.")


def ros4hri_table(run=None, seed: int = 0) -> pd.DataFrame:
    """The real robot's recordings (ROS4HRI engagement bags, head yaw and distance, no body
    frames) on the same page: the AUROC of ranking the ENGAGED persons above the DISENGAGED
    ones by the engagement baseline (mean score over the recording), beside the controls a
    ranking could pass by accident: distance alone (the closer on average, the more engaged)
    and random scores (one seeded draw, and the 2.5-97.5% range of ``N_RANDOM_DRAWS`` draws);
    and the model trained on the simulated information robot, read from report 07 of this
    run when it ran (``run``: its :class:`intent.study.Run`)."""
    from ..rosbag import ROS4HRI_ENGAGEMENT_DIR
    from .ros4hri import ros4hri_engagement_table, ros4hri_ranking_auroc

    if not ROS4HRI_ENGAGEMENT_DIR.exists():
        return pd.DataFrame({"note": [f"the ROS4HRI bags are absent ({ROS4HRI_ENGAGEMENT_DIR})"]})
    with quiet_log():                    # the two-person bags' tf: said in report 07
        tab = ros4hri_engagement_table()
    t = tab[tab["expected_level"].isin([1, 3])].copy()
    n_eng, n_dis = int((t["expected_level"] == 3).sum()), int((t["expected_level"] == 1).sum())
    rng = np.random.default_rng(seed)
    y = (t["expected_level"] == 3).astype(int).to_numpy()
    draws = np.array([ev.auroc(y, rng.random(len(t))) for _ in range(N_RANDOM_DRAWS)])
    rows = {"engagement baseline (mean score)": ros4hri_ranking_auroc(tab, "mean_score"),
            "control: distance alone (closer = engaged)": ros4hri_ranking_auroc(
                tab.assign(closeness=-tab["mean_distance_m"]), "closeness"),
            "control: random scores (seed)": float(draws[0]),
            "control: random scores, 2.5-97.5% of draws":
                f"{np.quantile(draws, 0.025):.3f}-{np.quantile(draws, 0.975):.3f}"}
    h07 = (run_headlines(run).get("07-deployment") or {}) if run is not None else {}
    for k, v in (h07.get("ros4hri_auroc") or {}).items():
        if not k.startswith("engagement"):
            rows[f"{k} (report 07)"] = v
    return pd.Series(rows, name=f"AUROC, {n_eng} ENGAGED above {n_dis} DISENGAGED persons"
                     ).to_frame()


__all__ = ["NEIGHBOUR_STEPS_M", "neighbours_table", "visibility_table", "entries_table",
           "time_base_table", "entry_sensitivity", "transfer_summary", "ros4hri_table"]
