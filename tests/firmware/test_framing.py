"""The firmware's CRC-32 and COBS (C, host build) against the references nobody here wrote: zlib's crc32 and
the ``cobs`` package (Cheshire & Baker 1999)."""

from __future__ import annotations

import zlib

import pytest
from cobs import cobs
from hypothesis import given
from hypothesis import strategies as st

from tests.firmware import fwhost


def test_crc32_check_value():
    # the catalogue's check value of CRC-32/ISO-HDLC: crc("123456789") = 0xCBF43926
    assert fwhost.crc32(b"123456789") == 0xCBF43926 == zlib.crc32(b"123456789")
    assert fwhost.crc32(b"") == 0


@given(st.binary(max_size=600))
def test_crc32_equals_zlib(data):
    assert fwhost.crc32(data) == zlib.crc32(data)


def test_cobs_worked_examples():
    # Cheshire & Baker's examples (also the cobs package's): a zero becomes a code byte; 254 non-zero bytes
    # fill a group of code 0xFF
    assert fwhost.cobs_encode(b"\x00") == b"\x01\x01"
    assert fwhost.cobs_encode(b"\x11\x22\x00\x33") == b"\x03\x11\x22\x02\x33"
    assert fwhost.cobs_encode(bytes(range(1, 255))) == b"\xff" + bytes(range(1, 255)) + b"\x01"


@given(st.binary(max_size=600))
def test_cobs_encode_equals_the_package_and_round_trips(data):
    enc = fwhost.cobs_encode(data)
    assert enc == cobs.encode(data) and b"\x00" not in enc
    assert fwhost.cobs_decode(enc) == data


@given(st.binary(max_size=300))
def test_cobs_decode_accepts_and_rejects_as_the_package(data):
    try:
        want = cobs.decode(data)
    except cobs.DecodeError:
        want = None
    assert fwhost.cobs_decode(data) == want


@given(st.binary(min_size=1, max_size=300), st.data())
def test_cobs_decode_rejects_a_zero_inside_an_encoding(data, draw):
    enc = bytearray(cobs.encode(data))
    i = draw.draw(st.integers(0, len(enc) - 1))
    enc[i] = 0  # a delimiter can never be inside a frame
    assert fwhost.cobs_decode(bytes(enc)) is None
    with pytest.raises(cobs.DecodeError):
        cobs.decode(bytes(enc))
