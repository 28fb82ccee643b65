"""The claims on sequence-level results (04), the self-supervised days (05) and the robots (06)."""
from __future__ import annotations

from .. import paper
from .base import (ABOUT_TOL, CHANCE_TOL, KNEE_REL_TOL, MARGIN, OPERATING_RECALL, SSL_KNEE_SHARE,
                   SSL_MIN_GAIN, _Claim, _above_chance, _ci_text, _f, _get, _num)

# sequence level: 04
# ------------------------------------------------------------------------------------------

def c_sequence_auroc(heads):
    nb = "04-sequence-level"
    c = _Claim("6", "Sequence-level AUROC on the coffee data is well above 0.5 "
               f"({paper.PAPER_CHOICE[0].upper()} on {paper.PAPER_CHOICE[1]})", nb,
               "well above 0.5 (Fig. 4)",
               "95% bootstrap CI of the sequence AUROC above 0.5 (without a CI: above "
               f"0.5 + {CHANCE_TOL})", kind="better than chance")
    v = _num(_get(heads, nb, "sequence_auroc"))
    if v is None:
        return c.missing()
    for name in ("random", "time_since_start"):
        x = _get(heads, nb, "controls", name) or {}
        cv = _num(x.get("sequence_auroc"))
        if cv is not None:
            c.control(name, cv, _above_chance(cv, x.get("sequence_auroc_ci")),
                      _ci_text(cv, x.get("sequence_auroc_ci")))
    ci = _get(heads, nb, "sequence_auroc_ci")
    return c.done(v, _ci_text(v, ci), _above_chance(v, ci), ci=ci)


def _rho(th, adv):
    if not isinstance(th, list) or not isinstance(adv, list) or len(th) != len(adv):
        return None
    pairs = [(a, b) for a, b in zip(map(_num, th), map(_num, adv))
             if a is not None and b is not None]
    if len(pairs) < 3:
        return None
    from scipy.stats import spearmanr

    return float(spearmanr([p[0] for p in pairs], [p[1] for p in pairs]).statistic), pairs


def c_advance_decreases(heads):
    nb = "04-sequence-level"
    c = _Claim("7", "As the threshold increases, the advance detection time decreases", nb,
               "decreasing (Fig. 4)",
               "Spearman correlation between threshold and mean advance time (over true "
               "positives) is negative", kind="trend")
    got = _rho(_get(heads, nb, "thresholds"), _get(heads, nb, "mean_advance_s"))
    if got is None:
        return c.missing()
    for name in ("random", "time_since_start"):
        x = _get(heads, nb, "controls", name) or {}
        g2 = _rho(x.get("thresholds"), x.get("mean_advance_s"))
        if g2 is not None:
            c.control(name, g2[0], g2[0] < 0, f"rho = {g2[0]:+.2f}")
    rho, pairs = got
    return c.done(rho, f"rho = {rho:+.2f}; advance {pairs[0][1]:.1f} s at threshold "
                  f"{pairs[0][0]:.2f} -> {pairs[-1][1]:.1f} s at {pairs[-1][0]:.2f}", rho < 0)


# ------------------------------------------------------------------------------------------
# SSL: 05
# ------------------------------------------------------------------------------------------

def _ssl_rule(days, med):
    if not isinstance(days, list) or not isinstance(med, list) or len(days) != len(med):
        return None
    m = {int(d): _num(v) for d, v in zip(days, med)}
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
    c = _Claim("8", "Self-supervised training improves the model over the days, steeply at "
               "first, then with reduced returns", nb,
               f"steep increase in the first {steep} days, then reduced returns (Fig. 5)",
               f"median AUROC of the last day above day 1's by at least {SSL_MIN_GAIN}, and "
               f"the mean daily gain over days 1-{steep} larger than over days {steep}-last",
               kind="trend")
    got = _ssl_rule(_get(heads, nb, "days"), _get(heads, nb, "median_by_day"))
    if got is None:
        return c.missing(f"needs more than {steep} days")
    for name in ("random", "time_since_start"):
        x = _get(heads, nb, "controls", name) or {}
        g2 = _ssl_rule(_get(heads, nb, "days"), x.get("median_by_day"))
        if g2 is not None:
            c.control(name, g2[1][g2[4]] - g2[1][1], g2[0],
                      f"day 1 {g2[1][1]:.3f} -> day {g2[4]} {g2[1][g2[4]]:.3f}")
    ok, m, early, late, last = got
    return c.done(m[last] - m[1], f"median day 1 {m[1]:.3f}, day {steep} {m[steep]:.3f}, day "
                  f"{last} {m[last]:.3f}; gain/day {early:+.3f} then {late:+.3f}", ok)


def _knee(days, med, ntrain):
    if not all(isinstance(v, list) for v in (days, med, ntrain)) or len(med) < 3:
        return None
    m = [_num(v) for v in med]
    if None in m[1:]:
        return None
    gain = m[-1] - m[1]
    if gain < SSL_MIN_GAIN:
        return None
    for k in range(1, len(m)):
        if m[k] >= m[1] + SSL_KNEE_SHARE * gain:
            return int(days[k]), _num(ntrain[k])
    return None


def c_ssl_knee(heads):
    nb = "05-ssl-days"
    p = paper.SSL_STEEP_SEQUENCES
    c = _Claim("8b", "The self-supervised curve bends at about 1500 training sequences", nb,
               f"steep increase in the first {paper.SSL_STEEP_DAYS} days (about {p} "
               "sequences) (Fig. 5)",
               f"training sequences at the first day whose median reaches "
               f"{SSL_KNEE_SHARE:.0%} of the total gain, within {KNEE_REL_TOL:.0%} of {p} "
               f"(a curve gaining less than {SSL_MIN_GAIN} has no knee)",
               tolerance=KNEE_REL_TOL * p, paper_value=p, kind="about")
    days, med = _get(heads, nb, "days"), _get(heads, nb, "median_by_day")
    nt = _get(heads, nb, "n_train_sequences")
    if not isinstance(med, list):
        return c.missing()
    for name in ("random", "time_since_start"):
        x = _get(heads, nb, "controls", name) or {}
        if isinstance(x.get("median_by_day"), list):
            k2 = _knee(days, x["median_by_day"], nt)
            c.control(name, None if k2 is None else k2[1],
                      k2 is not None and abs(k2[1] - p) <= KNEE_REL_TOL * p,
                      "no knee" if k2 is None else f"day {k2[0]}, {k2[1]:.0f} sequences")
    k = _knee(days, med, nt)
    if k is None:
        return c.done(None, "no knee (the curve gains less than "
                      f"{SSL_MIN_GAIN})", False)
    return c.done(k[1], f"day {k[0]}: {k[1]:.0f} training sequences",
                  abs(k[1] - p) <= KNEE_REL_TOL * p)


# ------------------------------------------------------------------------------------------
# robots: 06
# ------------------------------------------------------------------------------------------

def _waiter_rule(w):
    vals = {int(k): _num(v) for k, v in (w or {}).items()}
    days = [d for d in paper.WAITER_DAY_AUROC if d > 0]
    if any(vals.get(d) is None for d in days):
        return None
    ok = all(abs(vals[d] - paper.WAITER_DAY_AUROC[d]) <= ABOUT_TOL for d in days) \
        and vals[days[-1]] > vals[1]
    return ok, vals


def c_waiter(heads):
    nb = "06-robot-scenarios"
    pw = paper.WAITER_DAY_AUROC
    c = _Claim("9", "Waiter robot: self-supervised AUROC rises over the days to about 0.94 on "
               "day 3, every day about the paper's", nb,
               ", ".join(f"day {d}: {v:.3f}" for d, v in pw.items()),
               f"|measured - paper| <= {ABOUT_TOL} on days 1, 2 and 3, and day 3 above day 1",
               tolerance=ABOUT_TOL, paper_value=pw[3], kind="about")
    got = _waiter_rule(_get(heads, nb, "waiter_auroc_by_day"))
    if got is None:
        return c.missing()
    for name, x in (_get(heads, nb, "waiter_controls") or {}).items():
        g2 = _waiter_rule(x)
        if g2 is not None:
            c.control(name, g2[1][3], g2[0], ", ".join(f"day {d}: {_f(v)}"
                                                      for d, v in sorted(g2[1].items())))
    ok, vals = got
    ci = (_get(heads, nb, "waiter_auroc_ci_by_day") or {}).get("3")
    return c.done(vals[3], ", ".join(f"day {d}: {_f(v)} (paper {pw.get(d, float('nan')):.3f})"
                                     for d, v in sorted(vals.items())), ok, ci=ci)


def _about(v, p):
    return None if v is None else abs(v - p) <= ABOUT_TOL


def c_transfer_auroc(heads):
    nb = "06-robot-scenarios"
    p = paper.TRANSFER_SEQUENCE_AUROC
    c = _Claim("10", "Waiter model transferred to the info robot: sequence AUROC about 0.99",
               nb, f"about {p}", f"|sequence AUROC - {p}| <= {ABOUT_TOL}",
               tolerance=ABOUT_TOL, paper_value=p, kind="about")
    v = _num(_get(heads, nb, "transfer_auroc"))
    if v is None:
        return c.missing()
    for name, x in (_get(heads, nb, "transfer_controls") or {}).items():
        cv = _num(x.get("auroc"))
        if cv is not None:
            c.control(name, cv, _about(cv, p), _f(cv))
    ci = _get(heads, nb, "transfer_auroc_ci")
    return c.done(v, _ci_text(v, ci), _about(v, p), ci=ci)


def _recall_precision_rule(at):
    rec, pr = _num((at or {}).get("tpr")), _num((at or {}).get("precision"))
    if rec is None:
        return None
    return rec >= paper.TRANSFER_RECALL and pr is not None and \
        abs(pr - paper.TRANSFER_PRECISION) <= ABOUT_TOL, rec, pr


def c_transfer_recall(heads):
    nb = "06-robot-scenarios"
    p, th = paper.TRANSFER_PRECISION, paper.TRANSFER_THRESHOLD
    c = _Claim("11", f"Transfer: at threshold {th}, recall is 1 with a precision of about 0.90",
               nb, f"recall {paper.TRANSFER_RECALL:g}, precision about {p} at threshold {th}",
               f"at threshold {th}: recall {paper.TRANSFER_RECALL:g} and |precision - {p}| <= "
               f"{ABOUT_TOL}", tolerance=ABOUT_TOL, paper_value=p, kind="about")
    got = _recall_precision_rule(_get(heads, nb, "transfer_at_threshold"))
    if got is None:
        return c.missing()
    for name, x in (_get(heads, nb, "transfer_controls") or {}).items():
        g2 = _recall_precision_rule(x.get("at_threshold"))
        if g2 is not None:
            c.control(name, g2[2], g2[0], f"recall {g2[1]:.3f}, precision {_f(g2[2])}")
    ok, rec, pr = got
    return c.done(pr, f"recall {rec:.3f}, precision {_f(pr)} at {th}" + (
        "" if pr is not None else " (no sequence crosses the threshold)"), ok)


def c_transfer_advance(heads):
    nb = "06-robot-scenarios"
    p, th = paper.TRANSFER_MIN_ADVANCE_S, paper.TRANSFER_THRESHOLD
    c = _Claim("12", "Transfer: the interaction is detected more than 3 s in advance", nb,
               f"> {p:g} s at threshold {th}",
               f"mean advance time over true positives at threshold {th} above {p:g} s",
               paper_value=p, kind="better than")
    adv = _num((_get(heads, nb, "transfer_at_threshold") or {}).get("advance_time_s"))
    if adv is None:
        return c.missing()
    for name, x in (_get(heads, nb, "transfer_controls") or {}).items():
        a2 = _num((x.get("at_threshold") or {}).get("advance_time_s"))
        c.control(name, a2, None if a2 is None else a2 > p, f"{_f(a2, 2)} s")
    at = _get(heads, nb, "transfer_at_threshold") or {}
    return c.done(adv, f"{adv:.2f} s; {_f(_num(at.get('advance_before_entry_s')), 2)} s before "
                  f"entering 1 m ({_f(_num(at.get('share_before_entry')), 2)} of true positives "
                  "decided before)", adv > p)


def _distance_rule(s_auc, dist_aucs):
    d = [x for x in dist_aucs if x is not None]
    if s_auc is None or not d:
        return None
    return s_auc - max(d) >= MARGIN, s_auc - max(d)


def _c_distance_not_enough(heads, cid, where, key):
    nb = "06-robot-scenarios"
    c = _Claim(cid, f"{where}: distance-only features are not sufficient (sequence level)", nb,
               "the use of only distance-based features would not be sufficient (sec. 4.2)",
               f"sequence AUROC of LSTM f5 above the best distance-only score (LSTM f1, the "
               f"closest approach so far) by at least {MARGIN}", tolerance=MARGIN,
               kind="needs more than distance")
    block = _get(heads, nb, key) or {}
    f5 = _num((block.get("lstm_f5") or block.get("model") or {}).get("auroc"))
    dist = [_num((block.get(n) or {}).get("auroc")) for n in ("lstm_f1", "closest_approach")]
    got = _distance_rule(f5, dist)
    if got is None:
        return c.missing()
    for name in ("random", "time_since_start"):
        cv = _num((block.get(name) or {}).get("auroc"))
        g2 = _distance_rule(cv, dist)
        if g2 is not None:
            c.control(f"{name} in place of LSTM f5", cv, g2[0], f"{_f(cv)} ({g2[1]:+.3f})")
    adv = {n: _num(((block.get(n) or {}).get("operating") or {}).get("advance_time_s"))
           for n in ("lstm_f5", "lstm_f1")}
    return c.done(got[1], f"LSTM f5 {f5:.3f}; LSTM f1 {_f(dist[0])}; closest approach "
                  f"{_f(dist[1])}; advance at the operating threshold: f5 {_f(adv['lstm_f5'], 2)}"
                  f" s, f1 {_f(adv['lstm_f1'], 2)} s", got[0])


def c_waiter_distance(heads):
    return _c_distance_not_enough(heads, "16a", "Waiter robot", "waiter_sequence")


def c_info_distance(heads):
    return _c_distance_not_enough(heads, "16b", "Info robot (transfer)", "transfer_sequence")


def c_advance_everywhere(heads):
    c = _Claim("17", "The advance detection time is more than 3 s in every scenario at its "
               "operating threshold", "04-sequence-level",
               "advance of more than 3 s (abstract, sec. 4.3)",
               f"mean advance over true positives above {paper.HEADLINE_MIN_ADVANCE_S:g} s in "
               f"coffee, waiter and info, each at its operating threshold (the highest with "
               f"sequence recall >= {OPERATING_RECALL})", paper_value=paper.HEADLINE_MIN_ADVANCE_S,
               kind="better than")
    srcs = {"coffee": _get(heads, "04-sequence-level", "operating"),
            "waiter": _get(heads, "06-robot-scenarios", "waiter_sequence", "lstm_f5", "operating"),
            "info": _get(heads, "06-robot-scenarios", "transfer_operating")}
    adv = {k: _num((v or {}).get("advance_time_s")) for k, v in srcs.items()}
    if any(v is None for v in adv.values()):
        return c.missing("needs the coffee, waiter and info sequence-level results")
    ctl = {"coffee": _get(heads, "04-sequence-level", "controls", "random", "operating"),
           "waiter": _get(heads, "06-robot-scenarios", "waiter_sequence", "random", "operating"),
           "info": _get(heads, "06-robot-scenarios", "transfer_controls", "random", "operating")}
    cadv = {k: _num((v or {}).get("advance_time_s")) for k, v in ctl.items()}
    if all(v is not None for v in cadv.values()):
        c.control("random", min(cadv.values()),
                  all(v > paper.HEADLINE_MIN_ADVANCE_S for v in cadv.values()),
                  ", ".join(f"{k} {v:.2f} s" for k, v in cadv.items()))
    ent = {k: _num((v or {}).get("advance_before_entry_s")) for k, v in srcs.items()}
    return c.done(min(adv.values()), "; ".join(
        f"{k} {adv[k]:.2f} s ({_f(ent[k], 2)} s before entering 1 m)" for k in adv),
        all(v > paper.HEADLINE_MIN_ADVANCE_S for v in adv.values()))

