"""Page actions mapped to library calls: what each page of ``hea app`` asks for, and nothing else.

Every function here calls the library the way the matching CLI command does, and returns what that
command's ``--json`` prints for the same inputs (``tests/app/test_services.py`` checks each against the CLI):

=============================  ===========================================================
function                       CLI
=============================  ===========================================================
:func:`ingest`                 ``hea bench ingest FILES --json`` (and its one-line error)
:func:`list_tests`             ``hea bench list --json``
:func:`show_test`              ``hea bench show TEST --json``
:func:`bench_fits`             ``hea bench fit --json``
:func:`material_comparison`    ``hea report materials`` (``conclusions.json``, ``fits.csv``)
:func:`fit_tensile`            ``hea materials fit FILE --model M --terms N --json``
:func:`run_sweep`              ``hea design sweep`` (the table it writes)
:func:`choose`                 ``hea design choose SWEEP --json`` (``choice``)
:func:`design_json`            the ``design.json`` that ``hea design choose`` writes
:func:`mesh_file`              ``hea design mesh --pressure-kPa P --out F`` (``--mould``)
:func:`simulate`               ``hea control simulate --scenario S --json``
:func:`render_frame`           ``hea vision render --angle-deg A --json``
:func:`calibrate`              ``hea vision calibrate IMAGES --json``
:func:`measure_image`          ``hea vision measure IMAGE --json``
:func:`track_video`            ``hea vision measure VIDEO --json``
=============================  ===========================================================

No physics lives here: numbers come from the library; this module only converts units at the edge,
selects rows and packs results. Functions that take long accept ``progress(fraction, text)``
(``fraction`` None when the library gives no way to know it).
"""

from __future__ import annotations

import io
import math
import os
import tempfile
import threading
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from actuator_design import meshes, sweep
from actuator_design.bending import bending_angle
from actuator_design.designfile import design_document
from actuator_design.geometry import Design
from bench.analysis import summarize_test
from bench.fit import fit_all
from bench.report import comparison
from bench.store import FileResult, IngestReport, Store, expand_paths
from control.scenarios.position import POSITION_DURATION_S, camera_from, switching_controller
from control.scenarios.registry import SCENARIOS
from control.scenarios.run import run_scenario
from elastomers.fitting import fit
from elastomers.library import get_material, load_materials
from hea.app.messages import error_line, one_line  # noqa: F401 - one_line is part of this module's use
from hea_core import paper
from hea_core.cliargs import check_number, number_list
from hea_core.errors import InputError, ParameterError, StoreError
from hea_core.paths import data_path, shared_dir
from vision.calibration import calibrate as _calibrate
from vision.calibration import load_calibration
from vision.measure import draw_overlay, measure
from vision.render import Scene
from vision.rig import synthetic_rig
from vision.video import read_image, track

SRMD_FOLDER = "soft-robotics-materials-database"
MODEL_NAMES = ("neo-hookean", "mooney-rivlin", "yeoh", "ogden", "gent", "arruda-boyce")


def _noop(fraction=None, text=""):
    return None


def records(df: pd.DataFrame) -> list[dict]:
    """Rows as JSON-ready dicts, NaN and missing values as None (as the CLI's ``--json``)."""
    out = []
    for rec in df.to_dict(orient="records"):
        out.append(
            {
                k: (None if v is pd.NA or v is None or (isinstance(v, float) and not math.isfinite(v)) else _plain(v))
                for k, v in rec.items()
            }
        )
    return out


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


# ------------------------------------------------------------------------------------------------ store
def srmd_dir() -> Path | None:
    """The real SRMD tensile files (``../shared/data/soft-robotics-materials-database``), if present."""
    s = shared_dir()
    cand = None if s is None else s / "data" / SRMD_FOLDER
    return cand if cand is not None and cand.is_dir() else None


def bundled_inputs() -> list[Path]:
    """What a new store is filled with: the bundled (synthetic) bench set and the real SRMD files."""
    inputs = [data_path("bench")]
    srmd = srmd_dir()
    if srmd is not None:
        inputs.append(srmd)
    return inputs


def create_store(db) -> dict:
    """Create ``db`` filled with :func:`bundled_inputs`; returns the ingest report (``hea bench ingest --json``).

    Built in a temporary file beside ``db`` and renamed when complete, so an interrupted first start
    leaves no half-filled store behind.
    """
    db = Path(db)
    if db.exists():
        raise InputError("the store exists already; not overwriting it", file=db)
    db.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=db.parent, prefix=f".{db.name}.", suffix=".new")
    os.close(fd)
    tmp = Path(tmp)
    tmp.unlink()  # Store creates its own file
    try:
        with Store(tmp) as st:
            rep = st.ingest(bundled_inputs())
        if rep.rejected:
            first = rep.rejected[0]
            raise StoreError(f"bundled file rejected: {first.problems[0]}")
        os.replace(tmp, db)
    finally:
        for p in (tmp, Path(f"{tmp}-wal"), Path(f"{tmp}-shm")):
            if p.exists():
                p.unlink()
    return rep.to_dict()


def store_counts(db) -> dict:
    """Number of tests per kind in the store (for page headers)."""
    with Store(db, create=False) as st:
        t = st.tests()
    return {k: int((t["kind"] == k).sum()) for k in ("force", "bending", "tensile")}


def store_fingerprint(db) -> tuple:
    """What identifies the store's content: the sha256 of every ingested source file, in order."""
    with Store(db, create=False) as st:
        return tuple(st.sources()["sha256"])


def _ingest_message(rep: IngestReport) -> str | None:
    """The one line ``hea bench ingest`` prints when files are rejected (None when none is)."""
    if not rep.rejected:
        return None
    first = rep.rejected[0]
    more = len(first.problems) - 1
    exc = InputError(
        f"{len(rep.rejected)} of {len(rep.files)} files rejected, nothing stored from them; "
        f"first: {first.problems[0]}" + (f" (and {more} more problems in that file)" if more else "")
    )
    return error_line(exc)


def _strip(obj, prefix: str):
    if not prefix:
        return obj
    if isinstance(obj, str):
        return obj.replace(prefix, "")
    if isinstance(obj, dict):
        return {k: _strip(v, prefix) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_strip(v, prefix) for v in obj]
    return obj


def ingest(db, paths, display_root=None, source_names=None, progress=_noop) -> dict:
    """Validate and store files (each in its own transaction, as ``hea bench ingest``).

    Returns ``{"report": <hea bench ingest --json>, "message": <the CLI's one-line error or None>}``; with
    ``display_root`` (the upload folder) the file names are shown as the user named them, without it.
    ``source_names`` (``{path: the user's file name}``, :attr:`hea.app.uploads.Batch.source_names`) is what
    the store records as each file's source instead of the upload's temporary path.
    """
    items = expand_paths([Path(p) for p in paths])
    results: list[FileResult] = []
    with Store(db) as st:
        for i, it in enumerate(items):
            progress(i / max(len(items), 1), f"file {i + 1} of {len(items)}")
            if isinstance(it, FileResult):
                results.append(it)
            else:
                results += st.ingest([it], source_names=source_names).files
    rep = IngestReport(results)
    prefix = "" if display_root is None else str(Path(display_root)) + os.sep
    return {"report": _strip(rep.to_dict(), prefix), "message": _strip(_ingest_message(rep), prefix)}


TEST_COLUMNS = ["test_id", "kind", "material", "fiber_turns", "n_points", "synthetic", "source"]


def list_tests(db, kind: str | None = None) -> dict:
    """``hea bench list --json``: ``{"db", "tests": [...]}``."""
    with Store(db, create=False) as st:
        df = st.tests(kind=kind)
    return {"db": str(db), "tests": records(df[TEST_COLUMNS])}


def show_test(db, test_id: str) -> tuple[dict, pd.DataFrame]:
    """``hea bench show TEST --json`` and the test's points (SI) for its curves."""
    with Store(db, create=False) as st:
        rec = st.test(test_id)
        if rec["kind"] == "tensile":
            pts = st.material_points(test_id)
            summary = {
                "n_points": len(pts),
                "max_strain": float(pts["strain"].max()),
                "max_stress_Pa": float(pts["stress_Pa"].max()),
            }
            steps = None
        else:
            pts = st.points(test_id=test_id)
            summary, steps = summarize_test(pts, rec)
    one = records(pd.DataFrame([{k: v for k, v in rec.items() if k != "meta"}]))[0] | {"meta": rec.get("meta")}
    doc = {"test": one, "summary": summary}
    if steps is not None:
        doc["steps"] = records(steps)
    return doc, pts


def bench_fits(db, material: str | None = None) -> dict:
    """``hea bench fit --json``: ``{"fits": [...]}`` (cached in the store after the first fit)."""
    with Store(db, create=False) as st:
        df = fit_all(st, material=material)
    return {"fits": records(df)}


# -------------------------------------------------------------------------------------------- materials
_CMP_LOCK = threading.Lock()
_CMP_CACHE: dict = {}


def material_comparison(db, progress=_noop):
    """:func:`bench.report.comparison` of the store (the numbers of ``hea report materials``).

    Kept in memory per store content (its sources' sha256), so a second visit is instant.
    """
    with Store(db, create=False) as st:
        key = (str(Path(db).resolve()), tuple(st.sources()["sha256"]))
        with _CMP_LOCK:
            hit = _CMP_CACHE.get(key)
        if hit is not None:
            return hit
        progress(None, "fitting the actuator model to every group of tests and analysing each test")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = comparison(st)
    with _CMP_LOCK:
        _CMP_CACHE.clear()
        _CMP_CACHE[key] = res
    return res


def shore_estimates() -> pd.DataFrame:
    """The materials library (``hea materials list``)."""
    return load_materials()


def tensile_tests(db) -> list[dict]:
    """The tensile tests in the store: test_id, material, n_points, source."""
    with Store(db, create=False) as st:
        t = st.tests(kind="tensile")
    return records(t[["test_id", "material", "n_points", "source"]])


def tensile_data(db, test_id: str) -> pd.DataFrame:
    """A stored tensile test as the tidy frame ``elastomers.fitting.fit`` takes (uniaxial, SI)."""
    with Store(db, create=False) as st:
        rec = st.test(test_id)
        if rec["kind"] != "tensile":
            raise InputError(f"test {test_id!r} is a {rec['kind']} test, not a tensile test", column="test_id")
        pts = st.material_points(test_id)
    df = pd.DataFrame({"mode": "uniaxial", "strain": pts["strain"], "nominal_stress_Pa": pts["stress_Pa"]})
    df.attrs.update({"material": rec["material"], "source_file": rec["source"]})
    return df


def fit_tensile(db, test_id: str, model="ogden", terms=3, residual="relative", progress=_noop) -> dict:
    """Fit a hyperelastic model to a stored tensile test (``hea materials fit FILE --json``).

    Returns ``{"fit": <the CLI's JSON>, "model_json": <what --save writes>, "stability": ..., "data": frame,
    "curve": frame, "residuals": frame}``; curves and residuals are the fitted model evaluated by the
    library at the data's stretches.
    """
    if model not in MODEL_NAMES:
        raise InputError(f"unknown model {model!r}; expected one of {', '.join(MODEL_NAMES)}", column="model")
    try:
        terms = int(terms)
    except (TypeError, ValueError):
        raise ParameterError("terms", terms, "an integer 1..6") from None
    data = tensile_data(db, test_id)
    progress(None, f"fitting {model}")
    res = fit(data, model=model, terms=terms, residual=residual)
    lam = 1.0 + data["strain"].to_numpy(float)
    P = data["nominal_stress_Pa"].to_numpy(float)
    grid = np.linspace(min(1.0, lam.min()), lam.max(), 300)
    Pm = res.model.nominal_stress(lam, "uniaxial")
    floor = 0.01 * np.max(np.abs(P))
    return {
        "fit": res.to_dict(),
        "model_json": res.model.to_dict(),
        "stability": res.stability.to_dict(),
        "data": pd.DataFrame({"stretch": lam, "nominal_stress_Pa": P}),
        "curve": pd.DataFrame({"stretch": grid, "nominal_stress_Pa": res.model.nominal_stress(grid, "uniaxial")}),
        "residuals": pd.DataFrame(
            {
                "stretch": lam,
                "residual_Pa": Pm - P,
                # the fit's own relative residual (elastomers.fitting: floor 1 % of the largest stress)
                "relative_residual": (Pm - P) / np.maximum(np.abs(P), floor),
            }
        ),
    }


# ----------------------------------------------------------------------------------------------- design
def material_names() -> list[str]:
    return list(load_materials()["name"])


def run_sweep(
    materials,
    turns="0:400:20",
    pressure_kPa="0:600:10",
    r_in_mm="5",
    wall_mm="3",
    length_mm="170",
    winding_stiffening=False,
    progress=_noop,
) -> pd.DataFrame:
    """``hea design sweep`` with the same range syntax; one task at a time so progress can be shown.

    Tasks are independent pure functions (``actuator_design.sweep``), so running them one by one gives
    the rows, in the same order, that the CLI's process pool gives.
    """
    materials = [m.strip() for m in (materials.split(",") if isinstance(materials, str) else materials) if m.strip()]
    for m in materials:
        get_material(m)
    t = number_list(turns, "--turns", None, minimum=0, integer=True)
    p = np.asarray(number_list(pressure_kPa, "--pressure-kPa", "kPa", minimum=0.0)) * 1e3
    tasks = sweep.make_tasks(
        materials,
        t,
        p,
        r_in_m=[x * 1e-3 for x in number_list(r_in_mm, "--r-in-mm", "mm", above=0.0)],
        wall_thickness_m=[x * 1e-3 for x in number_list(wall_mm, "--wall-mm", "mm", above=0.0)],
        length_m=[x * 1e-3 for x in number_list(length_mm, "--length-mm", "mm", above=0.0)],
        winding_stiffening=bool(winding_stiffening),
    )
    frames = []
    for i, task in enumerate(tasks):
        progress(i / len(tasks), f"group {i + 1} of {len(tasks)}: {task['material']}")
        frames.append(sweep.run([task], "serial"))
    progress(1.0, f"{len(tasks)} groups")
    return pd.concat(frames, ignore_index=True)


def choose(df: pd.DataFrame, operating_pressure_kPa=200.0, payload_g=30.0, rule="max-angle") -> tuple:
    """``hea design choose``: the per-design summary (Pareto front) and the choice dict of its ``--json``."""
    op = _positive(operating_pressure_kPa, "--operating-pressure-kPa")
    pay = _nonnegative(payload_g, "--payload-g")
    check_number(op, "--operating-pressure-kPa", "kPa", above=0.0)
    check_number(pay, "--payload-g", "g", minimum=0.0)
    summary = sweep.summarise(df, op * 1e3, pay * 1e-3)
    choice = dict(sweep.choose(summary, rule))
    choice.update({"sweep": "hea app", "operating_pressure_Pa": op * 1e3, "required_payload_kg": pay * 1e-3})
    return summary, choice


def chosen_design(choice: dict) -> Design:
    """The :class:`Design` of a choice, built as ``hea design choose`` builds it."""
    return Design(
        length_m=float(choice["length_m"]),
        r_out_m=float(choice["r_out_m"]),
        r_in_m=float(choice["r_in_m"]),
        fiber_turns=int(choice["fiber_turns"]),
        material=str(choice["material"]),
        winding_stiffening=bool(choice["winding_stiffening"]),
    )


def design_curves(df: pd.DataFrame, choice: dict) -> pd.DataFrame:
    """The swept rows of the chosen design (angle and blocked force against pressure)."""
    sel = np.ones(len(df), dtype=bool)
    for k in sweep.DESIGN_KEYS:
        v = choice[k]
        col = df[k].to_numpy()
        sel &= (col == v) if isinstance(v, (str, bool, np.bool_)) else np.isclose(col.astype(float), float(v))
    return df[sel].sort_values("pressure_Pa").reset_index(drop=True)


def design_json(choice: dict, n_pressures=61, progress=_noop) -> dict:
    """The ``design.json`` document ``hea design choose`` writes for this choice."""
    progress(None, "bending, force and volume tables; payload tables from the elastica")
    return design_document(
        chosen_design(choice),
        operating_pressure_Pa=float(choice["operating_pressure_Pa"]),
        choice=choice,
        n_pressures=int(n_pressures),
    )


def write_design_json(doc: dict, path) -> Path:
    """Write a design document atomically (the same bytes as ``hea design choose --out``)."""
    from hea_core.atomic import write_text
    from hea_core.output import dumps

    return write_text(Path(path), dumps(doc) + "\n")


#: mesh resolution of the 3-D view (the downloads use the library's defaults, as ``hea design mesh``)
VIEW_SIDES, VIEW_HELIX = 32, (8, 4)


def mesh_view(design: Design, pressure_Pa: float) -> dict:
    """The bent actuator at ``pressure_Pa`` for the 3-D view: parts as (vertices in mm, faces), angle."""
    p = float(pressure_Pa)
    theta = float(bending_angle(design, p)) if p > 0 else 0.0
    parts = {
        "tube": meshes.tube_mesh(design, sides=VIEW_SIDES),
        "hoop fiber": meshes.helix_mesh(design, per_turn=VIEW_HELIX[0], sides=VIEW_HELIX[1]),
        "strain-limiting fiber": meshes.layer_mesh(design, sides=6),
    }
    parts = {k: v for k, v in parts.items() if v is not None}
    if theta != 0.0:
        parts = {k: meshes.bend(v, design, theta=theta) for k, v in parts.items()}
    return {
        "angle_rad": theta,
        "parts": {k: (np.asarray(m.vertices) * 1e3, np.asarray(m.faces)) for k, m in parts.items()},
    }


def mesh_file(design: Design, fmt: str, pressure_Pa: float | None = None, mould: bool = False) -> tuple[str, bytes]:
    """``hea design mesh [--pressure-kPa P] [--mould] --out actuator.<fmt>`` as one download.

    Without ``mould``: the actuator (straight, or bent to the free shape at ``pressure_Pa``): a GLB scene of
    named parts, or for STL/OBJ/PLY (one body a file, :func:`actuator_design.meshes.export`) a zip of the
    files the CLI writes. With ``mould``: a zip of the two mould halves and the core, each a ``<fmt>`` file.
    """
    fmt = fmt.lower().lstrip(".")
    if fmt not in meshes.EXPORT_TYPES:
        raise InputError(f"unknown mesh format {fmt!r}; expected one of {', '.join(meshes.EXPORT_TYPES)}")
    with tempfile.TemporaryDirectory(prefix="hea-app-mesh-") as tmp:
        tmp = Path(tmp)
        if mould:
            written = []
            for name, m in meshes.mould_meshes(design).items():
                written += meshes.export({name: m}, tmp / f"actuator_{name}.{fmt}")
            return "actuator_mould.zip", _zip(written)
        theta = None
        if pressure_Pa is not None and pressure_Pa > 0:
            theta = bending_angle(design, float(pressure_Pa))
        written = meshes.export(meshes.actuator_meshes(design, theta=theta), tmp / f"actuator.{fmt}")
        if len(written) == 1:
            return written[0].name, written[0].read_bytes()
        return f"actuator_{fmt}.zip", _zip(written)


def _zip(paths) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for p in paths:
            z.write(p, Path(p).name)
    return buf.getvalue()


def _positive(v, name):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(name, v, "a number > 0") from None
    if not (math.isfinite(x) and x > 0):
        raise ParameterError(name, v, "a number > 0")
    return x


def _nonnegative(v, name):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(name, v, "a number >= 0") from None
    if not (math.isfinite(x) and x >= 0):
        raise ParameterError(name, v, "a number >= 0")
    return x


# ------------------------------------------------------------------------------------------------ drive
@dataclass(frozen=True)
class Option:
    """A scenario option the Drive page lets a user edit: the keyword of :func:`run_scenario`, its label
    and unit (shown as "label (unit)"), default, kind ("float", "int", "bool", "choice") and bounds
    (``low``/``high`` inclusive, ``above``: strictly greater); ``choices`` for a choice."""

    key: str
    label: str
    unit: str = ""
    default: object = None
    kind: str = "float"
    low: float | None = None
    high: float | None = None
    above: float | None = None
    choices: tuple = ()
    blank: str = ""  # what an empty field means, when it may be empty

    def expected(self) -> str:
        u = f" {self.unit}" if self.unit else ""
        what = "an integer" if self.kind == "int" else "a number"
        if self.above is not None and self.high is not None:
            rng = f" > {self.above:g} and <= {self.high:g}{u}"
        elif self.above is not None:
            rng = f" > {self.above:g}{u}"
        elif self.low is not None and self.high is not None:
            rng = f" {self.low:g}..{self.high:g}{u}"
        elif self.low is not None:
            rng = f" >= {self.low:g}{u}"
        else:
            rng = u
        return what + rng + (f" (or blank: {self.blank})" if self.blank else "")


#: runs of one statistics request from the page. Measured (compiled loop, 8 s per run, paper actuator, load
#: 4 on 2 cores): the default 50 runs 0.24 s, 200 runs 0.91 s, 1000 runs 2.5 s; so the page answers in seconds
MAX_REPEATS = 1000
#: and at most this simulated time over all runs (repeats x simulated time per run), the same bound in time
MAX_REPEATS_SIMULATED_S = MAX_REPEATS * POSITION_DURATION_S
#: the default of the page's statistics: the library's minimum for findings (control.statistics.repeats)
DEFAULT_REPEATS = 50

_SWITCHING = [
    Option("schedule", "valve modulation schedule", "", "block", "choice", choices=("block", "spread", "pwm")),
    Option("duty", "commanded fraction of each 100 ms period", "fraction", 0.2, above=0.0, high=1.0),
    Option("pwm_period_ms", "PWM carrier period (pwm only)", "ms", 25.0, above=0.0, high=100.0),
    Option("threshold_mm", "switching dead band", "mm", 0.5, low=0.0, high=50.0),
    Option("noise_mm", "camera noise, Gaussian RMS at the tip", "mm", 0.1, low=0.0, high=10.0),
    Option("fps", "camera frame rate", "frames/s", 30.0, above=0.0, high=1000.0),
    Option("latency_ms", "image processing latency", "ms", 40.0, low=0.0, high=1000.0),
]

#: options of each scenario that the page lets a user edit
SCENARIO_OPTIONS: dict[str, list[Option]] = {
    "chirp": [
        Option("tol_kPa", "controller tolerance", "kPa", 10.0, above=0.0),
        Option("ideal_valves", "ideal valves (no armature delay)", "", False, "bool"),
        Option("controller_model", "controller's actuator model", "", "linear", "choice", choices=("linear", "design")),
    ],
    "chirp-mismatch": [],
    "position": [
        Option(
            "repeats",
            "runs over random targets and seeds",
            "",
            DEFAULT_REPEATS,
            "int",
            low=1,
            high=MAX_REPEATS,
            blank="the two fixed targets, one run each",
        ),
        Option("seed", "seed of the targets and the camera noise", "", 0, "int", low=0),
        *_SWITCHING,
        Option("payload_kg", "tip payload", "kg", 0.0, low=0.0),
    ],
    "loaded": [*_SWITCHING, Option("payload_kg", "tip payload", "kg", paper.LOADED_PAYLOAD_KG, low=0.0)],
    "hysteresis": [Option("hold_s", "hold per pressure level", "s", None, above=0.0, blank="duration / levels")],
    "cascade": [
        Option("kp_Pa_per_mm", "PI proportional gain", "Pa/mm", 500.0, low=0.0),
        Option("ki_Pa_per_mm_s", "PI integral gain", "Pa/(mm s)", 2500.0, low=0.0),
    ],
    "fusion": [Option("noise_mm", "camera noise (1 sigma)", "mm", 0.2, low=0.0)],
}


#: the library's parameter names -> the page's fields
_PAGE_NAMES = {
    "pwm_period_s": "pwm_period_ms",
    "threshold_m": "threshold_mm",
    "latency_s": "latency_ms",
    "noise_m": "noise_mm",
}


def _option_value(opt: Option, v):
    """A field's value as the option's type, inside its bounds (ParameterError naming the option)."""
    if opt.kind == "bool":
        return bool(v)
    if opt.kind == "choice":
        if str(v) not in opt.choices:
            raise ParameterError(opt.key, v, "one of " + ", ".join(opt.choices))
        return str(v)
    text = v.strip() if isinstance(v, str) else v
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise ParameterError(opt.key, v, opt.expected()) from None
    if not math.isfinite(x):
        raise ParameterError(opt.key, v, opt.expected())
    if opt.kind == "int":
        if x != int(x):
            raise ParameterError(opt.key, v, opt.expected())
        x = int(x)
    if (
        (opt.low is not None and x < opt.low)
        or (opt.high is not None and x > opt.high)
        or (opt.above is not None and not x > opt.above)
    ):
        raise ParameterError(opt.key, v, opt.expected())
    return x


def scenario_options(name: str, values: dict, duration_s=None) -> dict:
    """Keyword options of :func:`control.scenarios.run.run_scenario` from the page's fields (unit-named).

    Values are checked against each option's bounds, then the switching controller and the camera are
    built by the library (:func:`control.scenarios.position.switching_controller`, :func:`camera_from`) so that a
    schedule the valves cannot follow is refused here, before a run; options equal to the library's
    defaults are left out (the document then equals the CLI's without them). ``repeats`` times the
    simulated time per run is bounded by :data:`MAX_REPEATS_SIMULATED_S`.
    """
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}", column="scenario")
    out, given = {}, {}
    for opt in SCENARIO_OPTIONS[name]:
        v = values.get(opt.key, opt.default)
        if v is None or (isinstance(v, str) and not v.strip()):
            if opt.blank or opt.default is None:
                continue
            raise ParameterError(opt.key, v, opt.expected())
        v = _option_value(opt, v)
        given[opt.key] = v
        if v != opt.default or opt.key == "repeats":
            out[opt.key] = v
    if name in ("position", "loaded"):
        g = {o.key: given.get(o.key, o.default) for o in _SWITCHING}
        try:
            switching_controller(g["threshold_mm"], g["schedule"], g["duty"], pwm_period_ms=g["pwm_period_ms"])
            camera_from(g["noise_mm"], g["fps"], g["latency_ms"])
        except ParameterError as exc:
            # the library speaks SI; name the page's field and the value typed there
            key = _PAGE_NAMES.get(exc.name, exc.name)
            raise ParameterError(key, g.get(key, exc.value), exc.expected) from None
    if "repeats" in out:
        per_run = _seconds(duration_s) or POSITION_DURATION_S
        total = out["repeats"] * per_run
        if total > MAX_REPEATS_SIMULATED_S:
            raise ParameterError(
                "repeats",
                out["repeats"],
                f"repeats x simulated time per run <= {MAX_REPEATS_SIMULATED_S:g} s on this page "
                f"({out['repeats']} x {per_run:g} s = {total:g} s; the CLI has no such bound: "
                f"hea control simulate --scenario position --repeats N)",
            )
    return out


def _seconds(duration_s):
    if duration_s in ("", None):
        return None
    try:
        x = float(duration_s)
    except (TypeError, ValueError):
        raise ParameterError("duration_s", duration_s, "a number of seconds") from None
    if not math.isfinite(x):
        raise ParameterError("duration_s", duration_s, "a finite number of seconds")
    return x


def simulate(name: str, design=None, duration_s=None, options=None, progress=_noop) -> tuple[dict, object]:
    """``hea control simulate --scenario NAME [--design F] [--duration-s D] --json``: (document, result).

    ``options`` are the scenario's keyword options (:data:`SCENARIO_OPTIONS`), beyond the CLI's; without
    them the document equals the CLI's (timings ``sim_wall_s``/``realtime_factor`` aside, which vary).
    """
    duration_s = _seconds(duration_s)
    options = options or {}
    reps = options.get("repeats")
    progress(None, f"simulating {name}" + (f": {reps} runs" if reps else ""))
    res = run_scenario(name, design=design, duration_s=duration_s, **options)
    return res.document(), res


# ----------------------------------------------------------------------------------------------- vision
def rig():
    """The documented synthetic rig (vision.rig): camera, board pose, actuator placement."""
    return synthetic_rig()


_SCENES: dict = {}
_SCENE_LOCK = threading.Lock()


def rig_scene(supersample: int = 3) -> Scene:
    """The rig camera's :class:`vision.render.Scene` (its ray map: seconds to build, then reused; a render
    changes nothing in it)."""
    with _SCENE_LOCK:
        sc = _SCENES.get(int(supersample))
        if sc is None:
            sc = _SCENES[int(supersample)] = Scene(rig().calib, int(supersample))
    return sc


def render_frame(angle_deg: float, seed: int = 0, supersample: int = 3) -> tuple[np.ndarray, dict]:
    """``hea vision render --angle-deg A [--seed S] --json`` on the synthetic rig: (BGR image, truth)."""
    try:
        a = float(angle_deg)
    except (TypeError, ValueError):
        raise ParameterError("angle_deg", angle_deg, "a number of degrees") from None
    if not math.isfinite(a):
        raise ParameterError("angle_deg", angle_deg, "a finite number of degrees")
    r = rig()
    opts = dict(blur_px=0.8, noise_dn=2.0, jpeg_quality=92, seed=int(seed), color_bgr=r.color_bgr)
    scene = rig_scene(supersample)
    P, T = r.arc_centreline(np.radians(a))
    img, truth = scene.render(P, r.radius_mm, tangents=T, **opts)
    truth.update(
        {
            "generator": "hea vision render (vision.render, ray-cast)",
            "seed": int(seed),
            "options": {k: v for k, v in opts.items() if k != "color_bgr"},
        }
    )
    return img, truth


def calibrate(paths, pattern=(9, 6), square_mm=25.0, display_root=None, progress=_noop):
    """``hea vision calibrate IMAGES --pattern CxR --square-mm S``: the :class:`Calibration`."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no chessboard images uploaded", column="images")
    progress(None, f"finding corners in {len(paths)} images and calibrating")
    calib = _calibrate(paths, tuple(int(v) for v in pattern), float(square_mm))
    if display_root is not None:
        prefix = str(Path(display_root)) + os.sep
        calib.views = _strip(calib.views, prefix)
        calib.reference = _strip(calib.reference, prefix)
    return calib


def calibration_from_file(path):
    """A calibration JSON file (``hea vision calibrate --out``), validated."""
    return load_calibration(path)


def measure_image(image, calib, base_mm, axis_deg, plane_offset_mm, length_mm=170.0, radius_mm=8.0, where="image"):
    """``hea vision measure IMAGE --json`` for an image (path or BGR array): (Measurement, overlay image)."""
    img = read_image(image) if isinstance(image, (str, Path)) else image
    m = measure(
        img,
        calib,
        tuple(base_mm),
        float(axis_deg),
        float(plane_offset_mm),
        float(length_mm),
        float(radius_mm),
        color=None,
        background=None,
        where=str(where),
    )
    return m, draw_overlay(img, m, calib, float(plane_offset_mm))


def track_video(
    path, calib, base_mm, axis_deg, plane_offset_mm, length_mm=170.0, radius_mm=8.0, fps=30.0, progress=_noop
):
    """``hea vision measure VIDEO --json``: (per-frame records as the CLI prints them, track frame, stats,
    overlay of the first frame)."""
    from vision.video import frames

    def on_frame(done, total):
        progress(None if not total else done / total, f"frame {done}" + (f" of {total}" if total else ""))

    df, ms, stats = track(
        path,
        calib,
        tuple(base_mm),
        float(axis_deg),
        float(plane_offset_mm),
        float(length_mm),
        float(radius_mm),
        fps=float(fps),
        progress=False,
        on_frame=on_frame,
    )
    doc = [{"frame": int(r.frame), "time_s": float(r.time_s), **m.to_dict()} for r, m in zip(df.itertuples(), ms)]
    overlay = None
    if ms:
        for _, _, img, _ in frames(path, float(fps)):
            if img is not None:
                overlay = draw_overlay(img, ms[0], calib, float(plane_offset_mm))
            break
    return doc, df, stats, overlay


def parse_pair(text, name) -> tuple[float, float]:
    """``"70,50"`` -> (70.0, 50.0), as the CLI's ``--base-mm``."""
    try:
        a, b = (float(v) for v in str(text).replace("x", ",").split(","))
    except ValueError:
        raise ParameterError(name, text, "two numbers, e.g. 9x6 or 70,50") from None
    return a, b


def is_input_error(exc: BaseException) -> bool:
    return isinstance(exc, InputError)
