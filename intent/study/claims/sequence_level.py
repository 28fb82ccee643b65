"""The claims on sequence-level results (04), the self-supervised days (05) and the robots (06)."""
from __future__ import annotations

from ...evaluate.forecasts import ANTICIPATION_CONTROLS
from .. import paper
from .base import (ABOUT_TOL, CHANCE_TOL, DISTANCE_ONLY_CONTROLS, KNEE_REL_TOL, MARGIN,
                   OPERATING_RECALL, SAMPLE_CONTROLS, SEQUENCE_CONTROLS, SSL_KNEE_MAX_RESIDUAL,
                   SSL_KNEE_MAX_SLOPE_RATIO,
                   SSL_MIN_GAIN, ClaimRow, _above_chance, _ci_text, fmt, get_at, num)


def _sequence_controls(blocks: dict | None, *, with_lstm_f1: bool = True):
    """(name, block) of the sequence-level controls present in ``blocks`` (a headline dict of
    sequence blocks by name): the LSTM on distance alone (``lstm_f1``, in the robot blocks)
    unless ``with_lstm_f1`` is False, then SEQUENCE_CONTROLS in their order, then the
    anticipation controls (training-free forecasts and the entry position: in the blocks of
    the matched before-arrival view)."""
    blocks = blocks or {}
    names = (("lstm_f1",) if with_lstm_f1 else ()) + SEQUENCE_CONTROLS + tuple(
        n for n in ANTICIPATION_CONTROLS if n not in SEQUENCE_CONTROLS)
    return [(n, blocks[n]) for n in names if isinstance(blocks.get(n), dict)]

# sequence level: 04
# ------------------------------------------------------------------------------------------

def c_sequence_auroc(heads):
    nb = "04-sequence-level"
    c = ClaimRow("6", "Sequence-level AUROC on the coffee data is well above 0.5 "
               f"({paper.PAPER_CHOICE[0].upper()} on {paper.PAPER_CHOICE[1]})", nb,
               "well above 0.5 (Fig. 4)",
               "95% bootstrap CI of the sequence AUROC above 0.5 (without a CI: above "
               f"0.5 + {CHANCE_TOL})", kind="better than chance")
    v = num(get_at(heads, nb, "sequence_auroc"))
    if v is None:
        return c.missing()
    for name, x in _sequence_controls(get_at(heads, nb, "controls")):
        cv = num(x.get("sequence_auroc"))
        if cv is not None:
            c.control(name, cv, _above_chance(cv, x.get("sequence_auroc_ci")),
                      _ci_text(cv, x.get("sequence_auroc_ci")), degenerate=x.get("degenerate"))
    ci = get_at(heads, nb, "sequence_auroc_ci")
    return c.done(v, _ci_text(v, ci), _above_chance(v, ci), ci=ci)


def _rho(th, adv):
    if not isinstance(th, list) or not isinstance(adv, list) or len(th) != len(adv):
        return None
    pairs = [(a, b) for a, b in zip(map(num, th), map(num, adv))
             if a is not None and b is not None]
    if len(pairs) < 3:
        return None
    xs, ys = [p[0] for p in pairs], [p[1] for p in pairs]
    if len(set(xs)) < 2 or len(set(ys)) < 2:
        # a constant series has no ranks: rho is undefined (NaN, as spearmanr gives it, without
        # the warning that would land in the report)
        return float("nan"), pairs
    from scipy.stats import spearmanr

    return float(spearmanr(xs, ys).statistic), pairs


def c_advance_decreases(heads):
    nb = "04-sequence-level"
    c = ClaimRow("7", "As the threshold increases, the advance detection time decreases", nb,
               "decreasing (Fig. 4)",
               "Spearman correlation between threshold and mean advance time (over true "
               "positives) is negative", kind="trend")
    got = _rho(get_at(heads, nb, "thresholds"), get_at(heads, nb, "mean_advance_s"))
    if got is None:
        return c.missing()
    for name, x in _sequence_controls(get_at(heads, nb, "controls")):
        g2 = _rho(x.get("thresholds"), x.get("mean_advance_s"))
        if g2 is not None:
            c.control(name, g2[0], g2[0] < 0, f"rho = {g2[0]:+.2f}",
                      degenerate=x.get("degenerate"))
    rho, pairs = got
    return c.done(rho, f"rho = {rho:+.2f}; advance {pairs[0][1]:.1f} s at threshold "
                  f"{pairs[0][0]:.2f} -> {pairs[-1][1]:.1f} s at {pairs[-1][0]:.2f}", rho < 0)


# ------------------------------------------------------------------------------------------
# SSL: 05
# ------------------------------------------------------------------------------------------

def _ssl_rule(days, med):
    if not isinstance(days, list) or not isinstance(med, list) or len(days) != len(med):
        return None
    m = {int(d): num(v) for d, v in zip(days, med)}
    steep, last = paper.SSL_STEEP_DAYS, max(m)
    if last <= steep or any(m.get(d) is None for d in (1, steep, last)):
        return None
    early = (m[steep] - m[1]) / (steep - 1)
    late = (m[last] - m[steep]) / (last - steep)
    ok = (m[last] - m[1] >= SSL_MIN_GAIN) and early > late
    return ok, m, early, late, last


def c_ssl(heads):
    nb = "05-ssl-days"
    steep = paper.SSL_STEEP_DAYS
    c = ClaimRow("8", "Self-supervised training improves the model over the days, steeply at "
               "first, then with reduced returns", nb,
               f"steep increase in the first {steep} days, then reduced returns (Fig. 5)",
               f"median AUROC of the last day above day 1's by at least {SSL_MIN_GAIN}, and "
               f"the mean daily gain over days 1-{steep} larger than over days {steep}-last",
               kind="trend")
    got = _ssl_rule(get_at(heads, nb, "days"), get_at(heads, nb, "median_by_day"))
    if got is None:
        return c.missing(f"needs more than {steep} days")
    for name in SAMPLE_CONTROLS:
        x = get_at(heads, nb, "controls", name) or {}
        g2 = _ssl_rule(get_at(heads, nb, "days"), x.get("median_by_day"))
        if g2 is not None:
            c.control(name, g2[1][g2[4]] - g2[1][1], g2[0],
                      f"day 1 {g2[1][1]:.3f} -> day {g2[4]} {g2[1][g2[4]]:.3f}")
    ok, m, early, late, last = got
    return c.done(m[last] - m[1], f"median day 1 {m[1]:.3f}, day {steep} {m[steep]:.3f}, day "
                  f"{last} {m[last]:.3f}; gain/day {early:+.3f} then {late:+.3f}", ok)


def hinge_knee(days, med, ntrain) -> dict | None:
    """The knee of an SSL curve: the best continuous two-segment (hinge) least-squares fit of
    the median AUROC against the training sequences over days 1..last, its breakpoint at one
    of the interior days. Returns ``day, n_train`` (the breakpoint), ``slope_before,
    slope_after`` (AUROC per 1000 sequences), ``residual_share`` (the hinge's squared error over
    a straight line's), ``gain`` (last day - day 1) -- or None with fewer than 4 days after
    day 0 or a missing number."""
    import numpy as np

    if not all(isinstance(v, list) for v in (days, med, ntrain)) or \
            not len(days) == len(med) == len(ntrain):
        return None
    pts = [(int(d), num(n), num(m)) for d, n, m in zip(days, ntrain, med) if int(d) >= 1]
    if len(pts) < 4 or any(n is None or m is None for _, n, m in pts):
        return None
    d = np.array([p[0] for p in pts])
    x = np.array([p[1] for p in pts]) / 1000.0
    y = np.array([p[2] for p in pts])
    line = np.polyfit(x, y, 1)
    sse_line = float(((np.polyval(line, x) - y) ** 2).sum())
    best = None
    for b in range(1, len(x) - 1):
        X = np.column_stack([np.ones_like(x), np.minimum(x, x[b]), np.maximum(x - x[b], 0.0)])
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        sse = float(((X @ coef - y) ** 2).sum())
        if best is None or sse < best[0]:
            best = (sse, b, coef)
    sse, b, coef = best
    return {"day": int(d[b]), "n_train": float(x[b] * 1000.0), "slope_before": float(coef[1]),
            "slope_after": float(coef[2]), "gain": float(y[-1] - y[0]),
            "residual_share": sse / sse_line if sse_line > 0 else 0.0}


def knee_rule(k: dict | None, p: float = paper.SSL_STEEP_SEQUENCES):
    """The 8b rule on :func:`hinge_knee`: the curve gains at least SSL_MIN_GAIN, rises before
    the knee, the slope after it is at most SSL_KNEE_MAX_SLOPE_RATIO of the slope before, the
    hinge leaves at most SSL_KNEE_MAX_RESIDUAL of a line's squared error (a bend, not a smooth
    curve), and the knee lies within KNEE_REL_TOL of ``p`` sequences. None without a curve."""
    if k is None:
        return None
    return (k["gain"] >= SSL_MIN_GAIN and k["slope_before"] > 0
            and k["slope_after"] <= SSL_KNEE_MAX_SLOPE_RATIO * k["slope_before"]
            and k["residual_share"] <= SSL_KNEE_MAX_RESIDUAL
            and abs(k["n_train"] - p) <= KNEE_REL_TOL * p)


def _knee_text(k: dict) -> str:
    return (f"hinge at day {k['day']} ({k['n_train']:.0f} training sequences); slope "
            f"{k['slope_before']:+.3f} then {k['slope_after']:+.3f} per 1000 sequences; the hinge "
            f"leaves {k['residual_share']:.1%} of a line's squared error; gain {k['gain']:+.3f}")


def c_ssl_knee(heads):
    nb = "05-ssl-days"
    p = paper.SSL_STEEP_SEQUENCES
    c = ClaimRow("8b", "The self-supervised curve bends at about 1500 training sequences", nb,
               f"steep increase in the first {paper.SSL_STEEP_DAYS} days (about {p} "
               "sequences) (Fig. 5)",
               f"the best two-segment fit of the median AUROC against the training sequences "
               f"(days 1..last) bends within {KNEE_REL_TOL:.0%} of {p} sequences: gain >= "
               f"{SSL_MIN_GAIN}, slope after <= {SSL_KNEE_MAX_SLOPE_RATIO:.2g} x slope before, "
               f"and the hinge leaves <= {SSL_KNEE_MAX_RESIDUAL:.0%} of a straight line's "
               "squared error (a smooth curve such as log(k) has no knee)",
               tolerance=KNEE_REL_TOL * p, paper_value=p, kind="about")
    days, med = get_at(heads, nb, "days"), get_at(heads, nb, "median_by_day")
    nt = get_at(heads, nb, "n_train_sequences")
    if not isinstance(med, list):
        return c.missing()
    for name in SAMPLE_CONTROLS:
        x = get_at(heads, nb, "controls", name) or {}
        if isinstance(x.get("median_by_day"), list):
            k2 = hinge_knee(days, x["median_by_day"], nt)
            c.control(name, None if k2 is None else k2["n_train"], bool(knee_rule(k2, p)),
                      "no curve" if k2 is None else _knee_text(k2))
    k = hinge_knee(days, med, nt)
    if k is None:
        return c.missing("needs at least 4 days after day 0")
    return c.done(k["n_train"], _knee_text(k), knee_rule(k, p))


# ------------------------------------------------------------------------------------------
# robots: 06
# ------------------------------------------------------------------------------------------

def _waiter_rule(w):
    vals = {int(k): num(v) for k, v in (w or {}).items()}
    days = [d for d in paper.WAITER_DAY_AUROC if d > 0]
    if any(vals.get(d) is None for d in days):
        return None
    ok = all(abs(vals[d] - paper.WAITER_DAY_AUROC[d]) <= ABOUT_TOL for d in days) \
        and vals[days[-1]] > vals[1]
    return ok, vals


def c_waiter(heads):
    nb = "06-robot-scenarios"
    pw = paper.WAITER_DAY_AUROC
    c = ClaimRow("9", "Waiter robot: self-supervised AUROC rises over the days to about 0.94 on "
               "day 3, every day about the paper's", nb,
               ", ".join(f"day {d}: {v:.3f}" for d, v in pw.items()),
               f"|measured - paper| <= {ABOUT_TOL} on days 1, 2 and 3, and day 3 above day 1",
               tolerance=ABOUT_TOL, paper_value=pw[3], kind="about")
    got = _waiter_rule(get_at(heads, nb, "waiter_auroc_by_day"))
    if got is None:
        return c.missing()
    for name, x in (get_at(heads, nb, "waiter_controls") or {}).items():
        g2 = _waiter_rule(x)
        if g2 is not None:
            c.control(name, g2[1][3], g2[0], ", ".join(f"day {d}: {fmt(v)}"
                                                      for d, v in sorted(g2[1].items())))
    ok, vals = got
    ci = (get_at(heads, nb, "waiter_auroc_ci_by_day") or {}).get("3")
    return c.done(vals[3], ", ".join(f"day {d}: {fmt(v)} (paper {pw.get(d, float('nan')):.3f})"
                                     for d, v in sorted(vals.items())), ok, ci=ci)


def _about(v, p):
    return None if v is None else abs(v - p) <= ABOUT_TOL


def c_transfer_auroc(heads):
    nb = "06-robot-scenarios"
    p = paper.TRANSFER_SEQUENCE_AUROC
    c = ClaimRow("10", "Waiter model transferred to the info robot: sequence AUROC about 0.99",
               nb, f"about {p}", f"|sequence AUROC - {p}| <= {ABOUT_TOL}",
               tolerance=ABOUT_TOL, paper_value=p, kind="about")
    v = num(get_at(heads, nb, "transfer_auroc"))
    if v is None:
        return c.missing()
    for name, x in _sequence_controls(get_at(heads, nb, "transfer_controls")):
        cv = num(x.get("auroc"))
        if cv is not None:
            c.control(name, cv, _about(cv, p), fmt(cv), degenerate=x.get("degenerate"))
    ci = get_at(heads, nb, "transfer_auroc_ci")
    return c.done(v, _ci_text(v, ci), _about(v, p), ci=ci)


def _recall_precision_rule(at):
    rec, pr = num((at or {}).get("tpr")), num((at or {}).get("precision"))
    if rec is None:
        return None
    return rec >= paper.TRANSFER_RECALL and pr is not None and \
        abs(pr - paper.TRANSFER_PRECISION) <= ABOUT_TOL, rec, pr


def c_transfer_recall(heads):
    nb = "06-robot-scenarios"
    p, th = paper.TRANSFER_PRECISION, paper.TRANSFER_THRESHOLD
    c = ClaimRow("11", f"Transfer: at threshold {th}, recall is 1 with a precision of about 0.90",
               nb, f"recall {paper.TRANSFER_RECALL:g}, precision about {p} at threshold {th}",
               f"at threshold {th}: recall {paper.TRANSFER_RECALL:g} and |precision - {p}| <= "
               f"{ABOUT_TOL}", tolerance=ABOUT_TOL, paper_value=p, kind="about")
    got = _recall_precision_rule(get_at(heads, nb, "transfer_at_threshold"))
    if got is None:
        return c.missing()
    for name, x in _sequence_controls(get_at(heads, nb, "transfer_controls")):
        g2 = _recall_precision_rule(x.get("at_threshold"))
        if g2 is not None:
            c.control(name, g2[2], g2[0], f"recall {g2[1]:.3f}, precision {fmt(g2[2])}",
                      degenerate=x.get("degenerate"))
    ok, rec, pr = got
    r1 = get_at(heads, nb, "transfer_sequence", "lstm_f5", "recall1") or {}
    beside = "" if num(r1.get("threshold")) is None else (
        f"; not deciding: at {num(r1['threshold']):.3f}, the highest threshold with recall 1 "
        f"(the paper's recall; the 0.86 depends on the calibration), precision "
        f"{fmt(num(r1.get('precision')))}, advance {fmt(num(r1.get('advance_time_s')), 2)} s")
    return c.done(pr, f"recall {rec:.3f}, precision {fmt(pr)} at {th}" + (
        "" if pr is not None else " (no sequence crosses the threshold)") + beside, ok)


def c_transfer_advance(heads):
    nb = "06-robot-scenarios"
    p, th = paper.TRANSFER_MIN_ADVANCE_S, paper.TRANSFER_THRESHOLD
    c = ClaimRow("12", "Transfer: the interaction is detected more than 3 s in advance", nb,
               f"> {p:g} s at threshold {th}",
               f"mean advance time over true positives at threshold {th} above {p:g} s",
               paper_value=p, kind="better than")
    key = _advance_key(heads, nb)
    adv = num((get_at(heads, nb, "transfer_at_threshold") or {}).get(key))
    if adv is None:
        return c.missing()
    for name, x in _sequence_controls(get_at(heads, nb, "transfer_controls")):
        a2 = num((x.get("at_threshold") or {}).get(key))
        c.control(name, a2, None if a2 is None else a2 > p, f"{fmt(a2, 2)} s",
                  degenerate=x.get("degenerate"))
    at = get_at(heads, nb, "transfer_at_threshold") or {}
    return c.done(adv, f"{adv:.2f} s; {fmt(num(at.get('advance_before_entry_s')), 2)} s before "
                  f"entering 1 m ({fmt(num(at.get('share_before_entry')), 2)} of true positives "
                  "decided before)", adv > p)


def _advance_key(heads, nb) -> str:
    """The advance a rule reads: to the interaction (the paper's), or on the anticipation view
    (a headline marked ``view: anticipation``) to the person's arrival within 1 m."""
    return "advance_before_entry_s" if get_at(heads, nb, "view") == "anticipation" \
        else "advance_time_s"


def _distance_rule(s_auc, dist_aucs):
    d = [x for x in dist_aucs if x is not None]
    if s_auc is None or not d:
        return None
    return s_auc - max(d) >= MARGIN, s_auc - max(d)


def _c_distance_not_enough(heads, cid, where, key):
    nb = "06-robot-scenarios"
    c = ClaimRow(cid, f"{where}: distance-only features are not sufficient (sequence level)", nb,
               "the use of only distance-based features would not be sufficient (sec. 4.2)",
               f"sequence AUROC of LSTM f5 above the best distance-only score (LSTM f1, and the "
               f"rules {', '.join(DISTANCE_ONLY_CONTROLS)}) by at least {MARGIN}",
               tolerance=MARGIN, kind="needs more than distance")
    block = get_at(heads, nb, key) or {}
    f5 = num((block.get("lstm_f5") or block.get("model") or {}).get("auroc"))
    names = ("lstm_f1", *DISTANCE_ONLY_CONTROLS)
    dist = {n: num((block.get(n) or {}).get("auroc")) for n in names}
    refused = {n: (block.get(n) or {}).get("degenerate") for n in DISTANCE_ONLY_CONTROLS}
    for n, why in refused.items():
        if why:
            c.control(f"{n} (a distance-only score)", dist[n], None, degenerate=why)
    usable = [v for n, v in dist.items() if not refused.get(n)]
    got = _distance_rule(f5, usable)
    if got is None:
        return c.missing()
    for name in ("random", "elapsed"):
        x = block.get(name) or {}
        cv = num(x.get("auroc"))
        g2 = _distance_rule(cv, usable)
        if g2 is not None:
            c.control(f"{name} in place of LSTM f5", cv, g2[0], f"{fmt(cv)} ({g2[1]:+.3f})",
                      degenerate=x.get("degenerate"))
    adv = {n: num(((block.get(n) or {}).get("operating") or {}).get("advance_time_s"))
           for n in ("lstm_f5", "lstm_f1")}
    return c.done(got[1], f"LSTM f5 {f5:.3f}; " + "; ".join(
        f"{n.replace('_', ' ')} {fmt(v)}" for n, v in dist.items() if n in block) +
        f"; advance at the operating threshold: f5 {fmt(adv['lstm_f5'], 2)} s, f1 "
        f"{fmt(adv['lstm_f1'], 2)} s", got[0])


def c_waiter_distance(heads):
    return _c_distance_not_enough(heads, "16a", "Waiter robot", "waiter_sequence")


def c_info_distance(heads):
    return _c_distance_not_enough(heads, "16b", "Info robot (transfer)", "transfer_sequence")


def c_advance_everywhere(heads):
    c = ClaimRow("17", "The advance detection time is more than 3 s in every scenario at its "
               "operating threshold", "04-sequence-level",
               "advance of more than 3 s (abstract, sec. 4.3)",
               f"mean advance over true positives above {paper.HEADLINE_MIN_ADVANCE_S:g} s in "
               f"coffee, waiter and info, each at its operating threshold (the highest with "
               f"sequence recall >= {OPERATING_RECALL})", paper_value=paper.HEADLINE_MIN_ADVANCE_S,
               kind="better than")
    srcs = {"coffee": get_at(heads, "04-sequence-level", "operating"),
            "waiter": get_at(heads, "06-robot-scenarios", "waiter_sequence", "lstm_f5", "operating"),
            "info": get_at(heads, "06-robot-scenarios", "transfer_operating")}
    key = _advance_key(heads, "04-sequence-level")
    adv = {k: num((v or {}).get(key)) for k, v in srcs.items()}
    if any(v is None for v in adv.values()):
        return c.missing("needs the coffee, waiter and info sequence-level results")
    where = {"coffee": ("04-sequence-level", "controls"),
             "waiter": ("06-robot-scenarios", "waiter_sequence"),
             "info": ("06-robot-scenarios", "transfer_controls")}
    for name in SEQUENCE_CONTROLS:
        blocks = {k: get_at(heads, nb_, key, name) or {} for k, (nb_, key) in where.items()}
        cadv = {k: num((b.get("operating") or {}).get(key)) for k, b in blocks.items()}
        if all(v is not None for v in cadv.values()):
            why = "; ".join(f"{k}: {b['degenerate']}" for k, b in blocks.items()
                            if b.get("degenerate"))
            c.control(name, min(cadv.values()),
                      all(v > paper.HEADLINE_MIN_ADVANCE_S for v in cadv.values()),
                      ", ".join(f"{k} {v:.2f} s" for k, v in cadv.items()),
                      degenerate=why or None)
    ent = {k: num((v or {}).get("advance_before_entry_s")) for k, v in srcs.items()}
    # the most a scenario allows: the mean advance at the lowest threshold (every sequence
    # decided at its first sample); where it is <= 3 s no model can reach 3 s there
    curves = {"coffee": get_at(heads, "04-sequence-level"),
              "waiter": get_at(heads, "06-robot-scenarios", "waiter_sequence", "lstm_f5"),
              "info": get_at(heads, "06-robot-scenarios", "transfer_sequence", "lstm_f5")}
    reach = {k: num(((v or {}).get("mean_advance_s") or [None])[0]) for k, v in curves.items()}

    def part(k):
        r = reach[k]
        cap = "" if r is None else (f", at most {r:.2f} s at threshold 0" + (
            f": this scenario cannot reach {paper.HEADLINE_MIN_ADVANCE_S:g} s at all (its "
            "sequences begin too close to the interaction)"
            if r <= paper.HEADLINE_MIN_ADVANCE_S else ""))
        return f"{k} {adv[k]:.2f} s ({fmt(ent[k], 2)} s before entering 1 m{cap})"

    return c.done(min(adv.values()), "; ".join(part(k) for k in adv),
                  all(v > paper.HEADLINE_MIN_ADVANCE_S for v in adv.values()))
