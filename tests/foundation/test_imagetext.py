"""Text in image files (hea_core.imagetext), read back by Pillow (a reader nobody here wrote)."""

from __future__ import annotations

import io
import json

import cv2
import numpy as np
import pytest
from PIL import Image

from hea_core.errors import DataFormatError, ParameterError
from hea_core.imagetext import add_jpeg_comment, add_png_text, mark_synthetic, read_png_text


def _image():
    rng = np.random.default_rng(0)
    return rng.integers(0, 255, (20, 30, 3), dtype=np.uint8)


def test_png_text_is_read_by_pillow_and_pixels_unchanged():
    img = _image()
    png = cv2.imencode(".png", img)[1].tobytes()
    out = add_png_text(png, {"Source": "synthetic", "Comment": "seed 3, µ = 0.8 (UTF-8)"})
    pil = Image.open(io.BytesIO(out))
    pil.load()  # checks every chunk's CRC
    assert pil.text == {"Source": "synthetic", "Comment": "seed 3, µ = 0.8 (UTF-8)"}
    assert read_png_text(out) == pil.text
    assert np.array_equal(cv2.imdecode(np.frombuffer(out, np.uint8), cv2.IMREAD_COLOR), img)


def test_jpeg_comment_is_read_by_pillow():
    jpg = cv2.imencode(".jpg", _image())[1].tobytes()
    out = add_jpeg_comment(jpg, '{"synthetic": true}')
    assert Image.open(io.BytesIO(out)).info["comment"] == b'{"synthetic": true}'
    assert np.array_equal(
        cv2.imdecode(np.frombuffer(out, np.uint8), cv2.IMREAD_COLOR),
        cv2.imdecode(np.frombuffer(jpg, np.uint8), cv2.IMREAD_COLOR),
    )


def test_mark_synthetic_png():
    png = cv2.imencode(".png", _image())[1].tobytes()
    t = read_png_text(mark_synthetic(png, ".PNG", "gen (module)", {"seed": 4}))
    assert t["Source"] == "synthetic" and t["Software"] == "gen (module)"
    assert json.loads(t["Comment"]) == {"synthetic": True, "generator": "gen (module)", "seed": 4}


def test_bad_streams_and_keywords():
    with pytest.raises(DataFormatError, match="not a PNG"):
        add_png_text(b"GIF89a", {"a": "b"})
    with pytest.raises(DataFormatError, match="not a JPEG"):
        add_jpeg_comment(b"\x89PNG", "x")
    png = cv2.imencode(".png", _image())[1].tobytes()
    with pytest.raises(ParameterError, match="keyword"):
        add_png_text(png, {"": "x"})
    with pytest.raises(DataFormatError, match="past the end"):
        read_png_text(png[:-20])
    with pytest.raises(DataFormatError, match="chunk header"):
        read_png_text(png[:36])
