"""What the family of simulated worlds (report 10, :mod:`intent.study.family`) says of each
claim: its readings per world (:func:`readings_table`, :func:`per_world_records`), how often it
holds over the N worlds with the Clopper-Pearson interval of that share, what world 0 gives over
its training seeds, and which assumption decides it (:func:`claims_over_worlds`: candidates only
among the assumptions the claim's scenarios read, :data:`CLAIM_SCENARIOS`; Benjamini-Hochberg
over every claim and view tested; none for a claim whose verdict never turns), and the report's
tables and headline built from them."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..simulate.assumptions import BY_NAME, read_by
from . import paper
from .claims.base import ABOUT_TOL, CHANCE_TOL, MARGIN, TABLE2_MIN_SHARE_IN_CI
from .worlds import (decided_text, deciding_test, false_discovery, flip_point,
                     noise_false_hits, share_interval, share_text, verdicts_over_worlds)

#: claims the reduced protocol cannot compute, and why
NOT_IN_FAMILY = {
    "8": "the SSL days (report 05: 20 shuffled runs of 10 daily retrains, 143 fits) are not run "
         "in the worlds: they alone cost half of the main run",
    "8b": "the SSL days (report 05) are not run in the worlds",
}

#: notebook of a claim -> the group report 10 shows it in
CLAIM_GROUPS = {"01-labeling": "self-labels", "02-feature-ablation": "sample level",
                "03-per-bin-auroc": "sample level", "04-sequence-level": "sequence level",
                "05-ssl-days": "SSL days", "06-robot-scenarios": "robots"}

#: notebook of a claim -> the scenarios its numbers come from: the coffee room (01-05); the
#: waiter robot and the waiter model transferred to the info robot (06)
NOTEBOOK_SCENARIOS = {"01-labeling": ("coffee",), "02-feature-ablation": ("coffee",),
                      "03-per-bin-auroc": ("coffee",), "04-sequence-level": ("coffee",),
                      "05-ssl-days": ("coffee",), "06-robot-scenarios": ("waiter", "info")}
#: the claims whose numbers come from other scenarios than their notebook's: the waiter
#: robot's own (9: its days, 16a: its sequences, 19b: its meetings) and claim 17, which reads
#: the operating advance of every scenario
CLAIM_SCENARIOS = {"9": ("waiter",), "16a": ("waiter",), "19b": ("waiter",),
                   "17": ("coffee", "waiter", "info")}


def claim_scenarios(cid: str, notebook: str) -> tuple[str, ...]:
    """The scenarios a claim's numbers come from (:data:`CLAIM_SCENARIOS`, else its
    notebook's, :data:`NOTEBOOK_SCENARIOS`; empty for an unknown notebook)."""
    return CLAIM_SCENARIOS.get(str(cid), NOTEBOOK_SCENARIOS.get(notebook, ()))


def readings_table(family: dict) -> pd.DataFrame:
    """Every claim's reading in every world: one row per (world, training seed, claim, view)."""
    rows = [{"world": w["world"], "train_seed": w["train_seed"], **r}
            for w in family["worlds"] for r in w["readings"]]
    return pd.DataFrame(rows)


def per_world_records(family: dict) -> list[dict]:
    """The audit trail of report 10's counts: per world (0: the default world, once per
    training seed), claim and view, the claim's statistic (None where it is not one number)
    and its verdict."""
    out = []
    for w in family["worlds"]:
        for r in w["readings"]:
            st = r.get("statistic")
            ok = st is not None and np.isfinite(float(st))
            out.append({"world": int(w["world"]), "train_seed": int(w["train_seed"]),
                        "claim": str(r["id"]), "view": r["view"],
                        "statistic": float(st) if ok else None, "verdict": r["verdict"]})
    return out


def default_world(rows: pd.DataFrame):
    """World 0 of one claim and view (``rows``: its readings, one per training seed):
    ``{"seeds", "verdicts", "n", "holds", "statistics", "statistic_spread"}`` (``holds``: of
    the ``n`` seeds; ``statistic_spread``: ``[min, max]`` of the statistic over the seeds,
    None without one), or "not run"."""
    if rows is None or rows.empty:
        return "not run"
    rows = rows.sort_values("train_seed")
    st = rows["statistic"].to_numpy(float)
    fin = st[np.isfinite(st)]
    verdicts = [str(v) for v in rows["verdict"]]
    return {"seeds": [int(s) for s in rows["train_seed"]], "verdicts": verdicts,
            "n": len(verdicts), "holds": verdicts.count("holds"),
            "statistics": [float(x) if np.isfinite(x) else None for x in st],
            "statistic_spread": [float(fin.min()), float(fin.max())] if len(fin) else None}


def seeds_text(d) -> str:
    """World 0 over its seeds as text: "holds in k of S seeds (fails f); statistic lo-hi"."""
    if not isinstance(d, dict):
        return "not run"
    rest = ", ".join(f"{v} {d['verdicts'].count(v)}" for v in
                     ("not informative", "fails", "not available") if v in d["verdicts"])
    sp = d.get("statistic_spread")
    return (f"holds in {d['holds']} of {d['n']} seeds" + (f" ({rest})" if rest else "")
            + (f"; statistic {sp[0]:.3f}-{sp[1]:.3f}" if sp else ""))


def protocol_validity(default_world, main_verdict: str | None) -> dict:
    """Whether the family's reduced protocol can judge a claim: world 0 (the default world at
    that protocol, ``default_world`` over its seeds) must give the main run's verdict
    (``main_verdict``, the default world at the full protocol) in most of its seeds; else the
    claim is "not judged in the family", with the reason. ``valid`` None where world 0 or the
    main run did not run."""
    if not isinstance(default_world, dict) or not main_verdict or main_verdict == "not run":
        return {"valid": None, "text": "world 0 or the main run not run"}
    k = default_world["verdicts"].count(main_verdict)
    n = default_world["n"]
    if 2 * k > n:
        return {"valid": True, "text": f"world 0 gives the main run's verdict ({main_verdict}) "
                                       f"in {k} of {n} seeds"}
    return {"valid": False, "text": f"not judged in the family: world 0 gives the main run's "
                                    f"verdict ({main_verdict}) in {k} of {n} seeds"}


def _never_turns(verdicts) -> str | None:
    judged = sorted(set(verdicts) - {"not available"})
    if not judged:
        return "not judged in any world"
    if len(judged) == 1:
        return f"its verdict never turns: {judged[0]} in every world judged"
    return None


def flip_text(f) -> str:
    """A flip point (:func:`intent.study.worlds.flip_point`) as text: "flips at v (95% CI
    lo-hi), holds above", "" without one."""
    if not isinstance(f, dict) or f.get("at") is None:
        return ""
    ci = f" (95% CI {f['ci'][0]:.3g}-{f['ci'][1]:.3g})" if f.get("ci") else ""
    return f"flips at {f['at']:.3g}{ci}, holds {f['holds_when']}"


def claims_over_worlds(family: dict, *, n_perm: int = 2000, seed: int = 0,
                       alpha: float = 0.05, n_boot_flip: int = 200) -> dict:
    """Per claim: ``{"claim", "group", "scenarios", "worlds": {"n", "holds", "not
    informative", "fails", "not available", "holds_ci", "decided_by", "decided_test"},
    "default_world": world 0 (:func:`default_world`), "anticipation": {"worlds": ...,
    "default_world": ...} or None}`` over the worlds 1..N of ``family``
    (:func:`intent.study.family.family_study`). What decides a claim: the test of
    :func:`intent.study.worlds.deciding_test` among the assumptions the claim's scenarios read
    (:func:`claim_scenarios`, :func:`intent.simulate.assumptions.read_by`), not run for a claim
    whose verdict never turns; the p-values of every claim and view tested adjusted together
    (Benjamini-Hochberg, :func:`intent.study.worlds.false_discovery`): ``decided_by`` is
    ``[name, rho, p, q]`` when q < ``alpha``, else "none"; ``decided_test`` keeps the test
    (or why there was none) and, for the assumption it found, the value at which the verdict
    turns (``flip``: :func:`intent.study.worlds.flip_point`, ``n_boot_flip`` resamples).
    ``not_computed``: why, for :data:`NOT_IN_FAMILY`; ``seed_noise``: the worlds counted again
    beside world 0's seed spread (:func:`seed_noise`)."""
    tab = readings_table(family)
    design = family["design"][[c for c in family["design"].columns if c in BY_NAME]]
    out, tests, seen = {}, {}, {}
    for cid, g in tab.groupby("id", sort=False):
        cid = str(cid)
        nb = g["notebook"].iloc[0]
        scen = claim_scenarios(cid, nb)
        entry = {"claim": g["claim"].iloc[0], "group": CLAIM_GROUPS.get(nb, ""),
                 "scenarios": list(scen)}
        cand = design[[c for c in design.columns if c in set(read_by(scen))]]
        for view in ("paper", "anticipation"):
            v = g[g["view"] == view]
            block = None
            if not v.empty:
                fam = v[v["world"] != 0].set_index("world").reindex(design.index)
                verdicts = fam["verdict"].fillna("not available")
                why = _never_turns(verdicts)
                seen[(cid, view)] = verdicts
                tests[(cid, view)] = {"why": why} if why else deciding_test(
                    cand, fam["statistic"].to_numpy(float), n_perm=n_perm, seed=seed)
                block = {"worlds": verdicts_over_worlds(verdicts),
                         "default_world": default_world(v[v["world"] == 0])}
            if view == "paper":
                entry.update(block or {})
            else:
                entry["anticipation"] = block
        if cid in NOT_IN_FAMILY:
            entry["not_computed"] = NOT_IN_FAMILY[cid]
        out[cid] = entry
    for (cid, view), t in false_discovery(tests, alpha).items():
        w = (out[cid] if view == "paper" else out[cid]["anticipation"])["worlds"]
        w["decided_by"] = t.pop("decided_by")
        if "name" in t:
            a = BY_NAME[t["name"]]
            t["flip"] = flip_point(design[t["name"]], seen[(cid, view)], a.low, a.high,
                                   n_boot=n_boot_flip, seed=seed)
        w["decided_test"] = t
    for cid, r in seed_noise(family, out).items():
        out[cid]["seed_noise"] = r
    return out


#: the claims whose rule on the paper's protocol is one threshold on their statistic (the
#: ``measured`` value of :mod:`intent.study.claims`): the rule as text and the signed distance
#: of a statistic from its threshold (positive: the rule holds). A claim whose rule reads an
#: interval, several parts or every cell is not here (its seed noise is not judged).
SEED_NOISE_RULES = {
    "1": (f"|worst static AUROC - 0.5| <= {CHANCE_TOL}", lambda s: CHANCE_TOL - abs(s - 0.5)),
    "2b": (f"smallest margin >= {MARGIN}", lambda s: s - MARGIN),
    "4": (f"far - near gap >= {MARGIN}", lambda s: s - MARGIN),
    "5": (f"median pooled AUROC > {paper.HEADLINE_AUROC_MIN}",
          lambda s: s - paper.HEADLINE_AUROC_MIN),
    "5b": (f"share of cells >= {TABLE2_MIN_SHARE_IN_CI}", lambda s: s - TABLE2_MIN_SHARE_IN_CI),
    "7": ("Spearman rho < 0", lambda s: -s),
    "10": (f"|AUROC - {paper.TRANSFER_SEQUENCE_AUROC}| <= {ABOUT_TOL}",
           lambda s: ABOUT_TOL - abs(s - paper.TRANSFER_SEQUENCE_AUROC)),
    "12": (f"mean advance > {paper.TRANSFER_MIN_ADVANCE_S:g} s",
           lambda s: s - paper.TRANSFER_MIN_ADVANCE_S),
    "14": ("LSTM f5 - best static >= 0", lambda s: s),
    "16a": (f"LSTM f5 - best distance-only >= {MARGIN}", lambda s: s - MARGIN),
    "16b": (f"LSTM f5 - best distance-only >= {MARGIN}", lambda s: s - MARGIN),
    "17": (f"smallest advance > {paper.HEADLINE_MIN_ADVANCE_S:g} s",
           lambda s: s - paper.HEADLINE_MIN_ADVANCE_S),
}


def seed_noise_verdict(verdict: str, margin: float | None, half_range: float) -> str:
    """A world's verdict beside world 0's seed spread: "holds" or "fails" only where the
    statistic clears its threshold by more than ``half_range`` (half world 0's range over its
    training seeds), "within seed noise" otherwise; "not informative" and "not available" as
    they are, and so is a verdict without a statistic (``margin`` None: nothing to compare)."""
    if verdict not in ("holds", "fails") or margin is None or not np.isfinite(margin):
        return verdict
    return verdict if abs(margin) > half_range else "within seed noise"


def seed_noise(family: dict, summary: dict) -> dict:
    """Per claim of :data:`SEED_NOISE_RULES` (the paper's protocol): world 0's statistic over
    its training seeds, half its range (``half_range``), and the worlds 1..N counted again with
    :func:`seed_noise_verdict`: ``{"rule", "seeds", "half_range", "n", "holds", "within seed
    noise", "fails", "not informative", "not available", "holds_ci", "disagreements"}``
    (``disagreements``: worlds whose verdict is on the other side of the threshold than their
    statistic, a rule with another part; 0 when the threshold describes the rule); the other
    claims ``{"why": ...}``. Returns claim id -> that record."""
    tab = readings_table(family)
    tab = tab[tab["view"] == "paper"]
    out = {}
    for cid in summary:
        if cid in NOT_IN_FAMILY:
            out[cid] = {"why": NOT_IN_FAMILY[cid]}
            continue
        if cid not in SEED_NOISE_RULES:
            out[cid] = {"why": "its rule is not one threshold on its statistic"}
            continue
        text, margin_of = SEED_NOISE_RULES[cid]
        g = tab[tab["id"].astype(str) == cid]
        w0 = g[g["world"] == 0]["statistic"].to_numpy(float)
        w0 = w0[np.isfinite(w0)]
        if len(w0) < 2:
            out[cid] = {"rule": text, "why": f"world 0 has {len(w0)} seeds with a statistic "
                                             "(at least 2 are needed)"}
            continue
        half = float(np.ptp(w0)) / 2
        counts = dict.fromkeys(("holds", "within seed noise", "fails", "not informative",
                                "not available"), 0)
        disagree = 0
        fam = g[g["world"] != 0].set_index("world")
        if "design" in family:      # a world without a reading: not available, as in the counts
            fam = fam.reindex(family["design"].index)
        for st, verdict in zip(fam["statistic"].to_numpy(float),
                               fam["verdict"].fillna("not available")):
            m = margin_of(st) if np.isfinite(st) else None
            counts[seed_noise_verdict(verdict, m, half)] += 1
            if m is not None and ((verdict in ("holds", "not informative") and m < 0)
                                  or (verdict == "fails" and m > 0)):
                disagree += 1
        n = int(len(fam))
        out[cid] = {"rule": text, "seeds": int(len(w0)), "half_range": half, "n": n, **counts,
                    "holds_ci": share_interval(counts["holds"], n), "disagreements": disagree}
    return out


def main_run_beside_seed_noise(row: dict | None, noise: dict) -> dict | None:
    """The main run's claim (``row``: its claims.json row) beside world 0's seed spread
    (``noise``: a record of :func:`seed_noise`): ``{"margin", "within_seed_spread"}``, the
    statistic's signed distance from the rule's threshold and whether it is at most half world
    0's range over its seeds. World 0 runs the family's reduced protocol, whose seed spread is
    wider than the full protocol's: "within" says the main run's margin is not larger than the
    reduced protocol's seed noise, not that the main run's verdict is noise. None without a
    number."""
    try:
        st = float((row or {}).get("measured"))
    except (TypeError, ValueError):
        return None
    if not np.isfinite(st):
        return None
    m = float(SEED_NOISE_RULES[str(row["id"])][1](st))
    return {"margin": m, "within_seed_spread": bool(abs(m) <= noise["half_range"])}


def seed_noise_text(r: dict | None) -> str:
    """:func:`seed_noise`'s record as text: "holds 3 / within seed noise 2 / fails 19 of 24
    (world 0's seeds: +-0.012)", or why it is not judged."""
    if not r:
        return "not run"
    if "why" in r:
        return f"not judged: {r['why']}"
    return (f"holds {r['holds']} / within seed noise {r['within seed noise']} / fails "
            f"{r['fails']} of {r['n']} (world 0's {r['seeds']} seeds: +-{r['half_range']:.3f})"
            + (f"; {r['disagreements']} worlds disagree with the threshold"
               if r["disagreements"] else ""))


#: noise draws of the check of "decided by" (:func:`decided_by_false_hits`): full, quick mode
NOISE_DRAWS = {False: 1000, True: 50}


def decided_by_false_hits(family: dict, summary: dict, *, n_draws: int | None = None,
                          quick: bool = False, n_perm: int = 2000, seed: int = 0,
                          alpha: float = 0.05) -> dict:
    """The check of "decided by" on this family's design: the claim x view tests that
    :func:`claims_over_worlds` ran (``summary``), each with its candidates, its worlds and the
    permutations it used (``n_perm``: :func:`claims_over_worlds`'s), repeated under the null
    (:func:`intent.study.worlds.noise_false_hits`). ``n_draws``: :data:`NOISE_DRAWS` of the
    mode when None or at the full default in quick mode."""
    from ..config import mode_value

    n_draws = mode_value(quick, NOISE_DRAWS[False] if n_draws is None else n_draws,
                         NOISE_DRAWS[False], NOISE_DRAWS[True])
    tab = readings_table(family)
    design = family["design"][[c for c in family["design"].columns if c in BY_NAME]]
    tests = []
    for cid, e in summary.items():
        for view, block in (("paper", e), ("anticipation", e.get("anticipation"))):
            if "p" not in ((block or {}).get("worlds") or {}).get("decided_test", {}):
                continue
            g = tab[(tab["id"].astype(str) == cid) & (tab["view"] == view) & (tab["world"] != 0)]
            st = g.set_index("world")["statistic"].reindex(design.index).to_numpy(float)
            cols = [c for c in design.columns
                    if c in set(read_by(claim_scenarios(cid, g["notebook"].iloc[0])))]
            tests.append((cols, st))
    return noise_false_hits(design, tests, n_draws=n_draws, n_perm=n_perm, alpha=alpha,
                            seed=seed)


def false_hits_table(check: dict) -> pd.DataFrame:
    """:func:`decided_by_false_hits` as a one-row table."""
    ci = check.get("any_hit_ci")
    return pd.DataFrame([{
        "noise draws": check["draws"], "claim x view tests per draw": check["tests"],
        "draws naming an assumption (BH q < alpha)": (
            f"{check['any_hit_share']:.3f}" + (f" (95% CI {ci[0]:.3f}-{ci[1]:.3f})" if ci
                                               else "")) if check["any_hit_share"] is not None
        else "no test",
        "assumptions named per draw": check["hits_per_draw"],
        "tests with p < alpha before the correction": check["uncorrected_share"],
        "alpha": check["alpha"]}])


def world_table(family: dict) -> pd.DataFrame:
    """One row per world (0 = the default world, one row per training seed): its swept values
    (blank for world 0), seeds, key numbers, verdict counts on both views and its run time."""
    rows = []
    for w in family["worlds"]:
        rd = pd.DataFrame(w["readings"])
        row = {"world": w["world"], "sim seed": w["sim_seed"], "train seed": w["train_seed"],
               **w["numbers"]}
        for view in ("paper", "anticipation"):
            vv = rd[rd["view"] == view]["verdict"].value_counts()
            row[f"holds ({view})"] = int(vv.get("holds", 0))
            row[f"fails ({view})"] = int(vv.get("fails", 0))
        row["seconds"] = w["seconds"]
        rows.append({**row, **w["values"]})
    return pd.DataFrame(rows).set_index("world")


def over_worlds_table(summary: dict, main: dict | None = None) -> pd.DataFrame:
    """Report 10's main table: per claim, the verdict of the main run (``main``: claim id ->
    its claims.json row, when the study's other notebooks ran), of world 0 over its training
    seeds (when run), and for both views the counts over the N worlds, the share holding with
    its 95% Clopper-Pearson interval, and what decides the claim (p, and q after
    Benjamini-Hochberg; where its verdict flips, :func:`flip_text`)."""
    rows = []
    for cid, e in summary.items():
        m = (main or {}).get(cid) or {}
        r = {"claim": cid, "group": e["group"], "what": e["claim"],
             "main run": m.get("verdict", "not run")}
        if e.get("default_world", "not run") != "not run":
            r["world 0"] = seeds_text(e["default_world"])
            r["family protocol"] = protocol_validity(e["default_world"],
                                                     m.get("verdict"))["text"]
        for view, block in (("paper", e), ("before arrival", e.get("anticipation"))):
            w = (block or {}).get("worlds")
            r[f"{view}: holds / NI / fails / NA of N"] = (
                "no reading" if not w else
                f"{w['holds']} / {w['not informative']} / {w['fails']} / {w['not available']} "
                f"of {w['n']}")
            r[f"{view}: holds, k of N (95% CI)"] = share_text(w) if w else "no reading"
            d = decided_text((w or {}).get("decided_by"))
            flip = flip_text(((w or {}).get("decided_test") or {}).get("flip")) if d else ""
            r[f"{view}: decided by"] = (d + (f"; {flip}" if flip else "")) or "none"
        r["paper: beside world 0's seed spread"] = seed_noise_text(e.get("seed_noise"))
        r["main run before arrival"] = ((m.get("anticipation") or {}).get("verdict")
                                        or ("no reading" if m else "not run"))
        rows.append(r)
    return pd.DataFrame(rows).set_index("claim")


def _with_seed_noise(records: list[dict], summary: dict) -> list[dict]:
    """The per-world records of the claims of :data:`SEED_NOISE_RULES` (paper's protocol, worlds
    1..N) with the statistic's signed distance from its threshold (``margin``) and the verdict
    beside world 0's seed spread (``verdict_beside_seed_noise``)."""
    out = []
    for r in records:
        sn = (summary.get(r["claim"]) or {}).get("seed_noise") or {}
        if r["view"] == "paper" and r["world"] != 0 and "half_range" in sn:
            m = None if r["statistic"] is None else float(SEED_NOISE_RULES[r["claim"]][1](
                r["statistic"]))
            r = {**r, "margin": m,
                 "verdict_beside_seed_noise": seed_noise_verdict(r["verdict"], m,
                                                                 sn["half_range"])}
        out.append(r)
    return out


def headline_worlds(family: dict, summary: dict, main: dict | None = None,
                    false_hits: dict | None = None) -> dict:
    """Headline of 10-worlds: per claim its counts over the worlds (``claims``, what the index
    and claims.json show; with ``main``, the main run's claims, each claim's
    ``family_protocol``: :func:`protocol_validity`), every reading per world, claim and view
    (``per_world``), the design, the worlds' numbers, the protocol, the family's run time and
    the check of "decided by" on noise (``false_hits``: :func:`decided_by_false_hits`)."""
    summary = {c: {**e, "family_protocol": protocol_validity(
        e.get("default_world"), ((main or {}).get(c) or {}).get("verdict"))}
        for c, e in summary.items()}
    for c, e in summary.items():
        if main and "half_range" in (e.get("seed_noise") or {}):
            e["seed_noise"] = {**e["seed_noise"],
                               "main_run": main_run_beside_seed_noise(main.get(c), e["seed_noise"])}
    tab = world_table(family)
    n = int(len(family["design"]))
    held = [c for c, e in summary.items() if e["worlds"]["holds"] == e["worlds"]["n"]]
    decided = sorted({c for c, e in summary.items()
                      for b in (e, e.get("anticipation") or {})
                      if (b.get("worlds") or {}).get("decided_by", "none") != "none"})
    tested = sum("p" in (b.get("worlds") or {}).get("decided_test", {})
                 for e in summary.values() for b in (e, e.get("anticipation") or {}))
    every = share_interval(n, n)
    h = {"claims": summary, "protocol": family["protocol"],
         "design": family["design"].reset_index().to_dict(orient="records"),
         "worlds": tab.reset_index().to_dict(orient="records"),
         "per_world": _with_seed_noise(per_world_records(family), summary),
         "not_in_family": NOT_IN_FAMILY, "seconds": family["seconds"], "n_worlds": n,
         "decided_by_false_hits": false_hits, "cost": family.get("cost")}
    invalid = [c for c, e in summary.items() if e["family_protocol"]["valid"] is False]
    h["summary"] = {"worlds": n,
                    "claims not judged in the family (world 0 differs from the main run)":
                        ", ".join(invalid) or "none",
                    "claims holding in every world": ", ".join(held) or "none",
                    "95% CI of the share where a claim holds in every world":
                        f"{every[0]:.2f}-{every[1]:.2f}" if every else "none",
                    "claim x view tests of what decides a claim": tested,
                    "claims decided by one assumption (BH q < 0.05)": ", ".join(decided)
                    or "none",
                    "largest |Spearman rho| between two assumptions of the design":
                        design_largest_rho(family["design"]),
                    "family run time (s)": family["seconds"]}
    cost = family.get("cost") or {}
    if cost.get("cpu_seconds_cold") is not None:
        h["summary"]["family cost from an empty cache (CPU s)"] = (
            f"{cost['cpu_seconds_cold']:,.0f} over {cost['runs']} runs, "
            f"{cost['cpu_seconds_per_run']:,.0f} a run ({cost['budget_cpu_seconds']:,.0f}: "
            f"{'within' if cost['within_budget'] else 'over'})")
    if false_hits and false_hits.get("any_hit_share") is not None:
        ci = false_hits["any_hit_ci"]
        h["summary"]["share of noise draws in which \"decided by\" names an assumption"] = (
            f"{false_hits['any_hit_share']:.3f} (95% CI {ci[0]:.3f}-{ci[1]:.3f}) of "
            f"{false_hits['draws']}")
    return h


def design_largest_rho(design: pd.DataFrame) -> float | None:
    """The largest |Spearman rho| between two swept assumptions across the design's worlds
    (how far a space-filling design is from independent columns; None below 3 worlds)."""
    cols = [c for c in design.columns if c in BY_NAME]
    if len(design) < 3 or len(cols) < 2:
        return None
    rho = design[cols].corr(method="spearman").abs().to_numpy()
    np.fill_diagonal(rho, 0.0)
    return round(float(np.nanmax(rho)), 3)


__all__ = ["design_largest_rho", "protocol_validity", "NOT_IN_FAMILY", "CLAIM_GROUPS", "NOTEBOOK_SCENARIOS", "CLAIM_SCENARIOS",
           "claim_scenarios", "readings_table", "per_world_records", "default_world",
           "seeds_text", "flip_text", "claims_over_worlds", "world_table", "over_worlds_table",
           "headline_worlds", "decided_by_false_hits", "false_hits_table", "NOISE_DRAWS",
           "SEED_NOISE_RULES", "seed_noise", "seed_noise_verdict", "seed_noise_text",
           "main_run_beside_seed_noise"]
