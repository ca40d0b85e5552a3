"""Text inside image files: PNG text chunks and JPEG comments, so a generated image says so in the file.

PNG (ISO/IEC 15948, W3C PNG 2nd edition, section 11.3.4): an ``iTXt`` chunk is
``length (4 bytes, big-endian) | "iTXt" | keyword (Latin-1, 1-79 bytes) 0 | compression flag 0 |
compression method 0 | language tag 0 | translated keyword 0 | text (UTF-8) | CRC-32 of type and data``;
the chunks go right after ``IHDR``. JPEG (ITU-T T.81, B.2.4.5): a ``COM`` segment
``FF FE | length (2 bytes, counting itself) | text`` right after ``SOI``. Pillow, exiftool and image
viewers read both. The pixels are untouched: only bytes the decoders skip are added.
"""

from __future__ import annotations

import json
import struct
import zlib

from hea_core.errors import DataFormatError, ParameterError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _png_chunks(png: bytes):
    """(type, data, start, end) of every chunk; DataFormatError if ``png`` is not a PNG stream."""
    if not png.startswith(PNG_SIGNATURE):
        raise DataFormatError("not a PNG stream (no PNG signature)")
    i = len(PNG_SIGNATURE)
    while i + 8 <= len(png):
        (n,) = struct.unpack(">I", png[i : i + 4])
        kind = png[i + 4 : i + 8]
        end = i + 12 + n
        if end > len(png):
            raise DataFormatError(f"PNG chunk {kind!r} runs past the end of the stream")
        yield kind, png[i + 8 : i + 8 + n], i, end
        i = end
    if i < len(png):
        raise DataFormatError(f"PNG stream ends inside a chunk header ({len(png) - i} stray bytes)")


def add_png_text(png: bytes, items: dict[str, str]) -> bytes:
    """``png`` with one ``iTXt`` chunk per ``keyword: text`` item, right after ``IHDR``."""
    chunks = list(_png_chunks(png))
    if not chunks or chunks[0][0] != b"IHDR":
        raise DataFormatError("PNG stream does not start with IHDR")
    out = b""
    for key, text in items.items():
        k = str(key).encode("latin-1", errors="strict")
        if not 1 <= len(k) <= 79 or b"\x00" in k:
            raise ParameterError("keyword", key, "1-79 Latin-1 characters without NUL")
        out += _chunk(b"iTXt", k + b"\x00\x00\x00\x00\x00" + str(text).encode("utf-8"))
    at = chunks[0][3]
    return png[:at] + out + png[at:]


def read_png_text(png: bytes) -> dict[str, str]:
    """Every ``tEXt`` / ``iTXt`` item of a PNG stream (uncompressed ones), keyword -> text."""
    out = {}
    for kind, data, _, _ in _png_chunks(png):
        if kind == b"tEXt":
            k, _, v = data.partition(b"\x00")
            out[k.decode("latin-1")] = v.decode("latin-1")
        elif kind == b"iTXt":
            k, _, rest = data.partition(b"\x00")
            if rest[:1] == b"\x00":  # not compressed
                _lang, _, rest = rest[2:].partition(b"\x00")
                _tkey, _, text = rest.partition(b"\x00")
                out[k.decode("latin-1")] = text.decode("utf-8")
    return out


def add_jpeg_comment(jpeg: bytes, text: str) -> bytes:
    """``jpeg`` with a ``COM`` segment right after ``SOI``."""
    if not jpeg.startswith(b"\xff\xd8"):
        raise DataFormatError("not a JPEG stream (no SOI marker)")
    data = text.encode("utf-8")
    if len(data) > 65533:
        raise ParameterError("text", f"{len(data)} bytes", "at most 65533 bytes in one JPEG comment")
    return jpeg[:2] + b"\xff\xfe" + struct.pack(">H", len(data) + 2) + data + jpeg[2:]


def mark_synthetic(data: bytes, suffix: str, generator: str, parameters: dict) -> bytes:
    """An encoded image (``suffix`` .png or .jpg/.jpeg; others unchanged) labelled synthetic in the file:
    ``Source: synthetic``, ``Software: <generator>`` and a JSON ``Comment`` with ``synthetic: true``, the
    generator and ``parameters`` (PNG text chunks; one JSON comment in a JPEG)."""
    doc = json.dumps({"synthetic": True, "generator": generator, **parameters}, sort_keys=True, default=str)
    s = suffix.lower()
    if s == ".png":
        return add_png_text(data, {"Source": "synthetic", "Software": generator, "Comment": doc})
    if s in (".jpg", ".jpeg"):
        return add_jpeg_comment(data, doc)
    return data
