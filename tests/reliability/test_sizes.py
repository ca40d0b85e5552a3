"""Sizes a user gives: each estimate against the allocation of a small real case (within a factor 2), the
refusals that state it, and the machine check (``hea_core.sizes``) with a machine made small."""

from __future__ import annotations

import argparse
import base64
import json
import re
import tracemalloc

import numpy as np
import pytest

from hea_core import sizes
from hea_core.cliargs import bounded
from hea_core.errors import InputError

FIGURE = re.compile(r"about \d[\d.e+]* (MiB|GiB|TiB|PiB|EiB|s|min|h|days|years)\b")


def _peak(fn):
    tracemalloc.start()
    try:
        out = fn()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def _within_2x(estimate, measured):
    assert 0.5 <= estimate / measured <= 2.0, (estimate, measured)


def test_words_for_bytes_and_times():
    assert sizes.format_bytes(179 * 2**30) == "179 GiB"
    assert sizes.format_bytes(0.5 * 2**20) == "0.5 MiB"
    assert sizes.format_bytes(3 * 2**40) == "3 TiB"
    assert sizes.format_seconds(40) == "40 s" and sizes.format_seconds(3 * 3600) == "3 h"
    assert sizes.format_seconds(10 * 86400) == "10 days"
    assert 2**27 < sizes.machine_bytes() < 2**50


def test_a_bound_states_what_the_refused_value_would_take():
    t = bounded(int, minimum=0, maximum=10, unit="turns", memory=lambda v: v * 2**30, what="a mesh of {v:g} turns")
    with pytest.raises(argparse.ArgumentTypeError) as e:
        t("1e9")
    assert str(e.value) == (
        "1e9: 1e+09 turns is above the largest allowed, 10 turns (a mesh of 1e+09 turns would need about 954 PiB)"
    )
    slow = bounded(int, maximum=10, seconds=lambda v: v * 3600.0, what="{v:g} runs")
    with pytest.raises(argparse.ArgumentTypeError, match=r"\(20 runs would take about 20 h\)"):
        slow("20")


def test_a_value_inside_its_bound_is_refused_when_the_machine_has_less(monkeypatch):
    monkeypatch.setattr(sizes, "machine_bytes", lambda: 2**30)
    t = bounded(int, maximum=100, memory=lambda v: v * 2**28, what="{v:g} blocks")
    assert t("4") == 4
    with pytest.raises(argparse.ArgumentTypeError, match=r"5 blocks would need about 1.25 GiB, more than this "):
        t("5")
    with pytest.raises(InputError, match=r"^--x: it would need about 2 GiB, more than this machine's 1 GiB$"):
        sizes.check_fits(2**31, "it", "--x")


def test_sweep_estimate_against_a_small_sweep_and_the_combined_check(monkeypatch):
    from actuator_design import sweep

    tasks = sweep.tasks_from_options("PDMS,NR", "0:400:4", "0:600:10")
    n = sum(len(t["turns"]) * len(t["pressures_Pa"]) for t in tasks)
    sweep.run(tasks[:1], "serial", progress=False)  # imports outside the measurement
    df, peak = _peak(lambda: sweep.run(tasks, "serial", progress=False))
    assert len(df) == n
    _within_2x(sweep.sweep_bytes(n, n // len(tasks)), peak)
    # every list inside its own bound, the product refused with its size
    with pytest.raises(InputError, match=r"^--materials x .* x --pressure-kPa: a sweep of 4.93e\+08 points .* GiB\)"):
        sweep.tasks_from_options("PUR,TPE,NR,PDMS", "0:20000:1", "0:600:10", length_mm="100:200:1")
    monkeypatch.setattr(sizes, "machine_bytes", lambda: 2**20)
    with pytest.raises(InputError, match=r"more than this machine's 1 MiB"):
        sweep.tasks_from_options("PDMS,NR", "0:400:4", "0:600:10")


def test_surface_mesh_estimate_against_a_small_tube(tmp_path):
    from actuator_design import meshes
    from actuator_design.geometry import Design

    d = Design(length_m=0.03, fiber_turns=100, fiber_diameter_m=2e-4)

    def command(out):  # what `hea design mesh --pressure-kPa 100` does
        theta, shape = meshes.bent_by(d, 100e3, None)
        parts = meshes.actuator_meshes(d, theta=theta, shape=shape)
        meshes.check_meshes(d, theta=theta, shape=shape)
        meshes.reload_checks(meshes.export(parts, out))
        return parts

    command(tmp_path / "warm.stl")
    parts, peak = _peak(lambda: command(tmp_path / "m.stl"))
    n = sum(len(m.vertices) for m in parts.values()) + len(meshes.bore_mesh(d).vertices)  # the check's bore
    # the estimate counts the vertices the builders make (trimesh merges the ends' few duplicates)
    assert 0.9 < n / meshes.mesh_vertices(d.length_m, d.fiber_turns, d.cap_length_m) <= 1.0
    _within_2x(meshes.design_mesh_bytes(d), peak)
    with pytest.raises(InputError, match=r"^--turns: .* at most 2.5e\+06 vertices \(they would need about .* GiB\)"):
        meshes.check_mesh_size(Design(length_m=2.0, fiber_turns=20000, fiber_diameter_m=5e-5), "--turns")


def test_fem_mesh_counts_and_estimate_against_a_tiny_run():
    pytest.importorskip("felupe")
    from actuator_design.fem.mesh import FEM_FIXED_BYTES, check_fem_size, fem_bytes, mesh_counts, tube_mesh
    from actuator_design.fem.simulate import simulate
    from actuator_design.geometry import Design

    d = Design(length_m=0.04, fiber_turns=40)
    for element in ("linear", "quadratic"):
        tm = tube_mesh(d, "tiny", element=element)
        pts, cells = mesh_counts(d, "tiny", element)
        assert abs(cells / tm.n_cells - 1) < 0.15 and abs(pts / tm.n_points - 1) < 0.2
    simulate(d, [0.0, 5e3], mesh="tiny")  # the process's first run fills felupe's caches (FEM_FIXED_BYTES)
    _, peak = _peak(lambda: simulate(d, [0.0, 10e3], mesh="tiny", keep_states=True))
    _within_2x(fem_bytes(d, "tiny", "linear", 2) - FEM_FIXED_BYTES, peak)
    with pytest.raises(InputError, match=r"^--mesh: a quadratic mesh of \d+ cells .* at most 30000 cells \(.* GiB\)"):
        check_fem_size(Design(length_m=2.0, fiber_turns=240), "fine", "quadratic", 0, "--mesh")


def test_scenario_log_estimate_against_a_chirp_log():
    from control.scenarios.common import LOG_ROW_BYTES, log_bytes
    from control.scenarios.run import run_scenario

    run_scenario("chirp", duration_s=0.2)
    res, peak = _peak(lambda: run_scenario("chirp", duration_s=2.0))
    assert len(res.log) == 2000 and res.log.memory_usage().sum() < 2000 * LOG_ROW_BYTES
    _within_2x(log_bytes(2.0), peak)


def test_decoded_image_and_render_scene_estimates(tmp_path):
    import cv2

    from vision.imagefile import decoded_bytes, read_image
    from vision.render import Scene, scene_bytes
    from vision.rig import synthetic_rig

    p = tmp_path / "a.png"
    cv2.imwrite(str(p), np.zeros((30, 40, 3), np.uint8))
    assert read_image(p).nbytes == decoded_bytes(40, 30)
    calib = synthetic_rig().calib
    calib.image_size = (80, 60)
    Scene(calib, supersample=1)
    _, peak = _peak(lambda: Scene(calib, supersample=2))
    _within_2x(scene_bytes(80, 60, 2), peak)


def test_design_file_table_estimate_against_written_documents():
    from actuator_design.designfile import design_document, table_bytes
    from actuator_design.geometry import Design
    from hea_core.output import dumps  # what write_design writes

    # without the payload tables (their elastica shapes are the slow part); the estimate counts them apart
    a, b = (len(dumps(design_document(Design(), n_pressures=n, payloads_kg=()))) for n in (11, 61))
    _within_2x(table_bytes(50, n_payloads=0), b - a)


def test_upload_estimate_against_parsing_and_saving_a_batch(tmp_path):
    from hea.app.uploads import Uploads, upload_bytes

    data = bytes(range(256)) * 4096  # 1 MB
    body = json.dumps({"contents": ["data:text/csv;base64," + base64.b64encode(data).decode()], "names": ["x.csv"]})
    up = Uploads(limit_mb=2, root=tmp_path)
    try:

        def serve():
            raw = body.encode()  # the request body
            doc = json.loads(raw)
            return up.save(doc["contents"], doc["names"])

        _, peak = _peak(serve)
    finally:
        up.close()
    _within_2x(upload_bytes(len(data) / 1e6), peak)


def test_a_range_too_long_states_what_its_list_would_take():
    from hea_core.cliargs import VALUE_BYTES, number_list

    values, peak = _peak(lambda: number_list("0:999:1", "--x"))
    _within_2x(len(values) * VALUE_BYTES, peak)
    with pytest.raises(InputError, match=r"^--turns '0:1e9:1': expands to 1000000001 values .* about 29.8 GiB\)"):
        number_list("0:1e9:1", "--turns")
