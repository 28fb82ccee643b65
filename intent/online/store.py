"""An append-only, crash-safe on-disk store of labelled sequences (the robot's SSL data)."""
from __future__ import annotations

import hashlib
import io
import json
import os
import re
import time
import uuid
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from ..config import DEFAULT_RATE_HZ
from ..label import LabelledData
from ..models.bundle import atomic_write_bytes, jsonable

__all__ = ["SequenceStore", "StoreWarning"]


class StoreWarning(UserWarning):
    """A file in a `SequenceStore` was half-written or corrupt and is ignored."""


_REC_MAGIC = b"INTENT-SEQ\n"
_REC_RE = re.compile(r"^r(\d{9})-([0-9a-f]{32})\.seq$")


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    df = df.copy()
    df.attrs = {}
    if "track_id" in df.columns and df["track_id"].dtype == object:
        df["track_id"] = df["track_id"].astype(str)
    df.to_parquet(buf, index=False)
    return buf.getvalue()


class SequenceStore:
    """Append-only, crash-safe store of labelled sequences in a directory.

    Each `append` writes one record file ``r<index>-<uuid>.seq``: a header line with its
    metadata and the SHA-256 of its payload (the samples and sequence tables, Parquet). It is
    written by `intent.models.bundle.atomic_write_bytes`: a temporary ``.<name>.<random>.tmp``
    in the same directory, flushed and fsync-ed, renamed to its final name (unique by its
    uuid: no record is ever overwritten), and the directory fsync-ed. A process killed at any instant leaves either no record or a complete one;
    a leftover temporary file or a record whose checksum fails is reported with a
    `StoreWarning` and never read.

    Records are never modified or deleted by this class: the store only grows.
    """

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)
        self.dir = self.root / "sequences"
        self.dir.mkdir(parents=True, exist_ok=True)
        self._warned: set[str] = set()

    # -- writing ---------------------------------------------------------------------------
    def _next_index(self) -> int:
        best = -1
        for name in os.listdir(self.dir):
            m = _REC_RE.match(name)
            if m:
                best = max(best, int(m.group(1)))
        return best + 1

    def append(self, samples: pd.DataFrame, sequences: pd.DataFrame,
               meta: Mapping[str, Any] | None = None) -> str:
        """Append one record (a labelled track: its samples and sequence rows); returns its id.

        The call returns only after the record is durable (fsync of file and directory).
        """
        s_bytes = _parquet_bytes(samples)
        q_bytes = _parquet_bytes(sequences)
        payload = s_bytes + q_bytes
        rec_id = uuid.uuid4().hex
        header = {
            "id": rec_id,
            "created_unix_s": time.time(),
            "samples_bytes": len(s_bytes),
            "sequences_bytes": len(q_bytes),
            "sha256": hashlib.sha256(payload).hexdigest(),
            "n_sequences": int(len(sequences)),
            "n_samples": int(len(samples)),
            "meta": jsonable(dict(meta or {})),
        }
        head = json.dumps(header, sort_keys=True).encode()
        data = _REC_MAGIC + head + b"\n" + payload
        final = self.dir / f"r{self._next_index():09d}-{rec_id}.seq"   # unique by its uuid
        atomic_write_bytes(final, data)
        return rec_id

    # -- reading ---------------------------------------------------------------------------
    def _warn(self, path: Path, what: str) -> None:
        key = f"{path.name}:{what}"
        if key in self._warned:
            return
        self._warned.add(key)
        warnings.warn(f"sequence store {self.dir}: {path.name} {what}; ignored (never read "
                      "as data)", StoreWarning, stacklevel=3)

    #: parsed valid records by (file, size, mtime): a record file is never modified once
    #: written, so a store read every day (the online loop's `retrain`) parses each file once;
    #: `forget` drops a store's entries (its directory removed)
    _parsed: dict = {}

    @classmethod
    def forget(cls, root: str | os.PathLike) -> int:
        """Drop the parsed records of the store at ``root`` from memory; returns how many."""
        pre = str(Path(root) / "sequences") + os.sep
        keys = [k for k in cls._parsed if k[0].startswith(pre)]
        for k in keys:
            del cls._parsed[k]
        return len(keys)

    def _read(self, path: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame] | None:
        try:
            st = path.stat()
            key = (str(path), st.st_size, st.st_mtime_ns)
        except OSError:
            key = None
        if key is not None and key in self._parsed:
            return self._parsed[key]
        r = self._read_file(path)
        if r is not None and key is not None:
            self._parsed[key] = r
        return r

    def _read_file(self, path: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame] | None:
        try:
            raw = path.read_bytes()
        except OSError as exc:
            self._warn(path, f"cannot be read ({exc})")
            return None
        if not raw.startswith(_REC_MAGIC):
            self._warn(path, "is not a record (bad magic)")
            return None
        end = raw.find(b"\n", len(_REC_MAGIC))
        try:
            header = json.loads(raw[len(_REC_MAGIC):end])
            payload = raw[end + 1:]
            if len(payload) != header["samples_bytes"] + header["sequences_bytes"]:
                raise ValueError("truncated")
            if hashlib.sha256(payload).hexdigest() != header["sha256"]:
                raise ValueError("checksum mismatch")
            ns = header["samples_bytes"]
            samples = pd.read_parquet(io.BytesIO(payload[:ns]))
            sequences = pd.read_parquet(io.BytesIO(payload[ns:]))
        except Exception as exc:
            self._warn(path, f"is corrupt or half-written ({exc})")
            return None
        return header, samples, sequences

    def records(self) -> list[dict]:
        """Headers of the valid records, in append order (with ``"file"``)."""
        out = []
        for path in self._scan():
            r = self._read(path)
            if r is not None:
                h = dict(r[0])
                h["file"] = path.name
                out.append(h)
        return out

    def _scan(self) -> list[Path]:
        recs = []
        for name in sorted(os.listdir(self.dir)):
            path = self.dir / name
            if _REC_RE.match(name):
                recs.append(path)
            elif name.endswith(".tmp"):
                self._warn(path, "is a half-written temporary file (the writer was "
                                 "interrupted)")
            else:
                self._warn(path, "is not a record file")
        recs.sort(key=lambda p: int(_REC_RE.match(p.name).group(1)))
        return recs

    def __len__(self) -> int:
        return len(self.records())

    def remove_temporaries(self) -> int:
        """Delete leftover ``.tmp`` files of interrupted writes; returns how many.

        Call it only from the store's single writer (a running writer's temporary would go).
        """
        n = 0
        for path in self.dir.glob("*.tmp"):
            self._warn(path, "is a half-written temporary file (the writer was interrupted)")
            try:
                path.unlink()
                n += 1
            except OSError:  # pragma: no cover
                pass
        return n

    def load(self, *, rate_hz: float | None = None, source: str | None = None):
        """Everything stored, as one `intent.label.LabelledData` (sequence ids renumbered).

        Adds ``record`` (append index) and ``record_id`` columns to both tables. Returns None
        when the store is empty.
        """
        samples, seqs, n_seq, rate = [], [], 0, rate_hz
        for i, path in enumerate(self._scan()):
            r = self._read(path)
            if r is None:
                continue
            header, s, q = r
            if len(q) == 0:
                continue
            old = q["sequence_id"].to_numpy()
            mapping = {int(o): n_seq + j for j, o in enumerate(old)}
            s = s.copy()
            q = q.copy()
            s["sequence_id"] = s["sequence_id"].map(mapping).astype(np.int64)
            q["sequence_id"] = q["sequence_id"].map(mapping).astype(np.int64)
            for df in (s, q):
                df["record"] = len(seqs)
                df["record_id"] = header["id"]
            n_seq += len(q)
            samples.append(s)
            seqs.append(q)
            if rate is None:
                rate = header.get("meta", {}).get("rate_hz")
        if not seqs:
            return None
        S = pd.concat(samples, ignore_index=True)
        Q = pd.concat(seqs, ignore_index=True)
        S = S.sort_values(["sequence_id", "t"], kind="stable").reset_index(drop=True)
        report = {"records": len(seqs), "sequences": int(len(Q)),
                  "positive_sequences": int(Q["label"].sum()), "samples": int(len(S))}
        return LabelledData(S, Q, report, float(rate or DEFAULT_RATE_HZ),
                            source or f"self-labelled sequences in {self.root}")
