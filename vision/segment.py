"""Tube segmentation that ignores the chessboard behind: a colour model or a rest-frame difference.

Colour mode. The board is grey (black and white squares, any shade of grey), the tube is coloured. The
score is the projection of the BGR value on the tube colour's chroma direction,
``s = w . bgr`` with ``w = (c - mean(c)) / |c - mean(c)|`` (``c`` the tube's median BGR), and
``sum(w) = 0`` makes every grey exactly 0. A pixel that is a fraction ``a`` tube and ``1 - a`` grey
scores ``a s_tube``: the score is linear in coverage, so a blurred edge crosses half its local contrast at
the silhouette, whichever square lies behind. The tube's pixels are first found by an HSV range
(``cv2.inRange``; hue wraps when H1 > H2) or, by default, by chroma ``max(B,G,R) - min(B,G,R) > 50``.

Background mode. The score is ``|B - B0| + |G - G0| + |R - R0|`` against a frame without the tube (or with
it elsewhere): linear in coverage pixel by pixel, its contrast differing between squares, which the local
contrast of :mod:`vision.centreline` absorbs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hea_core.errors import InputError, ParameterError

DEFAULT_MIN_CHROMA = 50


@dataclass(frozen=True)
class ColourModel:
    """What the centreline march samples: mode 0 colour projection ``w``, mode 1 background difference."""

    mode: int
    w: np.ndarray
    level: float
    background: np.ndarray | None = None


def parse_hsv_range(text: str):
    """``"H1,S1,V1:H2,S2,V2"`` (OpenCV HSV: H 0-179, S and V 0-255) -> (lo, hi) uint8 arrays."""
    try:
        a, b = text.split(":")
        lo = [int(v) for v in a.split(",")]
        hi = [int(v) for v in b.split(",")]
    except ValueError:
        raise ParameterError("color", text, "H1,S1,V1:H2,S2,V2 with integers, e.g. 0,100,50:25,255,255") from None
    if len(lo) != 3 or len(hi) != 3:
        raise ParameterError("color", text, "three values on each side of ':'")
    for v, top in zip(lo + hi, (179, 255, 255, 179, 255, 255)):
        if not 0 <= v <= top:
            raise ParameterError("color", text, "H in 0..179, S and V in 0..255")
    return np.array(lo, np.uint8), np.array(hi, np.uint8)


def hsv_mask(image, lo, hi) -> np.ndarray:
    """Binary mask (uint8 0/255) of pixels in the HSV range; hue wraps around when lo[0] > hi[0]."""
    import cv2

    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    if lo[0] <= hi[0]:
        return cv2.inRange(hsv, lo, hi)
    m1 = cv2.inRange(hsv, np.array([lo[0], lo[1], lo[2]], np.uint8), np.array([179, hi[1], hi[2]], np.uint8))
    m2 = cv2.inRange(hsv, np.array([0, lo[1], lo[2]], np.uint8), np.array([hi[0], hi[1], hi[2]], np.uint8))
    return cv2.bitwise_or(m1, m2)


def chroma_mask(image, min_chroma: int = DEFAULT_MIN_CHROMA) -> np.ndarray:
    """Mask of pixels whose chroma ``max - min`` over B, G, R exceeds ``min_chroma``."""
    mx = image.max(axis=2).astype(np.int16)
    mn = image.min(axis=2).astype(np.int16)
    return ((mx - mn) > min_chroma).astype(np.uint8) * 255


def colour_model(image, mask, *, min_pixels: int = 50, where: str = "image") -> ColourModel:
    """Colour model from the tube's pixels (``mask`` > 0): chroma direction ``w`` and median score."""
    sel = mask > 0
    n = int(sel.sum())
    if n < min_pixels:
        raise InputError(f"no tube visible: {n} pixels of the tube's colour (need >= {min_pixels})", file=where)
    c = np.median(image[sel].astype(float), axis=0)
    w = c - c.mean()
    nw = np.linalg.norm(w)
    if nw < 15:
        raise InputError(
            f"the selected pixels are nearly grey (chroma {nw:.1f}); choose a colour range "
            "that matches the tube or use --background",
            file=where,
        )
    w = w / nw
    level = float(np.median(image[sel].astype(float) @ w))
    return ColourModel(0, w, level)


def background_model(
    image, background, *, threshold: float = 60.0, min_pixels: int = 50, where: str = "image"
) -> tuple[ColourModel, np.ndarray]:
    """Background-difference model and the mask of changed pixels."""
    import cv2

    if background.shape != image.shape:
        raise InputError(
            f"background size {background.shape[1]}x{background.shape[0]} differs from the "
            f"image's {image.shape[1]}x{image.shape[0]}",
            file=where,
        )
    diff = cv2.absdiff(image, background).astype(np.float32).sum(axis=2)
    mask = (diff > threshold).astype(np.uint8) * 255
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n = int((mask > 0).sum())
    if n < min_pixels:
        raise InputError(f"no tube visible: {n} pixels differ from the background (need >= {min_pixels})", file=where)
    level = float(np.median(diff[mask > 0]))
    return ColourModel(1, np.zeros(3), level, np.ascontiguousarray(background.astype(np.float32))), mask
