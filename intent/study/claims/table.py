"""The claims table: the claims checked on a run (:data:`CLAIMS`), those that need positions
only (:data:`REAL_CLAIMS`, for recordings), the side-by-side of both, and every number of the
paper against this run's."""
from __future__ import annotations

from typing import Any

from .. import paper
from .base import VERDICTS, ClaimRow, ci_pair, get_at, num
from .sample import (c_static_distance_chance, c_static_distance_chance_positions,
                     c_position_adds_lstm, c_position_adds_every_model, c_richer_features_per_bin,
                     c_richer_features_mean, c_lstm_f1, c_close_harder, c_pooled, c_table2_cells,
                     c_velocity, c_lstm_far, c_labels)
from .sequence_level import (c_sequence_auroc, c_advance_decreases, c_ssl, c_ssl_knee, c_waiter,
                       c_transfer_auroc, c_transfer_recall, c_transfer_advance, c_waiter_distance,
                       c_info_distance, c_advance_everywhere)
from .ahead import c_coffee_ahead, c_waiter_ahead, c_info_ahead


CLAIMS = (c_static_distance_chance, c_richer_features_per_bin, c_richer_features_mean,
          c_lstm_f1, c_close_harder, c_pooled, c_table2_cells, c_sequence_auroc,
          c_advance_decreases, c_ssl, c_ssl_knee, c_waiter, c_transfer_auroc,
          c_transfer_recall, c_transfer_advance, c_velocity, c_lstm_far, c_labels,
          c_waiter_distance, c_info_distance, c_advance_everywhere, c_coffee_ahead,
          c_waiter_ahead, c_info_ahead)


#: The paper's position-only claims, for recordings of real people without orientation
#: (intent.study.realdata): the same rules and controls as the simulated study, claim 1 with f3 as
#: its positive control, and "(x, y) adds to distance" (18a, 18b).
REAL_CLAIMS = (c_static_distance_chance_positions, c_lstm_f1, c_position_adds_lstm,
               c_position_adds_every_model, c_advance_decreases, c_ssl)


#: the key of each notebook's headline that holds its numbers on the anticipation view, shaped
#: like the headline itself (intent.evaluate.anticipation: only samples before arrival within 1 m)
ANTICIPATION_KEY = "anticipation_view"
#: claims with no reading on the anticipation view, and why
NO_ANTICIPATION: dict[str, str] = {
    "4": "it compares the bins below 1 m with the far bins, and before arrival the bins below 1 m "
         "are empty",
    "5b": "it compares our intervals with the paper's Table 2, whose values are of the paper's "
          "protocol",
    "15": "the self-labels are the same on both views: the view changes what is scored, not the "
          "labels",
    "11": "its precision before arrival needs the alarms a robot raises on passers-by as they "
          "walk by, which the view cut at arrival - h drops; as a robot meets people the "
          "question is claim 19c's (the share detected at 10 % false alarms per passer-by)",
    "12": "its advance before arrival is read as a robot meets people by claim 19c (detected at "
          "least 3 s before arrival, against false alarms per passer-by)",
    "17": "its advance before arrival in every scenario is read as a robot meets people by "
          "claims 19a, 19b and 19c",
}
#: the fields of a claim's row that its anticipation reading repeats
ANTICIPATION_FIELDS = ("measured", "measured_text", "ci", "difference", "paper_in_ci", "rule",
                       "controls", "refused_controls", "verdict", "holds", "why")


def anticipation_headlines(headlines: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each notebook's headline on the anticipation view (its :data:`ANTICIPATION_KEY` block);
    notebooks without one are left out, so the claims that read them are not available."""
    return {nb: h[ANTICIPATION_KEY] for nb, h in (headlines or {}).items()
            if isinstance(h, dict) and isinstance(h.get(ANTICIPATION_KEY), dict)}


def _judge(fn, headlines) -> dict:
    try:
        return fn(headlines)
    except Exception as e:  # a malformed headline must not hide the other claims
        return ClaimRow("?", fn.__name__, "", "", "").done(
            None, f"error: {type(e).__name__}: {e}", None, why="error")


def _anticipation_reading(fn, row: dict, view: dict) -> tuple[dict | None, str]:
    cid = str(row["id"])
    if cid in NO_ANTICIPATION:
        return None, NO_ANTICIPATION[cid]
    if getattr(fn, "on_anticipation_view", False):
        return None, "the claim is defined on the anticipation view: its verdict is that reading"
    nb = row.get("notebook") or ""
    if nb not in view:
        return None, f"{nb or 'its notebook'} wrote no reading on the anticipation view"
    a = _judge(fn, view)
    out = {k: a.get(k) for k in ANTICIPATION_FIELDS}
    out["zero_by_construction"] = list(view[nb].get("zero_by_construction") or [])
    return out, ""


def evaluate_claims(headlines: dict[str, dict[str, Any]], claims=CLAIMS, *,
                    anticipation: bool = True) -> list[dict]:
    """``headlines``: notebook name -> its headline dict. Returns one row per claim of
    ``claims`` (default :data:`CLAIMS`; the fields of ``reports/claims.json``). With
    ``anticipation`` each row gains ``anticipation``: the same rule on the notebooks' readings
    before arrival (:func:`anticipation_headlines`; the fields of :data:`ANTICIPATION_FIELDS`
    and ``zero_by_construction``, the presence controls that are zero there and so not
    counted), or None and ``anticipation_why``."""
    view = anticipation_headlines(headlines) if anticipation else {}
    out = []
    for fn in claims:
        row = _judge(fn, headlines)
        if anticipation:
            row["anticipation"], row["anticipation_why"] = _anticipation_reading(fn, row, view)
        out.append(row)
    return out


def side_by_side(simulated: dict[str, dict], real: dict[str, dict[str, dict]]) -> list[dict]:
    """The position-only claims (:data:`REAL_CLAIMS`) on each real place beside the same
    claims on the simulated study.

    ``simulated``: notebook name -> headline of the simulated run (may be empty); ``real``:
    place name -> its headlines shaped like the simulated notebooks' (keys
    ``"03-per-bin-auroc"``, ``"04-sequence-level"``, ``"05-ssl-days"``; see
    :func:`intent.study.realdata.claims_headlines`). On the simulated side claim 1 keeps its f5
    positive control, as in the simulated table. Returns one row per claim: ``id, claim, rule,
    simulated`` (its row) and ``places`` (place -> its row); every row carries its reading on
    the anticipation view (``anticipation``, see :func:`evaluate_claims`).
    """
    sim_fns = [c_static_distance_chance if fn is c_static_distance_chance_positions else fn
               for fn in REAL_CLAIMS]
    sim = evaluate_claims(simulated, sim_fns)
    per_place = {name: evaluate_claims(h, REAL_CLAIMS) for name, h in real.items()}
    rows = []
    for i, s_row in enumerate(sim):
        places = {name: r[i] for name, r in per_place.items()}
        first = next(iter(places.values()), s_row)
        rows.append({"id": first["id"], "claim": first["claim"], "rule": first["rule"],
                     "simulated": s_row, "places": places})
    return rows


def verdict_counts(rows: list[dict], *, anticipation: bool = False) -> dict[str, int]:
    """Number of claims per verdict, in the order of :data:`VERDICTS`; with ``anticipation``
    the verdicts of their anticipation readings (claims without one counted as "none")."""
    if not anticipation:
        return {v: sum(r.get("verdict") == v for r in rows) for v in VERDICTS}
    got = [(r.get("anticipation") or {}).get("verdict", "none") for r in rows]
    return {v: got.count(v) for v in (*VERDICTS, "none")}


def paper_numbers(headlines: dict[str, dict[str, Any]]) -> list[dict]:
    """Every number the paper gives that this run measured with an interval: the 24 Table 2
    cells, the waiter days and the transfer AUROC. One row each: ``what, paper, measured, ci,
    difference, inside``."""
    rows = []

    def add(what, p, v, ci):
        v, ci = num(v), ci_pair(ci)
        rows.append({"what": what, "paper": p, "measured": v, "ci": ci,
                     "difference": None if v is None else v - p,
                     "inside": None if ci is None else bool(ci[0] <= p <= ci[1])})

    pa = get_at(headlines, "02-feature-ablation", "pooled_auroc") or {}
    pci = get_at(headlines, "02-feature-ablation", "pooled_auroc_ci") or {}
    for m in paper.PAPER_MODELS:
        for f in paper.PAPER_FEATURE_SETS:
            add(f"Table 2 {paper.MODEL_LABELS[m]} {f}", paper.TABLE2_POOLED_AUROC[m][f],
                (pa.get(m) or {}).get(f), (pci.get(m) or {}).get(f))
    w = get_at(headlines, "06-robot-scenarios", "waiter_auroc_by_day") or {}
    wci = get_at(headlines, "06-robot-scenarios", "waiter_auroc_ci_by_day") or {}
    for d, p in paper.WAITER_DAY_AUROC.items():
        if d > 0:
            add(f"waiter day {d} AUROC", p, w.get(str(d), w.get(d)), wci.get(str(d)))
    add("transfer sequence AUROC", paper.TRANSFER_SEQUENCE_AUROC,
        get_at(headlines, "06-robot-scenarios", "transfer_auroc"),
        get_at(headlines, "06-robot-scenarios", "transfer_auroc_ci"))
    return [r for r in rows if r["measured"] is not None]





#: Why a claim fails or is not informative on the default simulated run, as far as it is known
#: (written per claim after reading the numbers; the numbers themselves are always computed).
EXPLANATIONS: dict[str, str] = {
    "1": "Within a bin the distance still varies (bins span 0.25-0.75 m, the last is open), and "
         "in the simulator the people who will interact are on average closer within a bin than "
         "those who will not, so f1 keeps some signal; the paper's world had less of this "
         "gradient, or its bins were balanced for it.",
    "2": "Per bin, the linear model (LC) cannot turn position and orientation into a better score "
         "at every distance (its f4-f6 fall below f1/f3 in some bins, mostly the closest ones); "
         "every cell must be ahead by the margin (0.05) that every 'better than' claim uses.",
    "2b": "Every cell must be ahead by the margin (0.05) that every 'better than' claim uses: "
          "the linear model (LC) gains little from position and orientation over distance "
          "alone, so its weakest cell falls short of it.",
    "3": "The rule compares the LSTM on f1 with the best static model on f1, so only its "
         "history can make the difference; a control that beats the static models by as much "
         "(time since the sequence began, or the time spent within 1 m so far, which knows the "
         "stay) makes it not informative.",
    "4": "Time since the sequence began alone also scores higher far away than close by, so the "
         "near/far gap is partly a matter of who is where when, not of the features.",
    "5": "The simulated world is harder at the sample level than the paper's recordings, or "
         "easier; the paper's own Table 2 spans 0.84-0.94 over these cells, so a threshold of 0.9 "
         "on the median is a narrow target.",
    "5b": "Our intervals are narrow (thousands of sequences, persons resampled) and the simulator "
          "is not the paper's world: a cell-by-cell match is not expected; the differences are "
          "listed below.",
    "6": "The sequence score is the maximum over a sequence; when interacting and passing "
         "sequences differ in length, random scores reach a sequence AUROC above 0.5 too, so "
         "'well above 0.5' says nothing by itself; and on the paper's coffee protocol the "
         "interaction is the end of a 5 s stay within 1 m, so the closest approach and the time "
         "spent within 1 m so far rank the sequences almost perfectly without learning anything.",
    "7": "A later first crossing for a higher threshold makes the mean advance fall for any "
         "score, random scores included: the claim is close to a tautology.",
    "8": "Depends on the day-to-day learning curve of the LSTM; see report 05 for the medians "
         "and the controls' flat curves.",
    "8b": "The knee is the breakpoint of the best two-segment fit of the median curve; a curve "
          "that rises smoothly with diminishing returns (as log(k) does) is not bent anywhere in "
          "particular: the two segments leave more than 5% of a straight line's squared error, "
          "and such a curve has no knee at 1500 sequences or elsewhere.",
    "9": "Where an LSTM on distance alone reaches the paper's waiter days too, the simulated "
         "waiter scenario is solvable from distance; the paper says it is not. Where the day "
         "values differ, the waiter simulator's difficulty is the cause to look at first "
         "(WaiterWorld: difficult passers, take distance).",
    "10": "If distance alone (LSTM f1, closest approach, the time spent within 1 m or standing "
          "still there so far) ranks the info sequences as well, the simulated info robot is "
          "separable by how close people come and whether they stop there; the paper's claim "
          "that orientation and gaze carry the transfer cannot be tested on such data.",
    "11": "Precision at the paper's threshold depends on the calibration of the waiter model on "
          "the info data: the same threshold does not mean the same probability in two "
          "scenarios (see the reliability diagrams of reports 04 and 06).",
    "12": "Random scores cross any threshold early in long sequences, so their mean advance over "
          "true positives is large too: advance alone, without precision, is not evidence; see "
          "the advance before entering 1 m.",
    "13": "'Does not benefit' is tested as an equivalence within +/-0.02 AUROC; here the LSTM's "
          "f6 - f5 interval lies above the margin, a gain from the velocity; candidate causes: "
          "the 10 Hz resampling and the causal low-pass velocity (the network would have to learn "
          "the same filter from positions), and a training budget that may leave it short of "
          "inferring velocity.",
    "14": "Another model scores higher than the LSTM in the far bins in this simulator (see the "
          "measured values); the paper's ranking there is not reproduced.",
    "15": "Coffee self-labels: people who linger near the machine without using it (minglers, "
          "chatters, companions) and track fragments after a real use are labelled positive "
          "(simulator: CoffeeWorld.mingle_d, chat_min_d, companion_d, TrackerNoise switches).",
    "16a": "The waiter simulator's passers and takers differ in how close they come: distance "
           "alone separates them (WaiterWorld.take_d, the difficult passers' distance).",
    "16b": "As 16a, for the info robot's corridor (InfoWorld): the simulated touchers stop in "
           "front of the robot before they touch it and the passers do not, so the time standing "
           "still within 1 m so far, a distance-only rule, ranks them as well as the model.",
    "17": "With the distance heuristic the interaction is the end of a 5 s stay within 1 m, so "
          "coffee advances include that stay; in the robot scenarios the operating threshold "
          "(recall >= 0.95) is reached late when positives are few. Random scores cross early "
          "and have large advances, so advance is only meaningful beside precision.",
}
