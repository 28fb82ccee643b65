"""The frame rate of a place's recording: the rate of its obsmat.txt frame numbers."""
from __future__ import annotations

import re
from pathlib import Path

from ..config import SHARED_DATA_DIR
from ..load import OBSMAT_FPS
from .errors import PlaceError

#: frames per second of a recording's frame numbers when neither its place sidecar (``fps``)
#: nor its PROVENANCE.md states them: the UCY / ETH obsmat convention (25 fps video)
DEFAULT_FPS = OBSMAT_FPS
#: a frame rate as a PROVENANCE.md states it: ``t = frame / 25`` or ``t = frame_number / 25``
_PROVENANCE_FPS = re.compile(r"t\s*=\s*frame(?:_number)?\s*/\s*(\d+(?:\.\d+)?)")


def recording_fps(place, data_dir=None) -> float:
    """Frames per second of the place's recording's frame numbers (``t = frame / fps`` s):
    the sidecar's ``fps``; without it, the rate stated as ``t = frame / <fps>`` by the nearest
    PROVENANCE.md that states one, in the recording's directory or (a recording under the
    shared data directory) a directory above it up to that one; else :data:`DEFAULT_FPS`.
    A PROVENANCE.md stating two rates is a :class:`PlaceError` asking for ``fps``."""
    if place.fps is not None:
        return place.fps
    root = Path(data_dir if data_dir is not None else SHARED_DATA_DIR).resolve()
    d = place.recording_dir(data_dir).resolve()
    above = [q for q in d.parents if q == root or root in q.parents]
    for path in [q / "PROVENANCE.md" for q in (d, *above)]:
        text = path.read_text() if path.is_file() else ""
        rates = sorted({float(v) for v in _PROVENANCE_FPS.findall(text)})
        if len(rates) > 1:
            raise PlaceError(
                f"place {place.name!r}: {path} states the frame rates "
                f"{', '.join(f'{r:g}' for r in rates)} fps (t = frame / fps); set 'fps' "
                "in the place sidecar to the rate of the obsmat.txt frame numbers")
        if rates:
            return rates[0]
    return DEFAULT_FPS


__all__ = ["DEFAULT_FPS", "recording_fps"]
