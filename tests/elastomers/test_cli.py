"""``hea materials``: JSON shapes, and bad input giving exit 2 with one line naming the column/row."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from hea.cli import main
from hea_core.paths import data_path

SYN = str(data_path("elastomers", "synthetic_ogden3.csv"))


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_list_json(capsys):
    rc, out, _ = run(capsys, "materials", "list", "--json")
    doc = json.loads(out)
    assert rc == 0
    names = [m["name"] for m in doc["materials"]]
    assert names[:4] == ["PUR", "TPE", "NR", "PDMS"]
    assert doc["materials"][3]["shore_a"] == 37 and doc["materials"][3]["r_in_m"] == 0.005


def test_modulus_json_shape(capsys):
    rc, out, _ = run(capsys, "materials", "modulus", "--shore-a", "45", "--json")
    doc = json.loads(out)
    assert rc == 0 and doc["shore_a"] == 45
    assert [r["method"] for r in doc["results"]] == ["gent", "loglinear", "bs903"]
    assert set(doc["results"][0]) == {"method", "E_Pa", "mu_Pa", "in_range", "warning"}
    assert doc["results"][0]["E_Pa"] == pytest.approx(2.0379e6, rel=1e-4)
    rc, out, _ = run(capsys, "materials", "modulus", "--material", "PDMS", "--method", "gent", "--json")
    r = json.loads(out)["results"][0]
    assert r["in_range"] is False and "outside the gent range" in r["warning"]


def test_fit_json_shape(capsys, tmp_path):
    save = tmp_path / "m.json"
    rc, out, _ = run(
        capsys,
        "materials",
        "fit",
        SYN,
        "--model",
        "ogden",
        "--terms",
        "3",
        "--modes",
        "uniaxial,planar",
        "--json",
        "--save",
        str(save),
    )
    doc = json.loads(out)
    assert rc == 0
    for k in ("model", "params", "std_errors", "metrics", "stable", "warnings"):
        assert k in doc
    assert doc["model"] == "ogden" and set(doc["metrics"]) == {"uniaxial", "planar"}
    assert set(doc["metrics"]["planar"]) >= {"r2", "mean_rel_error"}
    assert doc["metrics"]["uniaxial"]["mean_rel_error"] < 0.05
    assert json.loads(save.read_text())["model"] == "ogden"


def test_plot_writes_png(capsys, tmp_path):
    out = tmp_path / "fig.png"
    rc, _, _ = run(capsys, "materials", "plot", SYN, "--model", "yeoh", "--terms", "2", "--out", str(out))
    assert rc == 0 and out.read_bytes()[:4] == b"\x89PNG"


def test_report_without_srmd_says_so(capsys, tmp_path):
    from elastomers.report import write_materials_page

    page = write_materials_page(tmp_path / "m", srmd_dir=tmp_path / "nowhere")
    text = page.read_text()
    assert "not found" in text and "Gent" in text and "<img" in text


@pytest.mark.parametrize(
    "content,needle",
    [
        ("stretch,nominal_stress_Pa\n1.5,1000\n", "column 'mode'"),
        ("mode,stretch,nominal_stress_Pa\nuniaxial,1.5,1000\nsideways,1.6,1100\n", ":3, column 'mode'"),
        ("mode,stretch,nominal_stress_Pa\nuniaxial,1.5,1000\nuniaxial,0,1100\n", ":3, column 'stretch'"),
        ("mode,stretch,nominal_stress_Pa\nuniaxial,1.5,nan\n", ":2, column 'nominal_stress_Pa'"),
        ("", "empty file"),
        ("mode;stretch;nominal_stress_Pa\nuniaxial;1.5;1000\n", "semicolons"),
    ],
)
def test_fit_bad_input_exit_2(capsys, tmp_path, content, needle):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    rc, out, err = run(capsys, "materials", "fit", str(p), "--model", "yeoh", "--json")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err


def test_subprocess_exit_code_and_one_line(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("mode,stretch,nominal_stress_kPa\nuniaxial,-3,1\n")
    cp = subprocess.run(
        [sys.executable, "-m", "hea", "materials", "fit", str(p), "--json"], capture_output=True, text=True, timeout=120
    )
    assert cp.returncode == 2 and cp.stdout == ""
    lines = cp.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.csv:2, column 'stretch'" in lines[0]
    cp = subprocess.run(
        [sys.executable, "-m", "hea", "materials", "modulus", "--shore-a", "120"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert cp.returncode == 2 and "--shore-a" in cp.stderr and len(cp.stderr.strip().splitlines()) == 1


def test_materials_page_with_real_fits(srmd_dir, tmp_path):
    from elastomers.report import add_srmd_section, hardness_check_table, shore_table
    from hea_core.html import Page

    tab = shore_table()
    assert list(tab["material"]) == ["PUR", "TPE", "NR", "PDMS"]
    assert tab.loc[2, "E_gent_MPa"] == pytest.approx(2.0379, rel=1e-4)
    assert tab.loc[3, "gent_in_range"].startswith("no")
    page = Page("t")
    res = add_srmd_section(page, srmd_dir, materials=("Dragon Skin 30", "Nonexistent Gel"))
    assert [r.material for r in res] == ["Dragon Skin 30"]
    assert "Nonexistent Gel: not found" in page.html()
    chk = hardness_check_table(res)
    assert chk.loc[0, "shore_a"] == 30 and chk.loc[0, "fitted_mu0_kPa"] == pytest.approx(res[0].model.mu0 / 1e3)
