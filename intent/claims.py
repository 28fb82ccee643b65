"""The paper's claims, checked against the numbers a run of the notebooks measured.

Each notebook's last cell writes a headline JSON (``reports/NN-topic.json``, see
:meth:`intent.report.Run.finish`).  The keys a claim reads are listed in :data:`HEADLINE_KEYS`;
:func:`evaluate_claims` turns the headlines into the claims table of ``reports/index.html``: the
value measured in this run, the paper's value (from :mod:`intent.paper`, never typed here), and
whether the claim holds under the rule stated next to it.  A claim whose numbers are missing
(a notebook failed or was skipped, the data lack what it needs) is ``holds = None`` ("n/a").

The tolerances below are this study's criteria for the paper's words "close to", "about" and
"significantly better"; they are stated on the index page next to each verdict.
"""
from __future__ import annotations

import math
from typing import Any

from . import paper

#: "close to 0.5" / "near chance": |AUROC - 0.5| at most this
CHANCE_TOL = 0.05
#: "about <paper value>": the measured value is at least the paper's minus this
ABOUT_TOL = 0.05
#: static models (the paper's "non-recurrent models")
STATIC_MODELS = ("lc", "rf", "mlp")
#: feature sets that contain the distance information (everything but f2)
DISTANCE_SETS = ("f1", "f3", "f4", "f5", "f6")
#: rich feature sets and the poorer ones they are compared with
RICH_SETS = ("f4", "f5", "f6")
POOR_SETS = ("f1", "f3")
#: bins counted as "close range" and "far range" (indices into intent.PAPER_BINS):
#: d < 1 m (the two first bins) and d >= 2.5 m (the two last)
NEAR_BINS = (0, 1)
FAR_BINS = (-2, -1)

#: notebook -> headline keys the claims read
HEADLINE_KEYS = {
    "02-feature-ablation": ("pooled_auroc",),
    "03-per-bin-auroc": ("per_bin_mean", "per_bin_mean_ci", "per_bin_auroc"),
    "04-sequence-level": ("sequence_auroc", "sequence_auroc_ci", "thresholds", "mean_advance_s"),
    "05-ssl-days": ("days", "median_by_day"),
    "06-robot-scenarios": ("waiter_auroc_by_day", "transfer_auroc", "transfer_at_threshold",
                           "transfer_recall1_threshold", "transfer_precision_at_recall1"),
}


def _num(x) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _get(heads: dict, nb: str, key: str):
    return (heads.get(nb) or {}).get(key)


def _claim(cid, claim, nb, rule, paper_text, measured=None, measured_text="not measured",
           holds=None):
    return {"id": cid, "claim": claim, "notebook": nb, "rule": rule, "paper_text": paper_text,
            "measured": measured, "measured_text": measured_text, "holds": holds}


def _f(v, nd=3):
    return "n/a" if v is None else f"{v:.{nd}f}"


def _median(xs):
    xs = sorted(x for x in xs if x is not None)
    if not xs:
        return None
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


# ------------------------------------------------------------------------------------------

def _above_chance(c, v, ci):
    """Fill claim ``c``: value ``v`` beats chance when its 95% CI ``[lo, hi]`` lies above 0.5
    (without a CI: when ``v`` exceeds 0.5 + CHANCE_TOL)."""
    lo = _num(ci[0]) if isinstance(ci, (list, tuple)) and len(ci) == 2 else None
    holds = (lo > 0.5) if lo is not None else (v > 0.5 + CHANCE_TOL)
    c.update(measured=v, holds=bool(holds),
             measured_text=f"{v:.3f}" + (f" (95% CI {lo:.3f}-{_num(ci[1]):.3f})"
                                         if lo is not None else ""))
    return c

def c_static_distance_chance(heads):
    nb = "03-per-bin-auroc"
    c = _claim("1", "Within a distance bin, distance alone (f1) is near chance for the static "
               "models (LC, RF, MLP)", nb,
               f"every static model's mean per-bin AUROC on f1 within 0.5 +- {CHANCE_TOL}",
               "AUROC always close to 0.5 (Fig. 3)")
    pm = _get(heads, nb, "per_bin_mean") or {}
    vals = {m: _num((pm.get(m) or {}).get("f1")) for m in STATIC_MODELS}
    if any(v is None for v in vals.values()):
        return c
    dev = max(abs(v - 0.5) for v in vals.values())
    c.update(measured=dev, holds=dev <= CHANCE_TOL,
             measured_text=", ".join(f"{m.upper()} {_f(v)}" for m, v in vals.items())
             + f" (max |AUROC - 0.5| = {dev:.3f})")
    return c


def c_richer_features(heads):
    nb = "03-per-bin-auroc"
    c = _claim("2", "Richer features yield better results, consistently over the models", nb,
               "for every model, each of f4, f5, f6 beats both f1 and f3 (mean per-bin AUROC)",
               "richer features better, all models and distances (Fig. 3)")
    pm = _get(heads, nb, "per_bin_mean") or {}
    margins, parts = {}, []
    for m in paper.PAPER_MODELS:
        row = pm.get(m) or {}
        rich = [_num(row.get(f)) for f in RICH_SETS]
        poor = [_num(row.get(f)) for f in POOR_SETS]
        if None in rich or None in poor:
            continue
        margins[m] = min(rich) - max(poor)
        parts.append(f"{m.upper()} f1/f3 {_f(poor[0], 2)}/{_f(poor[1], 2)} -> f4/f5/f6 "
                     + "/".join(_f(r, 2) for r in rich))
    if len(margins) < len(paper.PAPER_MODELS):
        return c
    worst = min(margins.values())
    c.update(measured=worst, holds=worst > 0,
             measured_text="; ".join(parts) + f" (smallest margin {worst:+.3f})")
    return c


def c_lstm_f1(heads):
    nb = "03-per-bin-auroc"
    c = _claim("3", "The LSTM beats chance on distance alone (f1), through its history", nb,
               "LSTM f1 mean per-bin AUROC: 95% bootstrap CI above 0.5 (or, without a CI, "
               f"value above 0.5 + {CHANCE_TOL})",
               "significantly better than chance (Fig. 3)")
    v = _num(((_get(heads, nb, "per_bin_mean") or {}).get("lstm") or {}).get("f1"))
    ci = ((_get(heads, nb, "per_bin_mean_ci") or {}).get("lstm") or {}).get("f1")
    if v is None:
        return c
    return _above_chance(c, v, ci)


def c_close_harder(heads):
    nb = "03-per-bin-auroc"
    c = _claim("4", "With rich features, close range is harder than far range", nb,
               "with f5, AUROC averaged over the models in the bins below 1 m is lower than in "
               "the bins at 2.5 m and beyond",
               "lower AUROC at short distances (Fig. 3)")
    pb = _get(heads, nb, "per_bin_auroc") or {}
    near, far = [], []
    for m in paper.PAPER_MODELS:
        vals = (pb.get(m) or {}).get("f5")
        if not isinstance(vals, list) or len(vals) < 4:
            continue
        near += [_num(vals[i]) for i in NEAR_BINS]
        far += [_num(vals[i]) for i in FAR_BINS]
    near = [x for x in near if x is not None]
    far = [x for x in far if x is not None]
    if not near or not far:
        return c
    n, f = sum(near) / len(near), sum(far) / len(far)
    c.update(measured=f - n, holds=n < f,
             measured_text=f"d < 1 m: {n:.3f}; d >= 2.5 m: {f:.3f}")
    return c


def c_pooled(heads):
    nb = "02-feature-ablation"
    t2 = paper.TABLE2_POOLED_AUROC
    pmed = _median([t2[m][f] for m in paper.PAPER_MODELS for f in DISTANCE_SETS])
    c = _claim("5", "Pooled over all samples, AUROC is above 0.9 with the distance-bearing "
               "feature sets", nb,
               f"median pooled AUROC over the 4 models x {{{', '.join(DISTANCE_SETS)}}} above "
               f"{paper.HEADLINE_AUROC_MIN}",
               f"median {pmed:.3f} of Table 2 (those cells); abstract: > "
               f"{paper.HEADLINE_AUROC_MIN}")
    pa = _get(heads, nb, "pooled_auroc") or {}
    vals = [_num((pa.get(m) or {}).get(f)) for m in paper.PAPER_MODELS for f in DISTANCE_SETS]
    vals = [v for v in vals if v is not None]
    if not vals:
        return c
    med = _median(vals)
    c.update(measured=med, holds=med > paper.HEADLINE_AUROC_MIN,
             measured_text=f"median {med:.3f} (range {min(vals):.3f}-{max(vals):.3f}, "
                           f"{len(vals)} cells)")
    return c


def c_sequence_auroc(heads):
    nb = "04-sequence-level"
    c = _claim("6", "Sequence-level AUROC on the coffee data is well above 0.5 "
               f"({paper.PAPER_CHOICE[0].upper()} on {paper.PAPER_CHOICE[1]})", nb,
               "95% bootstrap CI of the sequence AUROC above 0.5 (or, without a CI, value above "
               f"0.5 + {CHANCE_TOL})", "well above 0.5 (Fig. 4)")
    v = _num(_get(heads, nb, "sequence_auroc"))
    if v is None:
        return c
    ci = _get(heads, nb, "sequence_auroc_ci")
    return _above_chance(c, v, ci)


def c_advance_decreases(heads):
    nb = "04-sequence-level"
    c = _claim("7", "As the threshold increases, the advance detection time decreases", nb,
               "Spearman correlation between threshold and mean advance time (over true "
               "positives) is negative", "decreasing (Fig. 4)")
    th, adv = _get(heads, nb, "thresholds"), _get(heads, nb, "mean_advance_s")
    if not isinstance(th, list) or not isinstance(adv, list) or len(th) != len(adv):
        return c
    pairs = [(a, b) for a, b in zip(map(_num, th), map(_num, adv)) if a is not None and b is not None]
    if len(pairs) < 3:
        return c
    from scipy.stats import spearmanr

    rho = float(spearmanr([p[0] for p in pairs], [p[1] for p in pairs]).statistic)
    c.update(measured=rho, holds=rho < 0,
             measured_text=f"rho = {rho:+.2f}; advance {pairs[0][1]:.1f} s at threshold "
                           f"{pairs[0][0]:.2f} -> {pairs[-1][1]:.1f} s at {pairs[-1][0]:.2f}")
    return c


def c_ssl(heads):
    nb = "05-ssl-days"
    steep = paper.SSL_STEEP_DAYS
    c = _claim("8", "Self-supervised training improves the model over the days, steeply at "
               "first, then with reduced returns", nb,
               f"median AUROC of the last day above day 1, and the mean daily gain over days "
               f"1-{steep} larger than over days {steep}-last",
               f"steep increase in the first {steep} days (about {paper.SSL_STEEP_SEQUENCES} "
               f"sequences), then reduced returns (Fig. 5)")
    days, med = _get(heads, nb, "days"), _get(heads, nb, "median_by_day")
    if not isinstance(days, list) or not isinstance(med, list) or len(days) != len(med):
        return c
    m = {int(d): _num(v) for d, v in zip(days, med)}
    last = max(m)
    if last <= steep or any(m.get(d) is None for d in (1, steep, last)):
        c["measured_text"] = f"needs more than {steep} days (has {last})"
        return c
    early = (m[steep] - m[1]) / (steep - 1)
    late = (m[last] - m[steep]) / (last - steep)
    c.update(measured=early - late, holds=(m[last] > m[1]) and early > late,
             measured_text=f"median day 1 {m[1]:.3f}, day {steep} {m[steep]:.3f}, day {last} "
                           f"{m[last]:.3f}; gain/day {early:+.3f} then {late:+.3f}")
    return c


def c_waiter(heads):
    nb = "06-robot-scenarios"
    pd3 = paper.WAITER_DAY_AUROC[3]
    c = _claim("9", "Waiter robot: self-supervised AUROC rises over the days to about 0.94 on "
               "day 3", nb, f"day 3 above day 1, and day 3 at least {pd3} - {ABOUT_TOL}",
               ", ".join(f"day {d}: {v:.3f}" for d, v in paper.WAITER_DAY_AUROC.items()))
    w = _get(heads, nb, "waiter_auroc_by_day") or {}
    vals = {int(k): _num(v) for k, v in w.items()}
    if vals.get(3) is None or vals.get(1) is None:
        return c
    c.update(measured=vals[3], holds=vals[3] > vals[1] and vals[3] >= pd3 - ABOUT_TOL,
             measured_text=", ".join(f"day {d}: {_f(v)}" for d, v in sorted(vals.items())))
    return c


def c_transfer_auroc(heads):
    nb = "06-robot-scenarios"
    p = paper.TRANSFER_SEQUENCE_AUROC
    c = _claim("10", "Waiter model transferred to the info robot: sequence AUROC about 0.99", nb,
               f"sequence AUROC at least {p} - {ABOUT_TOL}", f"about {p}")
    v = _num(_get(heads, nb, "transfer_auroc"))
    if v is None:
        return c
    c.update(measured=v, holds=v >= p - ABOUT_TOL, measured_text=f"{v:.3f}")
    return c


def _at_paper_threshold(heads):
    at = _get(heads, "06-robot-scenarios", "transfer_at_threshold") or {}
    return (_num(at.get("threshold")), _num(at.get("tpr", at.get("recall"))),
            _num(at.get("precision")), _num(at.get("advance_time_s", at.get("advance_s"))))


def c_transfer_recall(heads):
    nb = "06-robot-scenarios"
    p, th = paper.TRANSFER_PRECISION, paper.TRANSFER_THRESHOLD
    c = _claim("11", f"Transfer: at threshold {th}, recall is 1 with a precision of about 0.90",
               nb, f"at threshold {th}: recall {paper.TRANSFER_RECALL:g} and precision at least "
                   f"{p} - {ABOUT_TOL}",
               f"recall {paper.TRANSFER_RECALL:g}, precision about {p} at threshold {th}")
    _, rec, pr, _ = _at_paper_threshold(heads)
    if rec is None or pr is None:
        return c
    r1t = _num(_get(heads, nb, "transfer_recall1_threshold"))
    r1p = _num(_get(heads, nb, "transfer_precision_at_recall1"))
    c.update(measured=pr, holds=rec >= paper.TRANSFER_RECALL and pr >= p - ABOUT_TOL,
             measured_text=f"recall {rec:.3f}, precision {pr:.3f} at {th}; recall 1 up to "
                           f"threshold {_f(r1t, 2)} (precision {_f(r1p)} there)")
    return c


def c_transfer_advance(heads):
    nb = "06-robot-scenarios"
    p, th = paper.TRANSFER_MIN_ADVANCE_S, paper.TRANSFER_THRESHOLD
    c = _claim("12", "Transfer: the interaction is detected more than 3 s in advance", nb,
               f"mean advance time over true positives at threshold {th} above {p:g} s",
               f"> {p:g} s at threshold {th}")
    _, _, _, adv = _at_paper_threshold(heads)
    if adv is None:
        return c
    c.update(measured=adv, holds=adv > p, measured_text=f"{adv:.2f} s")
    return c


CLAIMS = (c_static_distance_chance, c_richer_features, c_lstm_f1, c_close_harder, c_pooled,
          c_sequence_auroc, c_advance_decreases, c_ssl, c_waiter, c_transfer_auroc,
          c_transfer_recall, c_transfer_advance)


def evaluate_claims(headlines: dict[str, dict[str, Any]]) -> list[dict]:
    """``headlines``: notebook name -> its headline dict.  Returns one row per claim."""
    out = []
    for fn in CLAIMS:
        try:
            row = fn(headlines)
        except Exception as e:  # a malformed headline must not hide the other claims
            row = _claim("?", fn.__name__, "", "", "", measured_text=f"error: {e}")
        out.append(row)
    return out


__all__ = ["CLAIMS", "HEADLINE_KEYS", "evaluate_claims", "CHANCE_TOL", "ABOUT_TOL"]
