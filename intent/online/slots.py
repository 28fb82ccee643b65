"""Per-track state of the online predictor: slots, sequence bookkeeping, recorded steps.

:class:`TrackSlots` holds, per slot (one tracked person with an active sequence), the numeric
state of `intent.online.IntentionPredictor` -- sequence start ``t0`` (s), last observation
(s, m, rad), latest probability and distance (m), velocity filter (m/s) -- in arrays that
grow as needed, and the model engine's state (``self.engine``, set by the predictor).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .frames import SequenceEnd

__all__ = ["TrackSlots"]


class TrackSlots:
    """Slot storage and sequence bookkeeping shared by the predictor's frame steps."""

    def _init_slots(self, capacity: int) -> None:
        """Empty state for ``capacity`` slots (needs ``self.engine``)."""
        self._alloc(capacity)
        self._slot_of: dict = {}
        self._free: list[int] = list(range(self._cap - 1, -1, -1))
        self._next_key = 0
        self._steps: list[tuple] = []
        self.ended: list[SequenceEnd] = []
        self._out: dict = {}                      # track id -> latest probability
        self._last_frame_t: float | None = None   # time of the last frame (s)

    _SCALARS = ("t0", "last_t", "last_x", "last_y", "raw_ty", "unw_ty", "raw_hy", "unw_hy",
                "prob", "dist", "gx", "gy", "gt", "vx", "vy")

    def _alloc(self, cap: int) -> None:
        self._cap = cap
        self.engine.alloc(cap)
        for name in self._SCALARS:
            setattr(self, "_" + name, np.zeros(cap))
        self._k_next = np.zeros(cap, dtype=np.int64)
        self._key = np.full(cap, -1, dtype=np.int64)
        self._active = np.zeros(cap, dtype=bool)
        self._tid: list = [None] * cap

    def _grow(self, need: int) -> None:
        old = self._cap
        new = max(2 * old, old + need)
        saved = {n: getattr(self, "_" + n) for n in self._SCALARS}
        k_next, key, active, tid = self._k_next, self._key, self._active, self._tid
        self._cap = new
        for name in self._SCALARS:
            setattr(self, "_" + name, np.zeros(new))
        self._k_next = np.zeros(new, dtype=np.int64)
        self._key = np.full(new, -1, dtype=np.int64)
        self._active = np.zeros(new, dtype=bool)
        self._tid = [None] * new
        self.engine.grow(new)
        for n, v in saved.items():
            getattr(self, "_" + n)[:old] = v
        self._k_next[:old] = k_next
        self._key[:old] = key
        self._active[:old] = active
        self._tid[:old] = tid
        self._free.extend(range(new - 1, old - 1, -1))

    @property
    def last_frame_t(self) -> float | None:
        """Time (s) of the last frame processed (None before the first, after `reset`)."""
        return self._last_frame_t

    @property
    def n_active(self) -> int:
        """Number of tracks with an active sequence."""
        return len(self._slot_of)

    def state_bytes(self) -> int:
        """Bytes of numeric state held per track slot (model state, filters, bookkeeping)."""
        return self.engine.state_bytes() + len(self._SCALARS) * 8 + 8 + 8 + 1 + 8

    def _end(self, slot: int, reason: str, ended: list) -> None:
        tid = self._tid[slot]
        n_steps = int(self._k_next[slot])
        e = SequenceEnd(int(self._key[slot]), tid, float(self._t0[slot]),
                        float(self._last_t[slot]), n_steps, reason)
        ended.append(e)
        self.ended.append(e)
        self._active[slot] = False
        self._key[slot] = -1
        self._tid[slot] = None
        del self._slot_of[tid]
        self._out.pop(tid, None)
        self._free.append(slot)
        self.stats["sequences_ended"] += 1

    def close(self, t: float | None = None) -> list[SequenceEnd]:
        """End every active sequence (end of a recording, or shutting down)."""
        ended: list[SequenceEnd] = []
        for slot in list(self._slot_of.values()):
            self._end(slot, "closed", ended)
        return ended

    def reset(self) -> None:
        """Forget every track and the frame clock (keeps the model and the counters)."""
        self.close()
        self._last_frame_t = None

    def sequence_keys(self) -> dict:
        """``{track_id: key}`` of the active sequences (keys are unique per predictor)."""
        return {tid: int(self._key[s]) for tid, s in self._slot_of.items()}

    def frame_arrays(self, sl, peak_sel) -> dict:
        """Per active track: ``track_ids, probabilities, distances_m, sequence_keys, peak``
        (``peak_sel`` of the slots ``sl`` stepped this frame, NaN elsewhere): the arrays of
        `last_frame`."""
        tids = list(self._slot_of.keys())
        slots = np.fromiter(self._slot_of.values(), dtype=np.intp, count=len(tids))
        pk = np.full(self._cap, np.nan)
        pk[sl] = peak_sel
        return dict(track_ids=tids, probabilities=self._prob[slots].copy(),
                    distances_m=self._dist[slots].copy(),
                    sequence_keys=self._key[slots].copy(), peak=pk[slots])


    def _record(self, ss, g, k, p) -> None:
        keys = self._key[ss]
        ssa = np.arange(self._cap)[ss]
        tids = [self._tid[s] for s in ssa.tolist()]
        self._steps.append((keys.copy(), tids, g.copy(), k.copy(), p.copy()))


    def steps(self) -> pd.DataFrame:
        """Every model step made so far (needs ``record_steps=True``).

        Columns: ``sequence_key``, ``track_id``, ``t`` (grid time, s), ``k`` (grid index),
        ``probability``; sorted by (sequence_key, k).
        """
        if not self.record_steps:
            raise RuntimeError("IntentionPredictor(record_steps=True) is needed for steps()")
        if not self._steps:
            return pd.DataFrame(columns=["sequence_key", "track_id", "t", "k", "probability"])
        df = pd.DataFrame({
            "sequence_key": np.concatenate([s[0] for s in self._steps]),
            "track_id": [tid for s in self._steps for tid in s[1]],
            "t": np.concatenate([s[2] for s in self._steps]),
            "k": np.concatenate([s[3] for s in self._steps]),
            "probability": np.concatenate([s[4] for s in self._steps]),
        })
        return df.sort_values(["sequence_key", "k"], kind="stable").reset_index(drop=True)


# ------------------------------------------------------------------------------------------
# replaying a recording
