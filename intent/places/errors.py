"""The error of a malformed place sidecar."""
from __future__ import annotations


class PlaceError(ValueError):
    """A place sidecar is malformed; the message names the file, the key and the fix."""


__all__ = ["PlaceError"]
