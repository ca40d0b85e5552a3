"""The shared JSON-object reader: every failure names the file (and the line for bad JSON)."""

import pytest

from hea_core.errors import DataFormatError
from hea_core.jsonfile import read_json_object


def test_reads_an_object(tmp_path):
    p = tmp_path / "a.json"
    p.write_text('{"x": 1}')
    assert read_json_object(p) == {"x": 1}


@pytest.mark.parametrize(
    "content,needle,row",
    [
        (None, "design file not found", None),
        (b"\xff\xfe\x00{", "cannot read the design file", None),
        (b'{"x": 1,\n "y": }', "not JSON", 2),
        (b"[1, 2]", "expected a JSON object in the design file, got a list", None),
    ],
)
def test_failures_name_the_file(tmp_path, content, needle, row):
    p = tmp_path / "d.json"
    if content is not None:
        p.write_bytes(content)
    with pytest.raises(DataFormatError, match=needle) as e:
        read_json_object(p, "design file")
    assert e.value.file == str(p) and e.value.row == row


def test_control_loader_now_names_a_non_utf8_file(tmp_path):
    from control.formats.designfile import load_actuator

    p = tmp_path / "design.json"
    p.write_bytes(b"\xff\xfe")
    with pytest.raises(DataFormatError, match="cannot read the design file"):
        load_actuator(p)
