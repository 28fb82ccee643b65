"""The simulator's worlds: its uncertain assumptions as ranges with sources
(:mod:`intent.simulate.assumptions`), shown in report 00 beside the statistics of the real
recordings that bear on them; and what a family of worlds says of a claim: how often it holds
(:func:`verdicts_over_worlds`) and which assumption decides its statistic (:func:`decided_by`)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..pedestrians import load_real, walking_stats
from ..simulate.assumptions import ASSUMPTIONS


def recording_statistics(real: dict | None = None) -> dict:
    """The statistics :attr:`Assumption.recording_stat` names, over the real pedestrian
    recordings (``real``: name -> track table, default :func:`intent.pedestrians.load_real`):
    ``speed_median_mps`` (median walking speed, m/s) and ``stop_median_s`` (median stop, s),
    each as ``{"value": v, "text": "..."}`` naming the sets; empty where none is there."""
    real = load_real() if real is None else real
    if not real:
        return {}
    st = {name: walking_stats(tr) for name, tr in real.items()}
    out = {}
    for key, stat, unit in (("speed_median_mps", "speed_mps", "m/s"),
                            ("stop_median_s", "stop_s", "s")):
        per = {n: float(np.median(s[stat])) for n, s in st.items() if len(s[stat])}
        if per:
            allv = np.concatenate([s[stat] for s in st.values() if len(s[stat])])
            out[key] = {"value": float(np.median(allv)),
                        "text": f"{np.median(allv):.2f} {unit} pooled; " + ", ".join(
                            f"{n} {v:.2f}" for n, v in per.items())}
    return out


#: how a range is built from the recordings (:func:`ranges_from_recordings`): statistic name
#: -> (the per-track-table statistic, its unit, the rounding step of the range, how its ends
#: are read: "per-set medians" spans the sets' medians, "median to upper quartile" the pooled
#: median to the pooled upper quartile)
RECORDED_RANGES = {"speed_median_mps": ("speed_mps", "m/s", 0.05, "per-set medians"),
                   "stop_median_s": ("stop_s", "s", 0.5, "median to upper quartile")}


def _outward(lo: float, hi: float, step: float) -> tuple[float, float]:
    return (round(float(np.floor(lo / step + 1e-9) * step), 6),
            round(float(np.ceil(hi / step - 1e-9) * step), 6))


def ranges_from_recordings(real: dict | None = None) -> dict:
    """The range (low, high, in the statistic's unit) the real recordings give each
    :attr:`Assumption.recording_stat` of :data:`RECORDED_RANGES`, rounded outward to its step:
    walking speed spans the per-set medians; a stop runs from the pooled median to the pooled
    upper quartile. ``real`` as in :func:`recording_statistics`; empty without recordings."""
    real = load_real() if real is None else real
    st = [walking_stats(tr) for tr in real.values()]
    out = {}
    for key, (stat, _, step, how) in RECORDED_RANGES.items():
        per = [s[stat] for s in st if len(s[stat])]
        if not per:
            continue
        if how == "per-set medians":
            meds = [float(np.median(v)) for v in per]
            out[key] = _outward(min(meds), max(meds), step)
        else:
            q50, q75 = np.quantile(np.concatenate(per), [0.5, 0.75])
            out[key] = _outward(float(q50), float(q75), step)
    return out


def assumptions_table(real: dict | None = None) -> pd.DataFrame:
    """One row per simulator assumption: the field it sets, default, range and unit, what it
    is, the source (kind and text), the claims its default was set with in view, the scenarios
    whose data it reaches (:attr:`Assumption.scenarios`), and the real
    recordings' statistic beside it where one bears on it with the range they give
    (:func:`ranges_from_recordings`; ``real`` as in :func:`recording_statistics`)."""
    real = load_real() if real is None else real
    stats = recording_statistics(real)
    built = ranges_from_recordings(real)
    rows = []
    for a in ASSUMPTIONS:
        end = "" if a.part is None else ("[min]" if a.part == 0 else "[max]")
        rec = stats.get(a.recording_stat, {}).get("text", "recordings absent") \
            if a.recording_stat else ""
        rows.append({"assumption": a.name, "sets": f"{a.world}.{a.field}{end}",
                     "default": a.default, "range": f"{a.low:g}-{a.high:g}", "unit": a.unit,
                     "what": a.what, "source kind": a.source_kind, "source": a.source,
                     "set with claims in view": ", ".join(a.in_view) or "none",
                     "read by": ", ".join(a.scenarios),
                     "real recordings": rec,
                     "range the recordings give": ("{:g}-{:g}".format(*built[a.recording_stat])
                                                   if a.recording_stat in built else "")})
    return pd.DataFrame(rows).set_index("assumption")


def assumptions_headline() -> list[dict]:
    """The registry as JSON-able records (report 00's headline)."""
    return [{"name": a.name, "sets": f"{a.world}.{a.field}", "part": a.part,
             "default": a.default, "low": a.low, "high": a.high, "unit": a.unit,
             "source_kind": a.source_kind, "in_view": list(a.in_view),
             "scenarios": list(a.scenarios)} for a in ASSUMPTIONS]


#: the verdicts a claim can take in one world (intent.study.claims)
WORLD_VERDICTS = ("holds", "not informative", "fails", "not available")


def share_interval(k: int, n: int, level: float = 0.95) -> list | None:
    """The exact (Clopper-Pearson) ``level`` interval ``[low, high]`` of the share behind ``k``
    of ``n`` (``scipy.stats.binomtest(k, n).proportion_ci(method="exact")``); None for
    ``n`` = 0."""
    if int(n) <= 0:
        return None
    from scipy.stats import binomtest      # here: scipy.stats is slow to import

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method="exact")
    return [float(ci.low), float(ci.high)]


def verdicts_over_worlds(verdicts) -> dict:
    """``{"n", "holds", "not informative", "fails", "not available", "holds_ci"}``: how many
    of the worlds' verdicts (one per world, as the claims table writes them) fall in each, and
    the 95% Clopper-Pearson interval of the share of worlds in which the claim holds
    (:func:`share_interval`: "holds" of "n"); a verdict outside :data:`WORLD_VERDICTS` is a
    ValueError naming it."""
    verdicts = list(verdicts)
    bad = sorted({v for v in verdicts if v not in WORLD_VERDICTS})
    if bad:
        raise ValueError(f"verdicts_over_worlds: unknown verdict(s) {bad}; valid: "
                         f"{', '.join(WORLD_VERDICTS)}")
    out = {"n": len(verdicts), **{k: sum(v == k for v in verdicts) for k in WORLD_VERDICTS}}
    out["holds_ci"] = share_interval(out["holds"], out["n"])
    return out


def _centred_ranks(a: np.ndarray) -> np.ndarray:
    from scipy.stats import rankdata       # here: scipy.stats is slow to import

    r = rankdata(a, axis=0)
    return r - r.mean(axis=0)


def _spearman_columns(rx: np.ndarray, ry: np.ndarray) -> np.ndarray:
    """Spearman's rho of each row of ``ry`` (centred ranks of a statistic, one row per
    permutation, or one vector) with each column of ``rx`` (centred ranks of the design); NaN
    for a constant column."""
    ry = np.atleast_2d(ry)
    den = np.sqrt(np.outer((ry ** 2).sum(axis=1), (rx ** 2).sum(axis=0)))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, ry @ rx / den, np.nan)


def deciding_test(design: pd.DataFrame, statistic, *, n_perm: int = 2000,
                  seed: int = 0) -> dict:
    """The test behind :func:`decided_by`, uncorrected for other claims: ``{"name", "rho",
    "p", "candidates"}`` (the column of ``design`` with the largest |Spearman rho| with
    ``statistic``, its rho, the permutation p-value of the maximum over all columns, the number
    of columns), or ``{"why": ...}`` when there is nothing to test (fewer than 4 worlds with a
    statistic, a constant statistic, no column)."""
    y = np.asarray(statistic, dtype=float)
    if len(y) != len(design):
        raise ValueError(f"decided_by: {len(y)} statistics for {len(design)} worlds")
    ok = np.isfinite(y)
    X = design.to_numpy(dtype=float)[ok]
    y = y[ok]
    if design.shape[1] == 0:
        return {"why": "no candidate assumption"}
    if len(y) < 4:
        return {"why": f"{len(y)} worlds with a statistic (at least 4 are needed)"}
    if np.ptp(y) == 0:
        return {"why": "the statistic is the same in every world"}
    rx, ry = _centred_ranks(X), _centred_ranks(y)
    rho = _spearman_columns(rx, ry)[0]
    if not np.isfinite(rho).any():
        return {"why": "every candidate is constant over these worlds"}
    best = int(np.nanargmax(np.abs(rho)))
    null = _null_max_rho(rx, ry, n_perm, np.random.default_rng(seed))
    return {"name": str(design.columns[best]), "rho": float(rho[best]),
            "p": _permutation_p(abs(rho[best]), null), "candidates": int(design.shape[1])}


def _null_max_rho(rx: np.ndarray, ry: np.ndarray, n_perm: int, rng) -> np.ndarray:
    """The largest |rho| over the design's columns (centred ranks ``rx``) under ``n_perm``
    permutations of the statistic's centred ranks ``ry`` (permuting a statistic permutes its
    ranks: the design's are computed once)."""
    perms = np.array([rng.permutation(ry) for _ in range(int(n_perm))])
    return np.nanmax(np.abs(_spearman_columns(rx, perms)), axis=1)


def _permutation_p(top: float, null: np.ndarray) -> float:
    """The permutation p-value of the observed maximum ``top`` against its ``null`` sample."""
    return float((1 + np.sum(null >= top - 1e-12)) / (1 + len(null)))


def decided_by(design: pd.DataFrame, statistic, *, n_perm: int = 2000, seed: int = 0,
               alpha: float = 0.05):
    """The assumption whose values best predict a claim's statistic across worlds.

    ``design``: one row per world, one column per swept assumption (the output of
    :func:`intent.simulate.assumptions.family_design` without its seed columns: the claim's
    candidates); ``statistic``: the claim's measured value in each world (same order; NaN
    where the claim was not available: those worlds are left out). The candidate is the column
    with the largest |Spearman rho|; its p-value is that of the maximum over *all* columns under
    ``n_perm`` permutations of the statistic across worlds (so it is corrected for the number
    of assumptions swept, not for the other claims: :func:`false_discovery` is). Returns
    ``[name, rho, p]`` when p < ``alpha``, else ``"none"`` (also with fewer than 4 worlds or a
    constant statistic)."""
    t = deciding_test(design, statistic, n_perm=n_perm, seed=seed)
    return [t["name"], t["rho"], t["p"]] if "p" in t and t["p"] < alpha else "none"


def false_discovery(tests: dict, alpha: float = 0.05) -> dict:
    """Benjamini-Hochberg control of the false-discovery rate over ``tests`` (key -> a record
    of :func:`deciding_test`): every record with a p-value gains ``q`` (its BH-adjusted value,
    ``scipy.stats.false_discovery_control``, over all the records with one) and
    ``decided_by``: ``[name, rho, p, q]`` when q < ``alpha``, else ``"none"``; the others
    ``decided_by`` ``"none"``. Returns a new dict."""
    from scipy.stats import false_discovery_control

    keys = [k for k, t in tests.items() if "p" in t]
    q = false_discovery_control([tests[k]["p"] for k in keys], method="bh") if keys else []
    out = {k: {**t, "decided_by": "none"} for k, t in tests.items()}
    for k, qk in zip(keys, q):
        t = out[k]
        t["q"] = float(qk)
        if t["q"] < alpha:
            t["decided_by"] = [t["name"], t["rho"], t["p"], t["q"]]
    return out


def noise_false_hits(design: pd.DataFrame, tests: list[tuple[list[str], np.ndarray]], *,
                     n_draws: int = 100, n_perm: int = 2000, alpha: float = 0.05,
                     seed: int = 0) -> dict:
    """How often :func:`deciding_test` and :func:`false_discovery` name an assumption when none
    decides anything, on this design. ``tests``: per claim and view tested, its candidate
    columns of ``design`` and its statistic over the worlds (NaN where it had none). Under the
    null that no assumption decides it, the statistic's ranks are exchangeable across its
    worlds: each of ``n_draws`` draws permutes every test's own centred ranks (its ties kept),
    takes the largest |Spearman rho| over the test's candidates, its permutation p-value
    against the test's null (``n_perm`` permutations, drawn as :func:`deciding_test` draws them;
    one null sample per test, shared by the draws) and corrects the draw's tests together
    (Benjamini-Hochberg). A test :func:`deciding_test` would not run (fewer than 4 worlds, a
    constant statistic, no candidate or only constant ones) is left out. Returns ``{"draws",
    "tests", "alpha", "any_hit_share"}`` (the share of draws naming at least one assumption,
    with its 95% Clopper-Pearson interval ``any_hit_ci``, conditional on the tests' null
    samples: with every null true, Benjamini-Hochberg keeps the share at most about
    ``alpha``), ``"hits_per_draw"`` (the mean number named) and ``"uncorrected_share"`` (the
    share of tests with p < ``alpha`` before the correction: about ``alpha`` for a valid
    permutation test)."""
    rng = np.random.default_rng(seed)
    prepared = []
    for cols, statistic in tests:
        y = np.asarray(statistic, dtype=float)
        ok = np.isfinite(y)
        if not cols or ok.sum() < 4 or np.ptp(y[ok]) == 0:
            continue
        rx = _centred_ranks(design[list(cols)].to_numpy(dtype=float)[ok])
        if not ((rx ** 2).sum(axis=0) > 0).any():
            continue
        ry = _centred_ranks(y[ok])
        prepared.append((rx, ry, _null_max_rho(rx, ry, n_perm, rng)))
    any_hit, hits, raw = 0, 0, 0
    for _ in range(int(n_draws)):
        results = {}
        for i, (rx, ry, null) in enumerate(prepared):
            rho = _spearman_columns(rx, rng.permutation(ry))[0]
            results[i] = {"name": "", "rho": 0.0, "p": _permutation_p(np.nanmax(np.abs(rho)),
                                                                     null)}
        named = sum(t["decided_by"] != "none" for t in false_discovery(results, alpha).values())
        any_hit += named > 0
        hits += named
        raw += sum(t["p"] < alpha for t in results.values())
    n_tests = len(prepared) * int(n_draws)
    return {"draws": int(n_draws), "tests": len(prepared), "alpha": alpha,
            "any_hit_share": any_hit / n_draws if n_draws and prepared else None,
            "any_hit_ci": share_interval(any_hit, int(n_draws)) if prepared else None,
            "hits_per_draw": hits / n_draws if n_draws and prepared else None,
            "uncorrected_share": raw / n_tests if n_tests else None}


#: inverse L2 penalty of the flip point's logistic slope (the parameter scaled to 0-1): weak
#: enough to leave an overlapping fit near its maximum likelihood, finite under separation
FLIP_C = 100.0


def _logistic(u: np.ndarray, y: np.ndarray, c: float = FLIP_C) -> tuple[float, float]:
    """Intercept and slope of a logistic regression of ``y`` (0/1) on ``u``, the slope
    L2-penalised by 1 / (2 ``c``) (the intercept not), by Newton's method."""
    X = np.column_stack([np.ones_like(u), u])
    pen = np.array([0.0, 1.0 / c])
    b = np.zeros(2)
    for _ in range(100):
        p = 1.0 / (1.0 + np.exp(-(X @ b)))
        grad = X.T @ (p - y) + pen * b
        hess = (X * (p * (1 - p))[:, None]).T @ X + np.diag(pen) + 1e-12 * np.eye(2)
        step = np.linalg.solve(hess, grad)
        b -= step
        if np.abs(step).max() < 1e-10:
            break
    return float(b[0]), float(b[1])


def _crossing(u: np.ndarray, y: np.ndarray) -> float | None:
    """Where a logistic fit of ``y`` (0/1) on ``u`` (the parameter scaled to its range, 0-1)
    crosses 0.5, in ``u``; None when the fit is flat. The slope is L2-penalised
    (:func:`_logistic`, :data:`FLIP_C`), so a verdict that separates the worlds perfectly
    still has a finite fit."""
    b0, b1 = _logistic(u, y)
    return None if abs(b1) < 1e-9 else -b0 / b1


def flip_point(x, verdicts, low: float, high: float, *, n_boot: int = 200,
               seed: int = 0) -> dict:
    """The value of a parameter (``x``, one per world, in its unit; its range ``low`` -
    ``high``) at which a claim's verdict turns: a logistic fit of "holds" (1) against the other
    judged verdicts (0; "not available" worlds are left out) crosses 0.5 there
    (:func:`_crossing`). Returns ``{"at", "ci", "holds_when", "boot"}``: ``at`` the crossing
    (None when it falls outside the range), ``holds_when`` "above" or "below" it (the side
    where the fit exceeds 0.5), ``ci`` the 2.5-97.5 percentiles of the crossing over ``n_boot``
    resamples of the worlds (only those with both outcomes and a crossing inside the range;
    None with fewer than 20 such), ``boot`` how many they were; or ``{"why": ...}`` when the
    verdict does not turn over these worlds."""
    x = np.asarray(x, dtype=float)
    v = np.asarray(list(verdicts), dtype=object)
    ok = (v != "not available") & np.isfinite(x)
    y = (v[ok] == "holds").astype(int)
    if len(set(y)) < 2:
        return {"why": "holds in all or none of the worlds judged"}
    span = float(high - low) or 1.0
    u = (x[ok] - low) / span
    at = _crossing(u, y)
    inside = at is not None and 0.0 <= at <= 1.0
    slope = _logistic(u, y)[1]
    rng = np.random.default_rng(seed)
    boot = []
    for _ in range(int(n_boot)):
        i = rng.integers(0, len(y), len(y))
        if len(set(y[i])) == 2:
            b = _crossing(u[i], y[i])
            if b is not None and 0.0 <= b <= 1.0:
                boot.append(low + b * span)
    ci = [float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))] \
        if len(boot) >= 20 else None
    return {"at": float(low + at * span) if inside else None, "ci": ci,
            "holds_when": "above" if slope > 0 else "below", "boot": len(boot)}


def attach_worlds(claims: list[dict], worlds_headline: dict | None) -> list[dict]:
    """The claims table (:func:`intent.study.claims.evaluate_claims`) with each row's counts
    over the worlds of report 10 (``worlds_headline``: its headline, None when it did not run):
    ``row["worlds"]`` for the paper's view and ``row["anticipation"]["worlds"]`` for the view
    before arrival (``{"n", "holds", "not informative", "fails", "not available",
    "decided_by"}``), None where the family has no reading; ``row["worlds_not_computed"]``
    says why for the claims the reduced protocol does not compute; ``row["seed_noise"]`` the
    worlds beside world 0's seed spread (with the main run's margin, ``main_run``). Changes
    ``claims`` in place and returns it."""
    summary = (worlds_headline or {}).get("claims") or {}
    for row in claims:
        e = summary.get(str(row["id"])) or {}
        row["worlds"] = e.get("worlds")
        if e.get("seed_noise"):
            row["seed_noise"] = e["seed_noise"]
        if e.get("not_computed"):
            row["worlds_not_computed"] = e["not_computed"]
        if isinstance(row.get("anticipation"), dict):
            row["anticipation"]["worlds"] = (e.get("anticipation") or {}).get("worlds")
    return claims


def seed_spread_text(noise: dict | None) -> str:
    """The main run's verdict beside world 0's seed spread, for the verdict cell: "margin
    +0.008 from the threshold, within world 0's seed spread (+-0.045, reduced protocol)", ""
    where not judged."""
    m = (noise or {}).get("main_run")
    if not m:
        return ""
    where = "within" if m["within_seed_spread"] else "beyond"
    return (f"margin {m['margin']:+.3f} from the threshold, {where} world 0's seed spread "
            f"(+-{noise['half_range']:.3f}, reduced protocol)")


def decided_text(d) -> str:
    """What decides a claim, as text: "X (rho +0.81, p 0.004, q 0.030)" (``d``: ``[name, rho,
    p]`` or ``[name, rho, p, q]``, see :func:`false_discovery`), "" for "none"."""
    if not isinstance(d, (list, tuple)):
        return ""
    q = f", q {d[3]:.3f}" if len(d) > 3 else ""
    return f"{d[0]} (rho {d[1]:+.2f}, p {d[2]:.3f}{q})"


def share_text(w: dict) -> str:
    """"k of N (95% CI lo-hi)" of the worlds in which a claim holds (``w``: counts of
    :func:`verdicts_over_worlds`)."""
    ci = w.get("holds_ci") or share_interval(w["holds"], w["n"])
    return f"{w['holds']} of {w['n']}" + (f" (95% CI {ci[0]:.2f}-{ci[1]:.2f})" if ci else "")


def worlds_text(w: dict | None) -> str:
    """One line for a verdict cell: "holds in k of N worlds (95% CI lo-hi; not informative m,
    fails f, not available a); decided by X (rho, p, q)", or "" without a family. The interval
    is the Clopper-Pearson interval of the share of worlds in which the claim holds."""
    if not w:
        return ""
    ci = w.get("holds_ci") or share_interval(w["holds"], w["n"])
    parts = [f"95% CI {ci[0]:.2f}-{ci[1]:.2f}"] if ci else []
    rest = ", ".join(f"{k} {w[k]}" for k in ("not informative", "fails", "not available")
                     if w.get(k))
    parts += [rest] if rest else []
    by = decided_text(w.get("decided_by", "none"))
    return (f"holds in {w['holds']} of {w['n']} worlds"
            + (f" ({'; '.join(parts)})" if parts else "") + (f"; decided by {by}" if by else ""))


__all__ = ["attach_worlds", "worlds_text", "recording_statistics", "ranges_from_recordings",
           "RECORDED_RANGES", "assumptions_table",
           "assumptions_headline", "WORLD_VERDICTS", "verdicts_over_worlds", "decided_by",
           "deciding_test", "false_discovery", "share_interval", "share_text", "decided_text",
           "flip_point", "noise_false_hits", "seed_spread_text"]
