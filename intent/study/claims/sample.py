"""The claims on sample-level results (02 feature ablation, 03 per-bin AUROC) and on the
self-labels (01)."""
from __future__ import annotations

from typing import Callable

from .. import paper
from .base import (CHANCE_TOL, CONTROL, EQUIVALENCE_MARGIN, DISTANCE_SETS, FAR_BINS, LABEL_MIN_PRECISION,
                   LABEL_MIN_RECALL, MARGIN, NEAR_BINS, POOR_SETS, RICH_SETS, SAMPLE_CONTROLS,
                   STATIC_MODELS,
                   TABLE2_MIN_SHARE_IN_CI, ClaimRow, _above_chance, ci_pair, _ci_text, fmt, get_at, _mean,
                   _median, num, _p)


# ------------------------------------------------------------------------------------------
# sample level: 02 and 03
# ------------------------------------------------------------------------------------------

def c_static_distance_chance(heads, rich: str = "f5"):
    """Claim 1. ``rich``: the feature set of the positive control (the same static models on
    it must not be near chance): f5 on the simulated data, f3 on position-only recordings."""
    nb = "03-per-bin-auroc"
    c = ClaimRow("1", "Within a distance bin, distance alone (f1) is near chance for the static "
               "models (LC, RF, MLP)", nb, "AUROC always close to 0.5 (Fig. 3)",
               f"every static model's mean per-bin AUROC within 0.5 +- {CHANCE_TOL}",
               tolerance=CHANCE_TOL, paper_value=0.5, kind="near chance")
    pm = get_at(heads, nb, "per_bin_mean") or {}

    def dev(fs):
        vals = {m: num((pm.get(m) or {}).get(fs)) for m in STATIC_MODELS}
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
                  ", ".join(f"{m.upper()} {fmt(v)}" for m, v in pos[1].items()))
    worst = max(got[1].values(), key=lambda v: abs(v - 0.5))
    return c.done(worst, ", ".join(f"{m.upper()} {fmt(v)}" for m, v in got[1].items())
                  + f" (max |AUROC - 0.5| = {got[0]:.3f})", got[0] <= CHANCE_TOL)


def c_static_distance_chance_positions(heads):
    """Claim 1 on position-only data: the positive control is the static models on f3."""
    return c_static_distance_chance(heads, rich="f3")


def _position_adds(c: ClaimRow, heads, models) -> dict:
    pm = get_at(heads, "03-per-bin-auroc", "per_bin_mean") or {}
    f1 = {m: num((pm.get(m) or {}).get("f1")) for m in models}
    f3 = {m: num((pm.get(m) or {}).get("f3")) for m in models}
    if None in f1.values() or None in f3.values():
        return c.missing()
    for name in SAMPLE_CONTROLS:
        cv = num((pm.get(name) or {}).get(CONTROL))
        if cv is not None:
            gain = min(cv - f1[m] for m in models)
            c.control(f"{name} in place of f3", gain, gain >= MARGIN,
                      f"{fmt(cv)}; smallest gain over f1 {gain:+.3f}")
    gains = {m: f3[m] - f1[m] for m in models}
    worst = min(gains.values())
    return c.done(worst, "; ".join(f"{m.upper()} f1 {f1[m]:.3f} -> f3 {f3[m]:.3f} "
                                   f"({gains[m]:+.3f})" for m in models), worst >= MARGIN)


def c_position_adds_lstm(heads):
    c = ClaimRow("18a", "The position (x, y) adds to distance alone for the LSTM (f3 beats f1)",
               "03-per-bin-auroc", "f3 above f1 for the LSTM (Fig. 3)",
               f"LSTM mean per-bin AUROC on f3 above that on f1 by at least {MARGIN}",
               tolerance=MARGIN, kind="better than")
    return _position_adds(c, heads, ("lstm",))


def c_position_adds_every_model(heads):
    c = ClaimRow("18b", "The position (x, y) adds to distance alone for every model (f3 beats "
               "f1)", "03-per-bin-auroc", "f3 above f1 for every model (Fig. 3)",
               f"for each of LC, RF, MLP and LSTM, mean per-bin AUROC on f3 above that on f1 by "
               f"at least {MARGIN}", tolerance=MARGIN, kind="better than")
    return _position_adds(c, heads, paper.PAPER_MODELS)


def _richer_rule(grid_rich: dict, grid_poor: dict):
    """For every model: each rich value beats every poor value by at least MARGIN. Returns
    (smallest margin, cells passing, cells) over the keys both grids hold, or None."""
    margins = []
    for m, rich in grid_rich.items():
        poor = grid_poor.get(m)
        if poor is None:
            continue
        for b in range(min(len(x) for x in rich + poor)):
            r = [num(x[b]) for x in rich]
            p = [num(x[b]) for x in poor]
            if None in r or None in p:
                continue
            margins.append(min(r) - max(p))
    if not margins:
        return None
    return min(margins), sum(m >= MARGIN for m in margins), len(margins)


def _rich_poor(source: Callable[[str, str], list | None], models, subst=None):
    rich, poor = {}, {}
    for m in models:
        r = [subst or source(m, f) for f in RICH_SETS]
        p = [source(m, f) for f in POOR_SETS]
        if all(x is not None for x in r + p):
            rich[m], poor[m] = r, p
    return rich, poor


def _richer(c: ClaimRow, src):
    """The richer-features rule on ``src(model, feature set) -> list of AUROCs``, with random
    scores, time since start and the presence cues in place of f4-f6 as controls. Returns (smallest margin,
    cells passing, cells), rich, poor -- or None when a model lacks a number."""
    rich, poor = _rich_poor(src, paper.PAPER_MODELS)
    if len(rich) < len(paper.PAPER_MODELS):
        return None
    for name in SAMPLE_CONTROLS:
        sub = src(name, CONTROL)
        if sub is not None:
            r2 = _richer_rule(*_rich_poor(src, paper.PAPER_MODELS, sub))
            c.control(f"{name} in place of f4-f6", r2[1] / r2[2], r2[1] == r2[2],
                      f"{r2[1]} of {r2[2]} cells; smallest margin {r2[0]:+.3f}")
    return _richer_rule(rich, poor), rich, poor


def c_richer_features_per_bin(heads):
    nb = "03-per-bin-auroc"
    c = ClaimRow("2", "Richer features yield better results, consistently over all the models "
               "and distances", nb, "richer features better, all models and distances (Fig. 3)",
               f"in every model x distance bin, each of f4, f5, f6 beats both f1 and f3 by at "
               f"least {MARGIN}", tolerance=MARGIN, kind="better than")
    pb = get_at(heads, nb, "per_bin_auroc") or {}
    got = _richer(c, lambda m, f: (pb.get(m) or {}).get(f))
    if got is None:
        return c.missing()
    (worst, n_ok, n), _, _ = got
    return c.done(n_ok / n, f"{n_ok} of {n} model x bin cells (smallest margin {worst:+.3f})",
                  n_ok == n)


def c_richer_features_mean(heads):
    nb = "03-per-bin-auroc"
    c = ClaimRow("2b", "Richer features yield better results for every model (mean over the "
               "distance bins)", nb, "richer features better (Fig. 3)",
               f"for every model, each of f4, f5, f6 beats both f1 and f3 by at least {MARGIN} "
               "(mean per-bin AUROC)", tolerance=MARGIN, kind="better than")
    pm = get_at(heads, nb, "per_bin_mean") or {}
    got = _richer(c, lambda m, f: (None if num((pm.get(m) or {}).get(f)) is None
                                   else [num((pm.get(m) or {}).get(f))]))
    if got is None:
        return c.missing()
    (worst, n_ok, n), rich, poor = got
    parts = [f"{m.upper()} f1/f3 {fmt(poor[m][0][0], 2)}/{fmt(poor[m][1][0], 2)} -> f4/f5/f6 "
             + "/".join(fmt(x[0], 2) for x in rich[m]) for m in rich]
    return c.done(worst, "; ".join(parts) + f" (smallest margin {worst:+.3f})", n_ok == n)


def c_lstm_f1(heads):
    nb = "03-per-bin-auroc"
    c = ClaimRow("3", "The LSTM beats chance on distance alone (f1), through its history", nb,
               "significantly better than chance (Fig. 3)",
               "LSTM f1 mean per-bin AUROC: 95% bootstrap CI above 0.5 (without a CI: above "
               f"0.5 + {CHANCE_TOL}), and above the best static model on f1 (no history) by at "
               f"least {MARGIN}", tolerance=MARGIN, paper_value=None, kind="better than chance")
    pm, pci = get_at(heads, nb, "per_bin_mean") or {}, get_at(heads, nb, "per_bin_mean_ci") or {}
    v = num((pm.get("lstm") or {}).get("f1"))
    st = [(m, num((pm.get(m) or {}).get("f1"))) for m in STATIC_MODELS]
    st = [(m, x) for m, x in st if x is not None]
    if v is None or not st:
        return c.missing()
    m_best, x_best = max(st, key=lambda t: t[1])

    def rule(val, ci):
        above = _above_chance(val, ci)
        return None if above is None else bool(above and val - x_best >= MARGIN)

    for name in SAMPLE_CONTROLS:
        cv = num((pm.get(name) or {}).get(CONTROL))
        if cv is not None:
            cci = (pci.get(name) or {}).get(CONTROL)
            c.control(f"{name} in place of LSTM f1", cv, rule(cv, cci),
                      f"{_ci_text(cv, cci)}; {cv - x_best:+.3f} over {m_best.upper()} f1")
    ci = (pci.get("lstm") or {}).get("f1")
    return c.done(v, f"{_ci_text(v, ci)}; {v - x_best:+.3f} over the best static model on f1 "
                  f"({m_best.upper()} {x_best:.3f})", rule(v, ci), ci=ci)


def _near_far(bins):
    near = _mean([num(bins[i]) for i in NEAR_BINS]) if bins else None
    far = _mean([num(bins[i]) for i in FAR_BINS]) if bins else None
    return (None if near is None or far is None else far - near), near, far


def c_close_harder(heads):
    nb = "03-per-bin-auroc"
    c = ClaimRow("4", "With rich features, close range is harder than far range", nb,
               "lower AUROC at short distances (Fig. 3)",
               f"with f5, AUROC averaged over the models in the bins below 1 m is lower than in "
               f"the bins at 2.5 m and beyond by at least {MARGIN}", tolerance=MARGIN,
               kind="better than")
    pb = get_at(heads, nb, "per_bin_auroc") or {}
    rows = [(pb.get(m) or {}).get("f5") for m in paper.PAPER_MODELS]
    rows = [r for r in rows if isinstance(r, list) and len(r) == 7]
    if not rows:
        return c.missing()
    avg = [_mean([num(r[i]) for r in rows]) for i in range(7)]
    gap, near, far = _near_far(avg)
    if gap is None:
        return c.missing()
    for name in SAMPLE_CONTROLS:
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
    c = ClaimRow("5", "Pooled over all samples, AUROC is above 0.9 with the distance-bearing "
               "feature sets", nb, f"median {pmed:.3f} of Table 2 (those cells); abstract: > "
               f"{paper.HEADLINE_AUROC_MIN}",
               f"median pooled AUROC over the 4 models x {{{', '.join(DISTANCE_SETS)}}} above "
               f"{paper.HEADLINE_AUROC_MIN}", paper_value=pmed, kind="better than chance")
    pa = get_at(heads, nb, "pooled_auroc") or {}
    vals = [num((pa.get(m) or {}).get(f)) for m in paper.PAPER_MODELS for f in DISTANCE_SETS]
    vals = [v for v in vals if v is not None]
    if not vals:
        return c.missing()
    for name in SAMPLE_CONTROLS:
        cv = num((pa.get(name) or {}).get(CONTROL))
        if cv is not None:
            c.control(name, cv, cv > paper.HEADLINE_AUROC_MIN, fmt(cv))
    med = _median(vals)
    return c.done(med, f"median {med:.3f} (range {min(vals):.3f}-{max(vals):.3f}, "
                  f"{len(vals)} cells)", med > paper.HEADLINE_AUROC_MIN)


def c_table2_cells(heads):
    nb = "02-feature-ablation"
    c = ClaimRow("5b", "Table 2 is reproduced cell by cell", nb,
               "24 pooled AUROCs (Table 2)",
               f"the paper's value lies inside our 95% CI in at least "
               f"{TABLE2_MIN_SHARE_IN_CI:.0%} of the 24 model x feature-set cells",
               kind="about")
    pci = get_at(heads, nb, "pooled_auroc_ci") or {}
    pa = get_at(heads, nb, "pooled_auroc") or {}
    t2 = paper.TABLE2_POOLED_AUROC
    inside, diffs, n = 0, [], 0
    for m in paper.PAPER_MODELS:
        for f in paper.PAPER_FEATURE_SETS:
            ci = ci_pair((pci.get(m) or {}).get(f))
            v = num((pa.get(m) or {}).get(f))
            if ci is None or v is None:
                continue
            n += 1
            inside += ci[0] <= t2[m][f] <= ci[1]
            diffs.append(abs(v - t2[m][f]))
    if n < 24:
        return c.missing("needs the 24 cells with bootstrap intervals (none in quick mode)")
    rci = ci_pair((pci.get("random") or {}).get(CONTROL))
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
    c = ClaimRow("13", "The LSTM does not benefit from explicit velocity (f6 vs f5)", nb,
               "the LSTM does not benefit from the explicit velocity: it infers it from the "
               "positions (sec. 4.1.1)",
               f"equivalence of LSTM f6 and f5 (mean per-bin AUROC) within +/-{EQUIVALENCE_MARGIN}"
               ": two one-sided paired-bootstrap tests at 5% (the 90% interval of f6 - f5 inside "
               "the margin); the 95% interval is shown beside it", tolerance=EQUIVALENCE_MARGIN,
               kind="no difference")
    vt = get_at(heads, nb, "velocity_test") or {}

    def reading(t):
        eq = (t or {}).get("equivalence") or {}
        d, lo, hi = num((t or {}).get("difference")), num(eq.get("low")), num(eq.get("high"))
        if d is None or lo is None or hi is None or num(eq.get("margin")) is None:
            return None
        m = float(eq["margin"])
        text = (f"{d:+.3f} ({eq.get('level', 0.9):.0%} CI {lo:+.3f} to {hi:+.3f}, TOST p "
                f"{_p(eq.get('p'), t.get('n_boot'))}; 95% CI {fmt(num(t.get('low')))} to "
                f"{fmt(num(t.get('high')))})")
        return d, -m < lo and hi < m, text

    got = reading(vt.get("lstm"))
    if got is None:
        return c.missing("needs the paired bootstrap with its equivalence test")
    mc = reading(vt.get("mlp"))
    if mc is not None:
        c.control("positive control: MLP f6 - f5 (no history, velocity is new information)",
                  mc[0], mc[1], mc[2])
    lt = vt["lstm"]
    return c.done(got[0], got[2], got[1], ci=[lt.get("low"), lt.get("high")])


def c_lstm_far(heads):
    nb = "03-per-bin-auroc"
    c = ClaimRow("14", "The LSTM on f5 is the most promising model at the far bins", nb,
               "LSTM on f5 most promising, in particular at higher distances (sec. 4.1.1)",
               "mean AUROC of the bins at 2.5 m and beyond: LSTM f5 at least that of LC, RF and "
               "MLP on f5", kind="better than")
    pb = get_at(heads, nb, "per_bin_auroc") or {}

    def far(bins):
        return _mean([num(bins[i]) for i in FAR_BINS]) if isinstance(bins, list) \
            and len(bins) == 7 else None

    v = far((pb.get("lstm") or {}).get("f5"))
    others = {m: far((pb.get(m) or {}).get("f5")) for m in STATIC_MODELS}
    if v is None or None in others.values():
        return c.missing()
    best = max(others.values())
    for name in SAMPLE_CONTROLS:
        cv = far((pb.get(name) or {}).get(CONTROL))
        if cv is not None:
            c.control(f"{name} in place of LSTM f5", cv, cv >= best, fmt(cv))
    return c.done(v - best, f"LSTM {v:.3f}; " + ", ".join(
        f"{m.upper()} {x:.3f}" for m, x in others.items()), v >= best)


# ------------------------------------------------------------------------------------------
# labels: 01
# ------------------------------------------------------------------------------------------

def c_labels(heads):
    nb = "01-labeling"
    c = ClaimRow("15", "The self-labelling heuristic is very effective (1 m / 5 s)", nb,
               "we empirically verified that such criterion is very effective as a proxy to "
               "detect actual interactions (sec. 3.1)",
               f"precision >= {LABEL_MIN_PRECISION} and recall >= {LABEL_MIN_RECALL} of the "
               "self-labels against the simulator's ground truth", kind="quality")
    lq = get_at(heads, nb, "label_quality") or {}
    st = lq.get("heuristic") or {}
    p, r = num(st.get("precision")), num(st.get("recall"))
    if p is None or r is None:
        return c.missing("needs ground truth (simulated data only)")

    def rule(x):
        return num(x.get("precision")) is not None and \
            x["precision"] >= LABEL_MIN_PRECISION and (x.get("recall") or 0) >= LABEL_MIN_RECALL

    for name, label in (("reach_1m", "any approach within 1 m (no 5 s stay)"),
                        ("random", "random labels at the same positive rate")):
        x = lq.get(name) or {}
        if num(x.get("precision")) is not None:
            c.control(label, x["precision"], rule(x),
                      f"precision {fmt(x['precision'])}, recall {fmt(num(x.get('recall')))}")
    return c.done(p, f"precision {p:.3f}, recall {r:.3f} ({st.get('n_positive')} labelled "
                  "positive)", rule(st))


# ------------------------------------------------------------------------------------------
