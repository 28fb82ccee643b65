"""The paper's claims, checked against the numbers a run measured -- and against controls.

Each notebook's last cell writes a headline JSON (``reports/NN-topic.json``, see
:meth:`intent.report.Run.finish`). :func:`evaluate_claims` turns the headlines into the claims
table of ``reports/index.html`` and ``reports/claims.json``.

A claim is a *rule* on measured numbers. The same rule is evaluated on the study's numbers and
on every *control* named with it -- numbers computed from the same samples and folds by a score
that could have produced the result by accident:

* "better than chance" claims: uniformly random scores (``random``);
* claims on per-bin or sequence metrics: also time since the sequence began, alone
  (``time_since_start``);
* "needs more than distance" claims: the same model family on f1, and at sequence level the
  closest approach so far (``closest_approach``);
* "near chance" claims: a positive control (a rich-feature model) that must *not* be near
  chance.

Verdicts: ``holds`` (the rule holds on the study's numbers and fails on every control),
``not informative`` (it holds, but so does a control: the data cannot tell), ``fails`` (the rule
fails on the study's numbers), ``not available`` (a number or a control is missing, e.g. no
ground truth in a recording, or no intervals in quick mode).

"About X" is two-sided: ``|measured - X| <= tolerance``. Every claim with a paper number shows
measured, paper, difference, our 95% interval and whether the paper's value lies inside it.
The tolerances below are this study's reading of the paper's words; each is printed next to its
rule.
"""
from __future__ import annotations

import math
from typing import Any, Callable

from . import paper

#: "close to 0.5" / "near chance": |AUROC - 0.5| at most this
CHANCE_TOL = 0.05
#: "about <paper value>": |measured - paper| at most this (AUROC, precision)
ABOUT_TOL = 0.05
#: "better than" / "harder than": the difference of AUROCs at least this
MARGIN = 0.05
#: "improves over the days": last day's median above day 1's by at least this
SSL_MIN_GAIN = 0.02
#: the SSL knee: the day where the median first reaches this share of its total gain
SSL_KNEE_SHARE = 0.75
#: "about 1500 sequences": relative tolerance on the knee
KNEE_REL_TOL = 0.5
#: self-labels "very effective": precision and recall against the simulator's truth
LABEL_MIN_PRECISION = 0.85
LABEL_MIN_RECALL = 0.90
#: Table 2 "reproduced": at least this share of the 24 cells have the paper's value in our CI
TABLE2_MIN_SHARE_IN_CI = 0.5
#: the operating threshold of a scenario: the highest with sequence recall >= this
OPERATING_RECALL = 0.95

STATIC_MODELS = ("lc", "rf", "mlp")
DISTANCE_SETS = ("f1", "f3", "f4", "f5", "f6")
RICH_SETS = ("f4", "f5", "f6")
POOR_SETS = ("f1", "f3")
#: bins counted as close range (d < 1 m) and far range (d >= 2.5 m), indices into the 7 bins
NEAR_BINS = (0, 1)
FAR_BINS = (5, 6)
#: the controls' rows in the ablation grids (intent.evaluate.CONTROLS)
CONTROL = "control"
VERDICTS = ("holds", "not informative", "fails", "not available")

#: notebook -> headline keys the claims read
HEADLINE_KEYS = {
    "01-labeling": ("label_quality",),
    "02-feature-ablation": ("pooled_auroc", "pooled_auroc_ci"),
    "03-per-bin-auroc": ("per_bin_mean", "per_bin_mean_ci", "per_bin_auroc", "velocity_test"),
    "04-sequence-level": ("sequence_auroc", "sequence_auroc_ci", "thresholds", "mean_advance_s",
                          "operating", "controls"),
    "05-ssl-days": ("days", "median_by_day", "n_train_sequences", "controls"),
    "06-robot-scenarios": ("waiter_auroc_by_day", "waiter_auroc_ci_by_day", "waiter_controls",
                           "waiter_sequence", "transfer_auroc", "transfer_auroc_ci",
                           "transfer_at_threshold", "transfer_operating", "transfer_controls"),
}


# ------------------------------------------------------------------------------------------
# helpers
# ------------------------------------------------------------------------------------------

def _num(x) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _ci(x) -> list | None:
    if isinstance(x, (list, tuple)) and len(x) == 2:
        lo, hi = _num(x[0]), _num(x[1])
        if lo is not None and hi is not None:
            return [lo, hi]
    return None


def _get(heads: dict, nb: str, *keys):
    v = (heads.get(nb) or {})
    for k in keys:
        v = v.get(k) if isinstance(v, dict) else None
    return v


def _f(v, nd=3):
    return "n/a" if v is None else f"{v:.{nd}f}"


def _median(xs):
    xs = sorted(x for x in xs if x is not None)
    if not xs:
        return None
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def _mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


class _Claim:
    """Accumulates one claim's row: the study's measurement, the controls, the verdict."""

    def __init__(self, cid, claim, nb, paper_text, rule, *, tolerance=None, paper_value=None,
                 kind=""):
        self.row = {"id": cid, "claim": claim, "notebook": nb, "kind": kind,
                    "paper_text": paper_text, "paper_value": paper_value,
                    "measured": None, "measured_text": "not measured", "ci": None,
                    "difference": None, "paper_in_ci": None, "rule": rule,
                    "tolerance": tolerance, "controls": [], "verdict": "not available",
                    "holds": None, "why": ""}

    def control(self, name: str, measured, rule_holds, text: str = "") -> None:
        self.row["controls"].append({"name": name, "measured": measured,
                                     "rule_holds": None if rule_holds is None
                                     else bool(rule_holds), "text": text})

    def done(self, measured, text: str, holds, ci=None, why: str = "") -> dict:
        r = self.row
        r.update(measured=measured, measured_text=text, ci=_ci(ci))
        pv = _num(r["paper_value"])
        if pv is not None and _num(measured) is not None:
            r["difference"] = float(measured) - pv
            if r["ci"] is not None:
                r["paper_in_ci"] = bool(r["ci"][0] <= pv <= r["ci"][1])
        ctl = [c for c in r["controls"] if c["rule_holds"] is not None]
        if holds is None:
            r["verdict"], r["why"] = "not available", why or "a number the rule needs is missing"
        elif not holds:
            r["verdict"] = "fails"
        elif not ctl:
            r["verdict"], r["why"] = "not available", why or "no control was computed"
        elif any(c["rule_holds"] for c in ctl):
            r["verdict"] = "not informative"
            r["why"] = "the rule also holds for " + ", ".join(
                c["name"] for c in ctl if c["rule_holds"])
        else:
            r["verdict"] = "holds"
        r["holds"] = {"holds": True, "fails": False}.get(r["verdict"])
        return r

    def missing(self, why: str = "") -> dict:
        return self.done(None, "not measured", None, why=why)


# ------------------------------------------------------------------------------------------
# sample level: 02 and 03
# ------------------------------------------------------------------------------------------

def c_static_distance_chance(heads, rich: str = "f5"):
    """Claim 1. ``rich``: the feature set of the positive control (the same static models on
    it must not be near chance): f5 on the simulated data, f3 on position-only recordings."""
    nb = "03-per-bin-auroc"
    c = _Claim("1", "Within a distance bin, distance alone (f1) is near chance for the static "
               "models (LC, RF, MLP)", nb, "AUROC always close to 0.5 (Fig. 3)",
               f"every static model's mean per-bin AUROC within 0.5 +- {CHANCE_TOL}",
               tolerance=CHANCE_TOL, paper_value=0.5, kind="near chance")
    pm = _get(heads, nb, "per_bin_mean") or {}

    def dev(fs):
        vals = {m: _num((pm.get(m) or {}).get(fs)) for m in STATIC_MODELS}
        return None if None in vals.values() else (max(abs(v - 0.5) for v in vals.values()), vals)

    got = dev("f1")
    if got is None:
        return c.missing()
    pos = dev(rich)
    if pos is not None:
        # the rule can only show "near chance" for a model whose rich features are not
        least = min(abs(v - 0.5) for v in pos[1].values())
        c.control(f"positive control: the same models on {rich} (none may be near chance)",
                  least, least <= CHANCE_TOL,
                  ", ".join(f"{m.upper()} {_f(v)}" for m, v in pos[1].items()))
    worst = max(got[1].values(), key=lambda v: abs(v - 0.5))
    return c.done(worst, ", ".join(f"{m.upper()} {_f(v)}" for m, v in got[1].items())
                  + f" (max |AUROC - 0.5| = {got[0]:.3f})", got[0] <= CHANCE_TOL)


def c_static_distance_chance_positions(heads):
    """Claim 1 on position-only data: the positive control is the static models on f3."""
    return c_static_distance_chance(heads, rich="f3")


def _position_adds(c: _Claim, heads, models) -> dict:
    pm = _get(heads, "03-per-bin-auroc", "per_bin_mean") or {}
    f1 = {m: _num((pm.get(m) or {}).get("f1")) for m in models}
    f3 = {m: _num((pm.get(m) or {}).get("f3")) for m in models}
    if None in f1.values() or None in f3.values():
        return c.missing()
    for name in ("random", "time_since_start"):
        cv = _num((pm.get(name) or {}).get(CONTROL))
        if cv is not None:
            gain = min(cv - f1[m] for m in models)
            c.control(f"{name} in place of f3", gain, gain >= MARGIN,
                      f"{_f(cv)}; smallest gain over f1 {gain:+.3f}")
    gains = {m: f3[m] - f1[m] for m in models}
    worst = min(gains.values())
    return c.done(worst, "; ".join(f"{m.upper()} f1 {f1[m]:.3f} -> f3 {f3[m]:.3f} "
                                   f"({gains[m]:+.3f})" for m in models), worst >= MARGIN)


def c_position_adds_lstm(heads):
    c = _Claim("18a", "The position (x, y) adds to distance alone for the LSTM (f3 beats f1)",
               "03-per-bin-auroc", "f3 above f1 for the LSTM (Fig. 3)",
               f"LSTM mean per-bin AUROC on f3 above that on f1 by at least {MARGIN}",
               tolerance=MARGIN, kind="better than")
    return _position_adds(c, heads, ("lstm",))


def c_position_adds_every_model(heads):
    c = _Claim("18b", "The position (x, y) adds to distance alone for every model (f3 beats "
               "f1)", "03-per-bin-auroc", "f3 above f1 for every model (Fig. 3)",
               f"for each of LC, RF, MLP and LSTM, mean per-bin AUROC on f3 above that on f1 by "
               f"at least {MARGIN}", tolerance=MARGIN, kind="better than")
    return _position_adds(c, heads, paper.PAPER_MODELS)


def _richer_rule(grid_rich: dict, grid_poor: dict):
    """For every model: each rich value beats every poor value by > 0. Returns (smallest
    margin, cells passing, cells) over the keys both grids hold, or None."""
    margins = []
    for m, rich in grid_rich.items():
        poor = grid_poor.get(m)
        if poor is None:
            continue
        for b in range(min(len(x) for x in rich + poor)):
            r = [_num(x[b]) for x in rich]
            p = [_num(x[b]) for x in poor]
            if None in r or None in p:
                continue
            margins.append(min(r) - max(p))
    if not margins:
        return None
    return min(margins), sum(m > 0 for m in margins), len(margins)


def _rich_poor(source: Callable[[str, str], list | None], models, subst=None):
    rich, poor = {}, {}
    for m in models:
        r = [subst or source(m, f) for f in RICH_SETS]
        p = [source(m, f) for f in POOR_SETS]
        if all(x is not None for x in r + p):
            rich[m], poor[m] = r, p
    return rich, poor


def _richer(c: _Claim, src):
    """The richer-features rule on ``src(model, feature set) -> list of AUROCs``, with random
    scores and time since start in place of f4-f6 as controls. Returns (smallest margin,
    cells passing, cells), rich, poor -- or None when a model lacks a number."""
    rich, poor = _rich_poor(src, paper.PAPER_MODELS)
    if len(rich) < len(paper.PAPER_MODELS):
        return None
    for name in ("random", "time_since_start"):
        sub = src(name, CONTROL)
        if sub is not None:
            r2 = _richer_rule(*_rich_poor(src, paper.PAPER_MODELS, sub))
            c.control(f"{name} in place of f4-f6", r2[1] / r2[2], r2[1] == r2[2],
                      f"{r2[1]} of {r2[2]} cells; smallest margin {r2[0]:+.3f}")
    return _richer_rule(rich, poor), rich, poor


def c_richer_features_per_bin(heads):
    nb = "03-per-bin-auroc"
    c = _Claim("2", "Richer features yield better results, consistently over all the models "
               "and distances", nb, "richer features better, all models and distances (Fig. 3)",
               "in every model x distance bin, each of f4, f5, f6 beats both f1 and f3",
               kind="better than")
    pb = _get(heads, nb, "per_bin_auroc") or {}
    got = _richer(c, lambda m, f: (pb.get(m) or {}).get(f))
    if got is None:
        return c.missing()
    (worst, n_ok, n), _, _ = got
    return c.done(n_ok / n, f"{n_ok} of {n} model x bin cells (smallest margin {worst:+.3f})",
                  n_ok == n)


def c_richer_features_mean(heads):
    nb = "03-per-bin-auroc"
    c = _Claim("2b", "Richer features yield better results for every model (mean over the "
               "distance bins)", nb, "richer features better (Fig. 3)",
               "for every model, each of f4, f5, f6 beats both f1 and f3 (mean per-bin AUROC)",
               kind="better than")
    pm = _get(heads, nb, "per_bin_mean") or {}
    got = _richer(c, lambda m, f: (None if _num((pm.get(m) or {}).get(f)) is None
                                   else [_num((pm.get(m) or {}).get(f))]))
    if got is None:
        return c.missing()
    (worst, n_ok, n), rich, poor = got
    parts = [f"{m.upper()} f1/f3 {_f(poor[m][0][0], 2)}/{_f(poor[m][1][0], 2)} -> f4/f5/f6 "
             + "/".join(_f(x[0], 2) for x in rich[m]) for m in rich]
    return c.done(worst, "; ".join(parts) + f" (smallest margin {worst:+.3f})", n_ok == n)


def _above_chance(v, ci):
    """The "better than chance" rule: 95% CI above 0.5 (without a CI: v > 0.5 + CHANCE_TOL)."""
    if v is None:
        return None
    ci = _ci(ci)
    return ci[0] > 0.5 if ci is not None else v > 0.5 + CHANCE_TOL


def _ci_text(v, ci):
    ci = _ci(ci)
    return _f(v) + (f" (95% CI {ci[0]:.3f}-{ci[1]:.3f})" if ci else " (no interval)")


def c_lstm_f1(heads):
    nb = "03-per-bin-auroc"
    c = _Claim("3", "The LSTM beats chance on distance alone (f1), through its history", nb,
               "significantly better than chance (Fig. 3)",
               "LSTM f1 mean per-bin AUROC: 95% bootstrap CI above 0.5 (without a CI: above "
               f"0.5 + {CHANCE_TOL})", paper_value=None, kind="better than chance")
    pm, pci = _get(heads, nb, "per_bin_mean") or {}, _get(heads, nb, "per_bin_mean_ci") or {}
    v = _num((pm.get("lstm") or {}).get("f1"))
    if v is None:
        return c.missing()
    for name in ("random", "time_since_start"):
        cv = _num((pm.get(name) or {}).get(CONTROL))
        if cv is not None:
            cci = (pci.get(name) or {}).get(CONTROL)
            c.control(name, cv, _above_chance(cv, cci), _ci_text(cv, cci))
    st = [(m, _num((pm.get(m) or {}).get("f1"))) for m in STATIC_MODELS]
    st = [(m, x) for m, x in st if x is not None]
    if st:
        m, x = max(st, key=lambda t: t[1])
        cci = (pci.get(m) or {}).get("f1")
        c.control(f"no history: the best static model on f1 ({m.upper()})", x,
                  _above_chance(x, cci), _ci_text(x, cci))
    ci = (pci.get("lstm") or {}).get("f1")
    return c.done(v, _ci_text(v, ci), _above_chance(v, ci), ci=ci)


def _near_far(bins):
    near = _mean([_num(bins[i]) for i in NEAR_BINS]) if bins else None
    far = _mean([_num(bins[i]) for i in FAR_BINS]) if bins else None
    return (None if near is None or far is None else far - near), near, far


def c_close_harder(heads):
    nb = "03-per-bin-auroc"
    c = _Claim("4", "With rich features, close range is harder than far range", nb,
               "lower AUROC at short distances (Fig. 3)",
               f"with f5, AUROC averaged over the models in the bins below 1 m is lower than in "
               f"the bins at 2.5 m and beyond by at least {MARGIN}", tolerance=MARGIN,
               kind="better than")
    pb = _get(heads, nb, "per_bin_auroc") or {}
    rows = [(pb.get(m) or {}).get("f5") for m in paper.PAPER_MODELS]
    rows = [r for r in rows if isinstance(r, list) and len(r) == 7]
    if not rows:
        return c.missing()
    avg = [_mean([_num(r[i]) for r in rows]) for i in range(7)]
    gap, near, far = _near_far(avg)
    if gap is None:
        return c.missing()
    for name in ("random", "time_since_start"):
        cb = (pb.get(name) or {}).get(CONTROL)
        if isinstance(cb, list) and len(cb) == 7:
            g2, n2, f2 = _near_far(cb)
            if g2 is not None:
                c.control(name, g2, g2 >= MARGIN, f"d < 1 m {n2:.3f}; d >= 2.5 m {f2:.3f}")
    return c.done(gap, f"d < 1 m: {near:.3f}; d >= 2.5 m: {far:.3f} (gap {gap:+.3f})",
                  gap >= MARGIN)


def c_pooled(heads):
    nb = "02-feature-ablation"
    t2 = paper.TABLE2_POOLED_AUROC
    pmed = _median([t2[m][f] for m in paper.PAPER_MODELS for f in DISTANCE_SETS])
    c = _Claim("5", "Pooled over all samples, AUROC is above 0.9 with the distance-bearing "
               "feature sets", nb, f"median {pmed:.3f} of Table 2 (those cells); abstract: > "
               f"{paper.HEADLINE_AUROC_MIN}",
               f"median pooled AUROC over the 4 models x {{{', '.join(DISTANCE_SETS)}}} above "
               f"{paper.HEADLINE_AUROC_MIN}", paper_value=pmed, kind="better than chance")
    pa = _get(heads, nb, "pooled_auroc") or {}
    vals = [_num((pa.get(m) or {}).get(f)) for m in paper.PAPER_MODELS for f in DISTANCE_SETS]
    vals = [v for v in vals if v is not None]
    if not vals:
        return c.missing()
    for name in ("random", "time_since_start"):
        cv = _num((pa.get(name) or {}).get(CONTROL))
        if cv is not None:
            c.control(name, cv, cv > paper.HEADLINE_AUROC_MIN, _f(cv))
    med = _median(vals)
    return c.done(med, f"median {med:.3f} (range {min(vals):.3f}-{max(vals):.3f}, "
                  f"{len(vals)} cells)", med > paper.HEADLINE_AUROC_MIN)


def c_table2_cells(heads):
    nb = "02-feature-ablation"
    c = _Claim("5b", "Table 2 is reproduced cell by cell", nb,
               "24 pooled AUROCs (Table 2)",
               f"the paper's value lies inside our 95% CI in at least "
               f"{TABLE2_MIN_SHARE_IN_CI:.0%} of the 24 model x feature-set cells",
               kind="about")
    pci = _get(heads, nb, "pooled_auroc_ci") or {}
    pa = _get(heads, nb, "pooled_auroc") or {}
    t2 = paper.TABLE2_POOLED_AUROC
    inside, diffs, n = 0, [], 0
    for m in paper.PAPER_MODELS:
        for f in paper.PAPER_FEATURE_SETS:
            ci = _ci((pci.get(m) or {}).get(f))
            v = _num((pa.get(m) or {}).get(f))
            if ci is None or v is None:
                continue
            n += 1
            inside += ci[0] <= t2[m][f] <= ci[1]
            diffs.append(abs(v - t2[m][f]))
    if n < 24:
        return c.missing("needs the 24 cells with bootstrap intervals (none in quick mode)")
    rci = _ci((pci.get("random") or {}).get(CONTROL))
    if rci is not None:
        k = sum(rci[0] <= t2[m][f] <= rci[1] for m in paper.PAPER_MODELS
                for f in paper.PAPER_FEATURE_SETS)
        c.control("random (its interval for every cell)", k / 24,
                  k / 24 >= TABLE2_MIN_SHARE_IN_CI, f"{k} of 24")
    return c.done(inside / n, f"{inside} of {n} cells have the paper's value inside our CI; "
                  f"median |ours - paper| {_median(diffs):.3f}",
                  inside / n >= TABLE2_MIN_SHARE_IN_CI)


def c_velocity(heads):
    nb = "03-per-bin-auroc"
    c = _Claim("13", "The LSTM does not benefit from explicit velocity (f6 vs f5)", nb,
               "the LSTM does not benefit from the explicit velocity: it infers it from the "
               "positions (sec. 4.1.1)",
               "paired bootstrap of LSTM f6 - f5 mean per-bin AUROC: the 95% interval reaches "
               "0 or below (no significant gain)", kind="no difference")
    vt = _get(heads, nb, "velocity_test") or {}
    lt = vt.get("lstm") or {}
    d, lo = _num(lt.get("difference")), _num(lt.get("low"))
    if d is None or lo is None:
        return c.missing()
    mt = vt.get("mlp") or {}
    md, mlo = _num(mt.get("difference")), _num(mt.get("low"))
    if md is not None and mlo is not None:
        c.control("positive control: MLP f6 - f5 (no history, velocity is new information)",
                  md, mlo <= 0, f"{md:+.3f} (95% CI {mlo:+.3f} to {_f(_num(mt.get('high')))})")
    return c.done(d, f"{d:+.3f} (95% CI {lo:+.3f} to {_f(_num(lt.get('high')))}, "
                  f"p {_p(lt.get('p_value'), lt.get('n_boot'))})", lo <= 0, ci=[lo, lt.get("high")])


def _p(v, n_boot=None):
    from .plots import format_p

    return format_p(_num(v), n_boot)


def c_lstm_far(heads):
    nb = "03-per-bin-auroc"
    c = _Claim("14", "The LSTM on f5 is the most promising model at the far bins", nb,
               "LSTM on f5 most promising, in particular at higher distances (sec. 4.1.1)",
               "mean AUROC of the bins at 2.5 m and beyond: LSTM f5 at least that of LC, RF and "
               "MLP on f5", kind="better than")
    pb = _get(heads, nb, "per_bin_auroc") or {}

    def far(bins):
        return _mean([_num(bins[i]) for i in FAR_BINS]) if isinstance(bins, list) \
            and len(bins) == 7 else None

    v = far((pb.get("lstm") or {}).get("f5"))
    others = {m: far((pb.get(m) or {}).get("f5")) for m in STATIC_MODELS}
    if v is None or None in others.values():
        return c.missing()
    best = max(others.values())
    for name in ("random", "time_since_start"):
        cv = far((pb.get(name) or {}).get(CONTROL))
        if cv is not None:
            c.control(f"{name} in place of LSTM f5", cv, cv >= best, _f(cv))
    return c.done(v - best, f"LSTM {v:.3f}; " + ", ".join(
        f"{m.upper()} {x:.3f}" for m, x in others.items()), v >= best)


# ------------------------------------------------------------------------------------------
# labels: 01
# ------------------------------------------------------------------------------------------

def c_labels(heads):
    nb = "01-labeling"
    c = _Claim("15", "The self-labelling heuristic is very effective (1 m / 5 s)", nb,
               "we empirically verified that such criterion is very effective as a proxy to "
               "detect actual interactions (sec. 3.1)",
               f"precision >= {LABEL_MIN_PRECISION} and recall >= {LABEL_MIN_RECALL} of the "
               "self-labels against the simulator's ground truth", kind="quality")
    lq = _get(heads, nb, "label_quality") or {}
    st = lq.get("heuristic") or {}
    p, r = _num(st.get("precision")), _num(st.get("recall"))
    if p is None or r is None:
        return c.missing("needs ground truth (simulated data only)")

    def rule(x):
        return _num(x.get("precision")) is not None and \
            x["precision"] >= LABEL_MIN_PRECISION and (x.get("recall") or 0) >= LABEL_MIN_RECALL

    for name, label in (("reach_1m", "any approach within 1 m (no 5 s stay)"),
                        ("random", "random labels at the same positive rate")):
        x = lq.get(name) or {}
        if _num(x.get("precision")) is not None:
            c.control(label, x["precision"], rule(x),
                      f"precision {_f(x['precision'])}, recall {_f(_num(x.get('recall')))}")
    return c.done(p, f"precision {p:.3f}, recall {r:.3f} ({st.get('n_positive')} labelled "
                  "positive)", rule(st))


# ------------------------------------------------------------------------------------------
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


CLAIMS = (c_static_distance_chance, c_richer_features_per_bin, c_richer_features_mean,
          c_lstm_f1, c_close_harder, c_pooled, c_table2_cells, c_sequence_auroc,
          c_advance_decreases, c_ssl, c_ssl_knee, c_waiter, c_transfer_auroc,
          c_transfer_recall, c_transfer_advance, c_velocity, c_lstm_far, c_labels,
          c_waiter_distance, c_info_distance, c_advance_everywhere)


#: The paper's position-only claims, for recordings of real people without orientation
#: (intent.realdata): the same rules and controls as the simulated study, claim 1 with f3 as
#: its positive control, and "(x, y) adds to distance" (18a, 18b).
REAL_CLAIMS = (c_static_distance_chance_positions, c_lstm_f1, c_position_adds_lstm,
               c_position_adds_every_model, c_advance_decreases, c_ssl)


def evaluate_claims(headlines: dict[str, dict[str, Any]], claims=CLAIMS) -> list[dict]:
    """``headlines``: notebook name -> its headline dict. Returns one row per claim of
    ``claims`` (default :data:`CLAIMS`; the fields of ``reports/claims.json``)."""
    out = []
    for fn in claims:
        try:
            row = fn(headlines)
        except Exception as e:  # a malformed headline must not hide the other claims
            row = _Claim("?", fn.__name__, "", "", "").done(
                None, f"error: {type(e).__name__}: {e}", None, why="error")
        out.append(row)
    return out


def side_by_side(simulated: dict[str, dict], real: dict[str, dict[str, dict]]) -> list[dict]:
    """The position-only claims (:data:`REAL_CLAIMS`) on each real place beside the same
    claims on the simulated study.

    ``simulated``: notebook name -> headline of the simulated run (may be empty); ``real``:
    place name -> its headlines shaped like the simulated notebooks' (keys
    ``"03-per-bin-auroc"``, ``"04-sequence-level"``, ``"05-ssl-days"``; see
    :func:`intent.realdata.claims_headlines`). On the simulated side claim 1 keeps its f5
    positive control, as in the simulated table. Returns one row per claim: ``id, claim, rule,
    simulated`` (its row) and ``places`` (place -> its row).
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


def verdict_counts(rows: list[dict]) -> dict[str, int]:
    """Number of claims per verdict, in the order of :data:`VERDICTS`."""
    return {v: sum(r.get("verdict") == v for r in rows) for v in VERDICTS}


def paper_numbers(headlines: dict[str, dict[str, Any]]) -> list[dict]:
    """Every number the paper gives that this run measured with an interval: the 24 Table 2
    cells, the waiter days and the transfer AUROC. One row each: ``what, paper, measured, ci,
    difference, inside``."""
    rows = []

    def add(what, p, v, ci):
        v, ci = _num(v), _ci(ci)
        rows.append({"what": what, "paper": p, "measured": v, "ci": ci,
                     "difference": None if v is None else v - p,
                     "inside": None if ci is None else bool(ci[0] <= p <= ci[1])})

    pa = _get(headlines, "02-feature-ablation", "pooled_auroc") or {}
    pci = _get(headlines, "02-feature-ablation", "pooled_auroc_ci") or {}
    for m in paper.PAPER_MODELS:
        for f in paper.PAPER_FEATURE_SETS:
            add(f"Table 2 {paper.MODEL_LABELS[m]} {f}", paper.TABLE2_POOLED_AUROC[m][f],
                (pa.get(m) or {}).get(f), (pci.get(m) or {}).get(f))
    w = _get(headlines, "06-robot-scenarios", "waiter_auroc_by_day") or {}
    wci = _get(headlines, "06-robot-scenarios", "waiter_auroc_ci_by_day") or {}
    for d, p in paper.WAITER_DAY_AUROC.items():
        if d > 0:
            add(f"waiter day {d} AUROC", p, w.get(str(d), w.get(d)), wci.get(str(d)))
    add("transfer sequence AUROC", paper.TRANSFER_SEQUENCE_AUROC,
        _get(headlines, "06-robot-scenarios", "transfer_auroc"),
        _get(headlines, "06-robot-scenarios", "transfer_auroc_ci"))
    return [r for r in rows if r["measured"] is not None]


__all__ = ["CLAIMS", "REAL_CLAIMS", "HEADLINE_KEYS", "side_by_side", "VERDICTS", "evaluate_claims", "verdict_counts",
           "paper_numbers", "CHANCE_TOL", "ABOUT_TOL", "MARGIN", "OPERATING_RECALL"]


#: Why a claim fails or is not informative on the default simulated run, as far as it is known
#: (written per claim after reading the numbers; the numbers themselves are always computed).
EXPLANATIONS: dict[str, str] = {
    "1": "Within a bin the distance still varies (bins span 0.25-0.75 m, the last is open), and "
         "in the simulator the people who will interact are on average closer within a bin than "
         "those who will not, so f1 keeps some signal; the paper's world had less of this "
         "gradient, or its bins were balanced for it.",
    "2": "Per bin, the linear model (LC) cannot turn position and orientation into a better score "
         "at every distance (its f4-f6 fall below f1/f3 in some bins, mostly the closest ones); "
         "the bin-mean version of the claim (2b) can still hold.",
    "3": "The static models on f1 also beat chance within the bins (see claim 1), so the LSTM's "
         "win on f1 is not evidence that it uses the history; time since the sequence began also "
         "beats chance within the bins.",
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
         "'well above 0.5' says nothing by itself; compare with the random control's value.",
    "7": "A later first crossing for a higher threshold makes the mean advance fall for any "
         "score, random scores included: the claim is close to a tautology.",
    "8": "Depends on the day-to-day learning curve of the LSTM; see report 05 for the medians "
         "and the controls' flat curves.",
    "8b": "The knee is read from the median curve (first day reaching 75% of the total gain); a "
          "flat or late curve has no knee near 1500 sequences.",
    "9": "Where an LSTM on distance alone reaches the paper's waiter days too, the simulated "
         "waiter scenario is solvable from distance; the paper says it is not. Where the day "
         "values differ, the waiter simulator's difficulty is the cause to look at first "
         "(WaiterWorld: difficult passers, take distance).",
    "10": "If distance alone (LSTM f1, closest approach) transfers as well, the simulated info "
          "robot is separable by how close people come; the paper's claim that orientation and "
          "gaze carry the transfer cannot be tested on such data.",
    "11": "Precision at the paper's threshold depends on the calibration of the waiter model on "
          "the info data: the same threshold does not mean the same probability in two "
          "scenarios (see the reliability diagrams of reports 04 and 06).",
    "12": "Random scores cross any threshold early in long sequences, so their mean advance over "
          "true positives is large too: advance alone, without precision, is not evidence; see "
          "the advance before entering 1 m.",
    "13": "Here the LSTM gains from f6's velocity; candidate causes: the 10 Hz resampling and the "
          "causal low-pass velocity (the network would have to learn the same filter from "
          "positions), and a training budget that may leave it short of inferring velocity.",
    "14": "Another model scores higher than the LSTM in the far bins in this simulator (see the "
          "measured values); the paper's ranking there is not reproduced.",
    "15": "Coffee self-labels: people who linger near the machine without using it (minglers, "
          "chatters, companions) and track fragments after a real use are labelled positive "
          "(simulator: CoffeeWorld.mingle_d, chat_min_d, companion_d, TrackerNoise switches).",
    "16a": "The waiter simulator's passers and takers differ in how close they come: distance "
           "alone separates them (WaiterWorld.take_d, the difficult passers' distance).",
    "16b": "As 16a, for the info robot's corridor (InfoWorld).",
    "17": "With the distance heuristic the interaction is the end of a 5 s stay within 1 m, so "
          "coffee advances include that stay; in the robot scenarios the operating threshold "
          "(recall >= 0.95) is reached late when positives are few. Random scores cross early "
          "and have large advances, so advance is only meaningful beside precision.",
}
