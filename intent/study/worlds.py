"""The simulator's worlds: its uncertain assumptions as ranges with sources
(:mod:`intent.simulate.assumptions`), shown in report 00 beside the statistics of the real
recordings that bear on them."""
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


def assumptions_table(real: dict | None = None) -> pd.DataFrame:
    """One row per simulator assumption: the field it sets, default, range and unit, what it
    is, the source (kind and text), the claims its default was set with in view, and the real
    recordings' statistic beside it where one bears on it (``real`` as in
    :func:`recording_statistics`)."""
    stats = recording_statistics(real)
    rows = []
    for a in ASSUMPTIONS:
        end = "" if a.part is None else ("[min]" if a.part == 0 else "[max]")
        rec = stats.get(a.recording_stat, {}).get("text", "recordings absent") \
            if a.recording_stat else ""
        rows.append({"assumption": a.name, "sets": f"{a.world}.{a.field}{end}",
                     "default": a.default, "range": f"{a.low:g}-{a.high:g}", "unit": a.unit,
                     "what": a.what, "source kind": a.source_kind, "source": a.source,
                     "set with claims in view": ", ".join(a.in_view) or "none",
                     "real recordings": rec})
    return pd.DataFrame(rows).set_index("assumption")


def assumptions_headline() -> list[dict]:
    """The registry as JSON-able records (report 00's headline)."""
    return [{"name": a.name, "sets": f"{a.world}.{a.field}", "part": a.part,
             "default": a.default, "low": a.low, "high": a.high, "unit": a.unit,
             "source_kind": a.source_kind, "in_view": list(a.in_view)} for a in ASSUMPTIONS]


__all__ = ["recording_statistics", "assumptions_table", "assumptions_headline"]
