"""The reference image of a place's recording: its homography (``H.txt``, image pixels to world
metres), for drawing places and tracks on the frame and for telling which part of a place's
social circle the camera sees (:mod:`intent.places.quirks`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import PlaceError
from .sidecar import get_place

#: the reference frames of the shipped recordings, tried in this order in a recording's directory
REFERENCE_IMAGES = ("reference.png", "reference.jpg", "reference_students03.png")



def read_homography(place, data_dir=None) -> np.ndarray:
    """The recording's ``H.txt`` (3x3). In these files H maps image ``(row, col, 1)`` pixels
    of ``reference.png`` to world metres (checked on the data: the inverse puts the tracks on
    the pavement of the reference image and their ends on the image borders)."""
    place = get_place(place)
    path = place.recording_dir(data_dir) / "H.txt"
    if not path.exists():
        raise FileNotFoundError(f"place {place.name!r}: {path} is missing (needed only to draw "
                                "on the reference image)")
    H = np.loadtxt(path)
    if H.shape != (3, 3):
        raise PlaceError(f"{path}: expected a 3x3 homography, got shape {H.shape}")
    return H


def world_to_image(H: np.ndarray, wx, wy, offset_xy_m=(0.0, 0.0)):
    """World points (m) -> reference-image pixels ``(col, row)``, through ``inv(H)``; the
    world points are first shifted by ``offset_xy_m`` (m), for recordings whose annotations
    are offset from the frame of their H.txt (zara02)."""
    wx = np.asarray(wx, dtype=float) + offset_xy_m[0]
    wy = np.asarray(wy, dtype=float) + offset_xy_m[1]
    p = np.linalg.inv(H) @ np.vstack([wx.ravel(), wy.ravel(), np.ones(wx.size)])
    return p[1] / p[2], p[0] / p[2]


def world_is_right_handed(H: np.ndarray, at_xy_m=(0.0, 0.0)) -> bool:
    """Whether the world frame is right-handed seen from above, from the homography: the
    image (col right, row down) of a camera looking down is a clockwise frame, so a
    right-handed world maps to it with a negative Jacobian determinant."""
    x0, y0 = at_xy_m
    e = 1e-3
    c0, r0 = world_to_image(H, [x0], [y0])
    cx, rx = world_to_image(H, [x0 + e], [y0])
    cy, ry = world_to_image(H, [x0], [y0 + e])
    det = (cx[0] - c0[0]) * (ry[0] - r0[0]) - (cy[0] - c0[0]) * (rx[0] - r0[0])
    return bool(det < 0)



def reference_image_path(place, data_dir=None) -> Path:
    """The recording's reference frame (:data:`REFERENCE_IMAGES`); FileNotFoundError naming
    the directory when it has none."""
    place = get_place(place)
    root = place.recording_dir(data_dir)
    for name in REFERENCE_IMAGES:
        if (root / name).exists():
            return root / name
    raise FileNotFoundError(f"place {place.name!r}: no reference image ({', '.join(REFERENCE_IMAGES)}) "
                            f"in {root}; it is needed to tell which part of the place the "
                            "camera sees")


def image_size(place, data_dir=None) -> tuple[int, int]:
    """``(width, height)`` of the recording's reference frame, pixels."""
    import matplotlib.image as mpimg

    h, w = mpimg.imread(reference_image_path(place, data_dir)).shape[:2]
    return int(w), int(h)


__all__ = ["REFERENCE_IMAGES", "read_homography", "world_to_image", "world_is_right_handed",
           "reference_image_path", "image_size"]
