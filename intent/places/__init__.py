"""Places of the real recordings that play the robot, and their self-labelled data.

The public pedestrian recordings in ``../shared/data`` (UCY Zara 01/02, ETH BIWI Hotel;
positions only, 2.5 Hz) have no robot. A *place* of the scene takes its role: a shop door, a
bench, a tram stop. Each place is a small JSON sidecar shipped with the package
(``intent/places/<name>.json``)::

    {"name": "zara01_door", "recording": "ucy_zara/zara01",
     "fps": 25.0,                    # frame numbers per second: t = frame / fps (optional)
     "origin_xy_m": [x, y],          # the place, in the recording's world frame, metres
     "heading_rad": h,               # robot x axis in the world frame (toward where people
                                     # come from), radians from world +x toward world +y
     "world_right_handed": false,    # is the world frame right-handed seen from above?
     "rule": "track_end_within",     # or "dwell"
     "radius_m": 1.0, "dwell_s": null, "window_s": 10.0, "social_radius_m": 4.0,
     "reasoning": "...", "counts": {...}}

``fps`` is the rate of the recording's frame numbers (frames per second); without it, the rate
its ``PROVENANCE.md`` states, else 25 fps (:func:`recording_fps`).

Labelling rules (paper, sec. 3.1, made position-only):

* ``"track_end_within"`` (a door): a person whose track ends within ``radius_m`` of the
  place went through it; the interaction is an event at the track end
  (:func:`intent.label_by_events`).
* ``"dwell"`` (a bench, a waiting spot): the paper's heuristic, an uninterrupted stay of
  ``dwell_s`` within ``radius_m`` (:func:`intent.label_by_distance`).

:func:`load_place` reads the recording, moves it into the place's robot frame (x forward =
``heading_rad``, y left, metres), segments it within ``social_radius_m`` and labels it.
:func:`place_counts` tells which places have enough positive sequences to be studied.
"""
from __future__ import annotations

from ..load import read_obsmat
from .errors import PlaceError
from .events import track_end_events
from .framerate import DEFAULT_FPS, recording_fps
from .sidecar import (COMBINED_KEYS, DEFAULT_VISIBLE_RADIUS_M, MIN_POSITIVES, PLACES_DIR,
                      REQUIRED_KEYS, RULES, CombinedPlace, Place, get_place, list_places,
                      place_from_dict, read_place)
from .loading import load_place, obsmat_path, place_parts, place_tracks
from .image import image_size, read_homography, world_is_right_handed, world_to_image
from .survey import (COUNT_COLUMNS, counts_of, entries_table, heading_from_data,
                     neighbour_counts, place_counts, qualifying_places, quiet_loads,
                     recording_quirks, visible_share)

__all__ = ["Place", "CombinedPlace", "COMBINED_KEYS", "DEFAULT_VISIBLE_RADIUS_M", "PlaceError", "RULES", "MIN_POSITIVES", "REQUIRED_KEYS", "PLACES_DIR",
           "place_from_dict", "read_place", "list_places", "get_place", "obsmat_path", "quiet_loads",
           "DEFAULT_FPS", "recording_fps",
           "place_tracks", "track_end_events", "load_place", "counts_of", "place_counts", "place_parts",
           "qualifying_places", "heading_from_data", "read_homography", "world_to_image",
           "world_is_right_handed", "image_size", "entries_table", "neighbour_counts",
           "recording_quirks", "visible_share",
           "read_obsmat", "COUNT_COLUMNS"]
