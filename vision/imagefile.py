"""Reading one image file: its header is checked before any pixel is decoded.

A small file can decode to gigabytes (a 1.2 MB PNG of one colour is 20000 x 20000 px, 1.2 GB as BGR), so
:func:`read_image` reads the width and height from the header first (Pillow reads only the header on
open) and refuses more than :data:`MAX_PIXELS`, and fewer than ``min_px`` a side where a caller needs an
image of some size (a chessboard cannot be found in a 1x1 PNG). Errors name the file.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from hea_core.errors import DataFormatError, InputError
from hea_core.sizes import format_bytes

#: most pixels an image may have (50 megapixels: 150 MB as BGR; the rig's camera has 0.48)
MAX_PIXELS = 50_000_000
#: bytes a decoded pixel takes: BGR, one uint8 a channel (what OpenCV's imread returns)
PIXEL_BYTES = 3


def decoded_bytes(width: float, height: float) -> float:
    """Bytes of a ``width`` x ``height`` image decoded (``PIXEL_BYTES`` a pixel; tested against the array
    OpenCV returns)."""
    return float(width) * float(height) * PIXEL_BYTES


def size_problem(width: float, height: float) -> str | None:
    """Why a ``width`` x ``height`` image is too large to decode, with what it would take, or None."""
    n = float(width) * float(height)
    if n <= MAX_PIXELS:
        return None
    return (
        f"the image is {width:g}x{height:g} px ({n / 1e6:.3g} megapixels); at most {MAX_PIXELS / 1e6:g} megapixels "
        f"(decoded it would need about {format_bytes(decoded_bytes(width, height))})"
    )


def image_size(path) -> tuple[int, int]:
    """``(width, height)`` from the file's header, without decoding it; checked against :data:`MAX_PIXELS`."""
    from PIL import Image, UnidentifiedImageError

    p = Path(path)
    if not p.exists():
        raise InputError("image not found", file=p)
    try:
        with Image.open(p) as im:
            w, h = im.size
    except Image.DecompressionBombError as exc:  # Pillow's own bound (about 179 megapixels), above ours
        # Pillow says the header's pixel count ("Image size (400000000 pixels) exceeds limit ..."), not w x h
        m = re.search(r"\((\d+) pixels\)", str(exc))
        n = float(m.group(1)) if m else None
        said = f"{n / 1e6:.3g} megapixels" if n else f"more than {MAX_PIXELS / 1e6:g} megapixels"
        need = f" (decoded it would need about {format_bytes(decoded_bytes(n, 1))})" if n else ""
        raise DataFormatError(
            f"the image header declares {said}; at most {MAX_PIXELS / 1e6:g} megapixels{need}", file=p
        ) from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        # Pillow reads the formats OpenCV writes and reads here (PNG, JPEG, BMP, TIFF, PPM/PGM)
        raise DataFormatError(f"unreadable image header ({exc})", file=p) from None
    problem = size_problem(w, h)
    if problem:
        raise DataFormatError(problem, file=p)
    return int(w), int(h)


def read_image(path, min_px: int = 1) -> np.ndarray:
    """BGR uint8 image of ``path``, its header checked first (:func:`image_size`); each side >= ``min_px``."""
    import cv2

    p = Path(path)
    w, h = image_size(p)
    if min(w, h) < min_px:
        raise DataFormatError(f"the image is {w}x{h} px; expected at least {min_px} px a side", file=p)
    img = cv2.imread(str(p), cv2.IMREAD_COLOR)
    if img is None:
        raise DataFormatError("unreadable image (not a format OpenCV can decode)", file=p)
    return img
