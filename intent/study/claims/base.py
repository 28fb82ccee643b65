"""The claims' framework: tolerances, the bins and feature sets they compare, the readers of
headline numbers, and :class:`ClaimRow`, the row a rule fills (see :mod:`intent.study.claims`)."""
from __future__ import annotations

import math

from ...evaluate.controls import DISTANCE_ONLY_CONTROLS, SAMPLE_CONTROLS, SEQUENCE_CONTROLS


#: "close to 0.5" / "near chance": |AUROC - 0.5| at most this
CHANCE_TOL = 0.05
#: "about <paper value>": |measured - paper| at most this (AUROC, precision)
ABOUT_TOL = 0.05
#: "better than" / "harder than": the difference of AUROCs at least this, for every such claim
#: (2, 2b, 3, 4, 16a, 16b, 18a, 18b)
MARGIN = 0.05
#: "improves over the days": last day's median above day 1's by at least this
SSL_MIN_GAIN = 0.02
#: the SSL knee: the breakpoint of the best two-segment (hinge) fit of the median curve over
#: days 1..last; "a knee" needs the hinge to leave at most this share of a straight line's
#: squared error (a smooth concave curve such as log(k) leaves 8-9%: no knee) ...
SSL_KNEE_MAX_RESIDUAL = 0.05
#: ... and the slope after the knee at most this share of the slope before ("reduced returns")
SSL_KNEE_MAX_SLOPE_RATIO = 1 / 3
#: "about 1500 sequences": relative tolerance on the knee
KNEE_REL_TOL = 0.5
#: "does not benefit" (claim 13): equivalence margin of the two one-sided tests, AUROC
EQUIVALENCE_MARGIN = 0.02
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
#: the controls' rows in the ablation grids (intent.evaluate.CONTROLS); the controls of each
#: level of claim are intent.evaluate.controls.SAMPLE_CONTROLS and SEQUENCE_CONTROLS
CONTROL = "control"
VERDICTS = ("holds", "not informative", "fails", "not available")

#: notebook -> headline keys the claims read
HEADLINE_KEYS = {
    "01-labeling": ("label_quality",),
    "02-feature-ablation": ("pooled_auroc", "pooled_auroc_ci", "anticipation_view"),
    "03-per-bin-auroc": ("per_bin_mean", "per_bin_mean_ci", "per_bin_auroc", "velocity_test",
                         "anticipation_view"),
    "04-sequence-level": ("sequence_auroc", "sequence_auroc_ci", "thresholds", "mean_advance_s",
                          "operating", "controls", "lead_time", "model_label",
                          "anticipation_view", "anticipation"),
    "05-ssl-days": ("days", "median_by_day", "n_train_sequences", "controls"),
    "06-robot-scenarios": ("waiter_auroc_by_day", "waiter_auroc_ci_by_day", "waiter_controls",
                           "waiter_sequence", "transfer_auroc", "transfer_auroc_ci",
                           "transfer_at_threshold", "transfer_operating", "transfer_controls",
                           "lead_time", "anticipation_view", "anticipation"),
}


# ------------------------------------------------------------------------------------------
# helpers
# ------------------------------------------------------------------------------------------

def num(x) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def ci_pair(x) -> list | None:
    if isinstance(x, (list, tuple)) and len(x) == 2:
        lo, hi = num(x[0]), num(x[1])
        if lo is not None and hi is not None:
            return [lo, hi]
    return None


def get_at(heads: dict, nb: str, *keys):
    v = (heads.get(nb) or {})
    for k in keys:
        v = v.get(k) if isinstance(v, dict) else None
    return v


def fmt(v, nd=3):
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


class ClaimRow:
    """Accumulates one claim's row: the study's measurement, the controls, the verdict."""

    def __init__(self, cid, claim, nb, paper_text, rule, *, tolerance=None, paper_value=None,
                 kind=""):
        self.row = {"id": cid, "claim": claim, "notebook": nb, "kind": kind,
                    "paper_text": paper_text, "paper_value": paper_value,
                    "measured": None, "measured_text": "not measured", "ci": None,
                    "difference": None, "paper_in_ci": None, "rule": rule,
                    "tolerance": tolerance, "controls": [], "refused_controls": [],
                    "verdict": "not available", "holds": None, "why": ""}

    def control(self, name: str, measured, rule_holds, text: str = "", *,
                degenerate: str | None = None) -> None:
        """Add a control's reading. ``degenerate`` (why its scores cannot rank sequences, e.g.
        all equal) refuses the control: a control that cannot pass is no control, so the
        claim is not judged (``not available``, naming it) until the control is mended."""
        if degenerate:
            self.row["refused_controls"].append({"name": name, "why": str(degenerate)})
            return
        self.row["controls"].append({"name": name, "measured": measured,
                                     "rule_holds": None if rule_holds is None
                                     else bool(rule_holds), "text": text})

    def done(self, measured, text: str, holds, ci=None, why: str = "") -> dict:
        r = self.row
        r.update(measured=measured, measured_text=text, ci=ci_pair(ci))
        pv = num(r["paper_value"])
        if pv is not None and num(measured) is not None:
            r["difference"] = float(measured) - pv
            if r["ci"] is not None:
                r["paper_in_ci"] = bool(r["ci"][0] <= pv <= r["ci"][1])
        ctl = [c for c in r["controls"] if c["rule_holds"] is not None]
        if r["refused_controls"]:
            r["verdict"] = "not available"
            r["why"] = "refused control " + "; ".join(
                f"{c['name']}: {c['why']}" for c in r["refused_controls"]) + \
                " (a control that cannot pass is no control: mend or replace it)"
        elif holds is None:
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



def format_p(p, n_boot: int | None = None) -> str:
    """A p value as text: "n/a" when unknown, "< 0.001" below 0.001, three decimals otherwise.
    With ``n_boot`` (bootstrap replicates) the floor is at least 1 / ``n_boot``: a bootstrap
    whose replicates never crossed 0 says "p < 0.005" for 200 replicates, not "p 0.0"."""
    if p is None or not math.isfinite(float(p)):
        return "n/a"
    floor = max(0.001, 1.0 / n_boot) if n_boot else 0.001
    return f"< {floor:.3g}" if float(p) < floor else f"{float(p):.3f}"


def _p(v, n_boot=None):
    return format_p(num(v), n_boot)


def _above_chance(v, ci):
    """The "better than chance" rule: 95% CI above 0.5 (without a CI: v > 0.5 + CHANCE_TOL)."""
    if v is None:
        return None
    ci = ci_pair(ci)
    return ci[0] > 0.5 if ci is not None else v > 0.5 + CHANCE_TOL


def _ci_text(v, ci):
    ci = ci_pair(ci)
    return fmt(v) + (f" (95% CI {ci[0]:.3f}-{ci[1]:.3f})" if ci else " (no interval)")

