"""The pipeline configuration: defaults, merging, and errors that name the key."""

import pytest

from hea.config import STAGES, default_config, load_config, merge_config, parse_stages, quick_overrides
from hea_core.errors import InputError


def write(tmp_path, text):
    p = tmp_path / "pipeline.toml"
    p.write_text(text)
    return p


def test_defaults_without_file():
    cfg = load_config(None)
    assert cfg["design"]["turns"] == [0, 400, 20]
    assert cfg["loop"]["can_delay_ms"] == 4.0  # the paper's CAN round trip


def test_values_merge_and_paths_resolve_relative_to_file(tmp_path):
    p = write(
        tmp_path,
        '[design]\nturns = [0, 300, 60]\n[bench]\ndata = ["tests/*.csv"]\n[camera]\ncalibration = "cam.json"\n',
    )
    cfg = load_config(p)
    assert cfg["design"]["turns"] == [0, 300, 60]
    assert cfg["design"]["materials"] == ["PUR", "TPE", "NR", "PDMS"]  # untouched default
    assert cfg["bench"]["data"] == [str(tmp_path / "tests/*.csv")]
    assert cfg["camera"]["calibration"] == str(tmp_path / "cam.json")


@pytest.mark.parametrize(
    "text,needle",
    [
        ("[design]\nturnz = [0, 10, 1]\n", "[design].turnz"),
        ("[desing]\nturns = [0, 10, 1]\n", "[desing]"),
        ("[loop]\nfps = 'fast'\n", "[loop].fps"),
        ("[loop]\nenabled = 1\n", "[loop].enabled"),
        ("[design]\nturns = [10, 0, 1]\n", "[design].turns"),
        ("[design]\nmax_pressure_kPa = -1\n", "max_pressure_kPa"),
        ("[control]\nscenarios = ['chirp', 'warp']\n", "warp"),
        ("[loop]\ntargets_mm = ['far']\n", "targets_mm"),
        ("[design]\nrule = 'prettiest'\n", "[design].rule"),
        ("[design]\nfem_mesh = 'huge'\n", "[design].fem_mesh = 'huge'"),
        ("[control]\nrepeats = 1\n", "[control].repeats = 1"),
        ("[control]\nrepeats = 2.5\n", "[control].repeats"),
        ("[design\n", "not valid TOML"),
    ],
)
def test_errors_name_the_key(tmp_path, text, needle):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        load_config(p)
    assert needle in str(e.value)
    assert str(p) in str(e.value)


def test_missing_file_named(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_config(tmp_path / "nope.toml")


def test_parse_stages_orders_and_rejects():
    assert parse_stages(None) == STAGES
    assert parse_stages("control,design") == ("design", "control")
    with pytest.raises(InputError, match="contorl"):
        parse_stages("contorl")


def test_quick_is_smaller_and_does_not_mutate():
    cfg = default_config()
    q = quick_overrides(cfg)
    assert q["design"]["turns"][2] > cfg["design"]["turns"][2]
    assert q["loop"]["duration_s"] < cfg["loop"]["duration_s"]
    assert cfg["design"]["turns"] == [0, 400, 20]


def test_merge_rejects_non_table():
    with pytest.raises(InputError, match=r"\[design\] must be a table"):
        merge_config(default_config(), {"design": 3})


def test_fem_mesh_names_are_the_fem_presets():
    from actuator_design.fem.mesh import PRESETS
    from hea.config import FEM_MESHES

    assert set(FEM_MESHES) == set(PRESETS)
