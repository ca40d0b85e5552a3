"""What a new user meets first: help texts, the example configuration, progress bars, the stale-stage
bookkeeping of partial runs, one material-pages command that never replaces a richer page silently, and
report tables without raw NaN or literal backticks."""

from __future__ import annotations

import io
import json
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hea.cli import COMMANDS, build_parser, main
from hea.config import DEFAULTS, STAGES, default_config, load_config
from hea.pipeline import stale_stages
from hea.stages import DEPENDS_ON, dependants
from hea_core import progress
from hea_core.html import NA_TEXT, Page, inline, read_meta, table_html
from hea_core.paths import data_path

ROOT = Path(__file__).resolve().parents[2]


# --- help -------------------------------------------------------------------------------------------------
def _groups():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_group_opens_its_help_with_one_line(name):
    group = _groups()[name]
    assert group.description and "\n" not in group.description.strip()
    lines = group.format_help().splitlines()
    first = lines[lines.index("") + 1]  # right under the usage lines
    assert first.split()[0] == group.description.split()[0]


@pytest.mark.parametrize(
    "path", [("vision", "calibrate"), ("vision", "measure"), ("vision", "render"), ("report", "materials")]
)
def test_examples_in_the_epilog(path):
    group = _groups()[path[0]]
    sub = next(a for a in group._actions if a.__class__.__name__ == "_SubParsersAction")
    text = sub.choices[path[1]].format_help()
    assert "examples:" in text and f"hea {path[0]} {path[1]} " in text


def test_pipeline_and_top_level_help_show_examples():
    assert "hea pipeline --config examples/pipeline.toml" in _groups()["pipeline"].format_help()
    assert "examples:" in build_parser().format_help()


def test_rule_takes_its_choices(capsys):
    from actuator_design.sweep import RULES

    group = _groups()["design"]
    sub = next(a for a in group._actions if a.__class__.__name__ == "_SubParsersAction")
    rule = next(a for a in sub.choices["choose"]._actions if a.dest == "rule")
    assert tuple(rule.choices) == RULES
    assert main(["design", "choose", "s.parquet", "--out", "d.json", "--rule", "max-angel"]) == 2
    assert "max-angle" in capsys.readouterr().err


# --- the example configuration --------------------------------------------------------------------------
def test_example_config_lists_every_key_with_its_default():
    path = ROOT / "examples" / "pipeline.toml"
    assert load_config(path) == default_config()
    text = path.read_text()
    raw = tomllib.loads(text)
    for section, keys in DEFAULTS.items():
        assert f"[{section}]" in text
        for key, default in keys.items():
            if default is None:  # TOML has no null: shown commented out
                assert f"# {key} = " in text, f"[{section}].{key}"
            else:
                assert raw[section][key] == default, f"[{section}].{key}"


# --- the dependency graph and stale stages --------------------------------------------------------------
def test_dependency_graph():
    assert set(DEPENDS_ON) == set(STAGES)
    assert dependants("design") == ("control", "loop", "report")
    assert dependants("bench") == ("materials", "report")
    assert dependants("loop") == ("report",)
    for s, deps in DEPENDS_ON.items():  # a stage reads only stages before it
        assert all(STAGES.index(d) < STAGES.index(s) for d in deps)


def test_stale_stages_follow_the_output_tokens():
    rec = {
        "design": {"output": "sha256:b", "finished": "t2"},
        "control": {"inputs": {"design": "sha256:b"}, "output": "run:2"},
        "loop": {"inputs": {"design": "sha256:a"}, "design_used": "PDMS, 40 turns", "finished": "t1"},
        "bench": {"output": "run:9"},
        "materials": {"inputs": {"bench": "run:8"}},
    }
    st = stale_stages(rec, design_now="TPE, 120 turns")
    assert set(st) == {"loop", "materials"}
    assert "PDMS, 40 turns" in st["loop"] and "TPE, 120 turns" in st["loop"] and "--stages loop" in st["loop"]
    rec["loop"]["inputs"]["design"] = "sha256:b"  # an identical design.json: still current
    rec["materials"]["inputs"]["bench"] = "run:9"
    assert stale_stages(rec) == {}


# --- progress bars ---------------------------------------------------------------------------------------
def test_bars_follow_the_environment_and_stay_off_stdout(monkeypatch, capsys):
    monkeypatch.setenv("HEA_PROGRESS", "1")
    assert progress.bars_wanted()
    with progress.bar(3, "work", unit="step") as b:
        for _ in range(3):
            b.update()
    cap = capsys.readouterr()
    assert cap.out == "" and "work:" in cap.err and "/3 [" in cap.err and "step" in cap.err
    with progress.bar(3, "quiet", enabled=False) as b:  # --json: off whatever the environment says
        b.update(3)
    assert "quiet" not in capsys.readouterr().err
    monkeypatch.setenv("HEA_PROGRESS", "0")
    assert not progress.bars_wanted()
    monkeypatch.delenv("HEA_PROGRESS")
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal
    assert not progress.bars_wanted()


def test_sweep_reports_each_task_to_the_given_bar():
    from actuator_design import sweep

    class Bar:
        n = 0

        def update(self, k=1):
            self.n += k

    b = Bar()
    tasks = sweep.make_tasks(["PDMS", "TPE"], [0, 240], np.array([0.0, 1e5]))
    sweep.run(tasks, executor="serial", progress=b)
    assert b.n == len(tasks) == 2


# --- one material-pages command ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_db(tmp_path_factory):
    from bench.store import Store

    db = tmp_path_factory.mktemp("store") / "hea.db"
    with Store(db) as st:
        st.ingest([data_path("bench", "force_TPE.csv"), data_path("bench", "bending_TPE.lvm")])
    return db


def test_report_refuses_to_replace_the_pipelines_page(small_db, tmp_path, capsys):
    page = tmp_path / "materials.html"
    Page("the pipeline's page", meta={"generator": "hea pipeline", "source": "bench store out/hea.db"}).write(page)
    before = page.read_text()
    rc = main(["report", "materials", "--db", str(small_db), "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and "`hea pipeline`" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert page.read_text() == before
    rc = main(["report", "materials", "--db", str(small_db), "--out", str(tmp_path), "--force"])
    assert rc == 0 and "warning: --force" in capsys.readouterr().err
    meta = read_meta(page)
    assert meta["generator"] == "hea report materials" and meta["source"] == f"bench store {small_db}"
    # the same command from the same store may refresh its own page; another store may not
    assert main(["report", "materials", "--db", str(small_db), "--out", str(tmp_path)]) == 0
    other = tmp_path / "other.db"
    other.write_bytes(small_db.read_bytes())
    capsys.readouterr()
    assert main(["report", "materials", "--db", str(other), "--out", str(tmp_path)]) == 2
    assert f"bench store {small_db}" in capsys.readouterr().err


def test_library_page_without_a_store(tmp_path, capsys):
    rc = main(["report", "materials", "--out", str(tmp_path), "--srmd-dir", str(tmp_path), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["report"].endswith("materials.html")
    assert read_meta(doc["report"])["source"].startswith("library")
    # a store's page there is not replaced by the poorer library page
    Page("store page", meta={"generator": "hea report materials", "source": "bench store x.db"}).write(
        tmp_path / "materials.html"
    )
    assert main(["report", "materials", "--out", str(tmp_path), "--srmd-dir", str(tmp_path)]) == 2


def test_materials_report_points_to_the_one_command(capsys):
    assert main(["materials", "report", "--out", "x"]) == 2
    assert "hea report materials" in capsys.readouterr().err


# --- pages ------------------------------------------------------------------------------------------------
def test_tables_show_missing_values_and_align_by_kind():
    df = pd.DataFrame({"mu_MPa": [0.42, np.nan], "material": ["PDMS", None], "ok": [True, False], "n": [1, 2]})
    h = table_html(df, caption="`hea bench fit` moduli")
    assert "NaN" not in h and "nan" not in h and h.count(NA_TEXT) == 2
    assert '<td class="n">0.42</td>' in h and '<td class="t">PDMS</td>' in h and ">yes<" in h
    assert "<code>hea bench fit</code>" in h and "`" not in h
    assert "mu_<wbr>MPa" in h and 'class="tw"' in h  # headers may wrap; wide tables scroll, never cut


def test_backticks_become_code():
    assert inline("run `hea pipeline` <now>") == "run <code>hea pipeline</code> &lt;now&gt;"
    p = Page("t")
    p.p("Generated by `hea pipeline`.")
    assert "`" not in p.html()


def test_log_axis_labels_are_plain_numbers():
    from hea_core import plotting

    fig, ax = plotting.new_figure()
    ax.bar([0, 1, 2], [0.38, 1.1, 3.5])
    ax.set_yscale("log")
    ax.set_ylim(0.3, 4.5)
    plotting.plain_log_ticks(ax)
    fig.canvas.draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    minor = [t.get_text() for t in ax.get_yticklabels(minor=True) if t.get_text()]
    plotting.close(fig)
    assert labels and all("10^" not in s and "\\times" not in s and "$" not in s for s in labels)
    assert {"0.5", "1", "2", "3"} <= set(labels) and minor == []
