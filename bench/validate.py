"""Validate a bench file and turn it into tests in SI, reporting every problem with file:row at once.

Checks (each problem names the file and the 1-based row, and the column where there is one):

- missing or unknown columns, unknown units, a column map naming a column the file lacks;
- values that are not numbers, NaN or inf;
- pressure outside the declared range; a pressure not within the tolerance of a step of the declared
  pattern (``steps: {start, stop, step, unit}``; when none is declared, the pattern found in the test's
  plateaus by :func:`bench.protocol.infer_step_pattern`, said in a warning); within one repeat and
  direction, steps must rise (load) or fall (unload) one step at a time, and a step that reappears after
  another is a duplicate step;
- negative force beyond the load cell's noise (``force < -3 * load_cell_noise_N``), over-range force
  (``|force| > load_cell_capacity_N``, the paper's 10 N cell);
- a tip transition no constant-curvature arc of the actuator's length can reach (via
  ``actuator_design.kinematics.angle_from_tip``);
- mismatched metadata (header vs sidecar, or a per-row material/fiber_turns/sample_id vs the metadata);
- a material that is not in the materials library (``elastomers.library``), named where it was given:
  the row and column, or the header or sidecar line.

Defaults (the paper's tube geometry, load cell and a straight tube for force tests; see
:data:`bench.metadata.DEFAULTS`) are stated in each test's ``warnings`` with their values, never silent.

Direction and repeat, when the file has no such columns (LabVIEW logs only channels), are inferred from
the step sequence: a rise in step is loading, a fall is unloading, and each new rise after a fall starts
the next repeat.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from actuator_design.kinematics import UnreachableTip, angle_from_tip
from bench import metadata as md
from bench.columns import PLAIN, ColumnSpec, parse_column
from bench.protocol import infer_step_pattern
from bench.readers import RawFile, read_raw
from elastomers.library import get_material, material_names
from hea_core.errors import HEAWarning, InputError, Problem, ValidationError
from hea_core.units import FACTORS

#: force below -NOISE_SIGMAS * noise is not noise (a load cell mounted or zeroed wrongly)
NOISE_SIGMAS = 3.0
_DIRECTIONS = {
    "load": "load",
    "loading": "load",
    "up": "load",
    "unload": "unload",
    "unloading": "unload",
    "down": "unload",
}


@dataclass
class TestData:
    """One validated test: SI points and its metadata.

    ``points`` columns: ``row`` (1-based location in the file), ``seq`` (order), ``pressure_Pa``,
    ``step`` (0-based index in the declared pattern), ``nominal_Pa``, ``direction`` (load/unload),
    ``repeat`` (int), and the measured ``force_N`` or ``angle_rad`` (bending tests also keep
    ``tip_x_m``, ``tip_y_m`` when the tip was measured), ``time_s`` when logged. ``warnings``: what was
    assumed rather than read (defaults, an inferred step pattern), in words.
    """

    test_id: str
    kind: str  # "force" or "bending"
    meta: dict
    points: pd.DataFrame
    warnings: list[str] = field(default_factory=list)


#: version of the source key (bump if what it covers changes)
SOURCE_KEY = b"hea-bench-source/2 data+sidecar"


def source_key(data_sha256: str, sidecar_bytes: bytes | None) -> str:
    """What the store de-duplicates on: the data file's sha256 alone when its metadata is in the file
    (its header), else the sha256 of the data file's and the sidecar's sha256 together, so the same data
    with other metadata (another material, another test id) is another source, not a duplicate."""
    if sidecar_bytes is None:
        return data_sha256
    side = hashlib.sha256(sidecar_bytes).hexdigest()
    return hashlib.sha256(SOURCE_KEY + b"\n" + data_sha256.encode() + b"\n" + side.encode()).hexdigest()


def load_file(path, sidecar: dict | None = None) -> tuple[RawFile, list[TestData]]:
    """Read, validate and convert one bench file; raise :class:`ValidationError` with all problems.

    ``sidecar`` overrides the sidecar file lookup (raw key/value metadata). What was assumed (defaults,
    an inferred step pattern) is issued as :class:`hea_core.errors.HEAWarning` and kept in each test's
    ``warnings``. ``raw.sha256`` is the source key of :func:`source_key`.
    """
    path = Path(path)
    problems: list[Problem] = []
    side_path = md.sidecar_path(path)
    side_raw = sidecar if sidecar is not None else (md.read_sidecar(side_path) if side_path else {})
    side_meta, p = md.normalise(side_raw, "sidecar", path)
    problems += p
    raw = read_raw(path, tdms_group=side_meta.get("tdms_group"))
    head_meta, p = md.normalise(raw.header, "header", path)
    problems += p
    meta, p = md.merge(head_meta, side_meta, path, side_path or "sidecar")
    problems += p
    if sidecar is not None:
        side_bytes = json.dumps(sidecar, sort_keys=True, default=str).encode()
    else:
        side_bytes = side_path.read_bytes() if side_path else None
    raw.sha256 = source_key(raw.data_sha256, side_bytes)
    meta["data_sha256"] = raw.data_sha256
    if side_path is not None and sidecar is None:
        meta["sidecar"] = side_path.name
        meta["sidecar_sha256"] = hashlib.sha256(side_bytes).hexdigest()
    # where each metadata key was given (file, line), for problems about a value
    origins = {k: (path, raw.header_rows.get(k)) for k in raw.header}
    if sidecar is None and side_path is not None:
        rows = md.sidecar_key_rows(side_path)
        origins.update({k: (side_path, rows.get(k)) for k in side_raw})
    elif sidecar is not None:
        origins.update(dict.fromkeys(sidecar, (path, None)))
    meta = md.with_defaults(meta)
    problems += md.check_ranges(meta, path)
    tests = _to_tests(raw, meta, problems, origins)
    if problems:
        for q in problems:
            q.file = None if q.file is None else str(q.file)
        problems.sort(key=lambda q: -1 if q.row is None else q.row)
        raise ValidationError(problems, file=path)
    for w in dict.fromkeys(w for t in tests for w in t.warnings):
        warnings.warn(f"{path}: {w}", HEAWarning, stacklevel=2)
    return raw, tests


def _to_tests(raw: RawFile, meta: dict, problems: list[Problem], origins: dict | None = None) -> list[TestData]:
    file = raw.path
    hrow = raw.header_row
    cmap = meta.get("column_map") or {}
    for src in cmap:
        if src not in raw.columns and src != "X_Value":
            problems.append(Problem(f"column_map names {src!r}, which the file does not have", file, hrow))
    specs: dict[str, ColumnSpec] = {}
    for header in raw.columns:
        spec = parse_column(header, cmap)
        if spec is None:
            continue
        if isinstance(spec, str):
            problems.append(Problem(spec, file, hrow, header))
            continue
        if spec.quantity in specs:
            problems.append(
                Problem(
                    f"two columns give {spec.quantity}: {specs[spec.quantity].source!r} and {header!r}",
                    file,
                    hrow,
                    header,
                )
            )
            continue
        specs[spec.quantity] = spec
    if "pressure" not in specs:
        problems.append(Problem("missing column pressure_<unit> (e.g. pressure_kPa)", file, hrow))
    measured = [q for q in ("force", "angle", "tip_x", "tip_y", "tip_dx", "tip_dy") if q in specs]
    for a, b in (("tip_x", "tip_y"), ("tip_dx", "tip_dy")):
        if (a in specs) != (b in specs):
            problems.append(Problem(f"column {a}_<unit> needs {b}_<unit> too (and back)", file, hrow))
    groups = [
        g for g in (("force",), ("angle",), ("tip_x", "tip_y"), ("tip_dx", "tip_dy")) if all(q in specs for q in g)
    ]
    if not measured:
        problems.append(
            Problem(
                "missing a measured column: force_<unit>, angle_<unit>, "
                "tip_x_<unit>/tip_y_<unit> or tip_dx_<unit>/tip_dy_<unit>",
                file,
                hrow,
            )
        )
    elif len(groups) > 1:
        problems.append(
            Problem(
                "a file measures either force or bending (one of force, angle, tip, "
                "tip transition), found " + ", ".join(g[0] for g in groups),
                file,
                hrow,
            )
        )
    if problems and ("pressure" not in specs or not groups or len(groups) > 1):
        return []

    rows = np.asarray(raw.rows)
    n = len(rows)
    values: dict[str, np.ndarray] = {}
    for q, spec in specs.items():
        col = raw.columns[spec.source]
        if q in PLAIN and q not in ("repeat", "fiber_turns", "direction"):
            values[q] = np.array([str(v) for v in col], dtype=object)
            continue
        if q == "direction":
            values[q] = _directions(col, file, rows, spec.source, problems)
            continue
        arr = _numbers(col, file, rows, spec.source, problems)
        if q in ("repeat", "fiber_turns"):
            bad = np.isfinite(arr) & ((arr != np.round(arr)) | (arr < 0))
            for i in np.flatnonzero(bad):
                problems.append(
                    Problem(f"{q} {arr[i]:g} is not a non-negative integer", file, int(rows[i]), spec.source)
                )
            values[q] = arr
        else:
            values[q] = arr * spec.factor

    test_ids = values.get("test_id")
    if test_ids is None:
        tid = meta.get("test_id") or raw.path.stem
        test_ids = np.array([tid] * n, dtype=object)
    elif "test_id" in meta:
        for i in np.flatnonzero(test_ids != meta["test_id"])[:1]:
            problems.append(
                Problem(
                    f"mismatched metadata: row test_id {test_ids[i]!r}, metadata test_id {meta['test_id']!r}",
                    file,
                    int(rows[i]),
                    "test_id",
                )
            )
    tests = []
    for tid in dict.fromkeys(test_ids):
        idx = np.flatnonzero(test_ids == tid)
        t = _one_test(str(tid), idx, raw, meta, specs, values, problems, origins or {})
        if t is not None:
            tests.append(t)
    return tests


def _numbers(col, file, rows, name, problems) -> np.ndarray:
    """Column values as floats; every cell that is not a finite number is a problem naming its row."""
    if col and isinstance(col[0], str):
        out = pd.to_numeric(pd.Series(col, dtype=object), errors="coerce").to_numpy(dtype=float)
    else:
        out = np.asarray(col, dtype=float)
    for i in np.flatnonzero(~np.isfinite(out)):
        v = col[i]
        try:
            float(v)
        except (TypeError, ValueError):
            problems.append(Problem(f"{v!r} is not a number", file, int(rows[i]), name))
            continue
        problems.append(
            Problem(
                f"{'missing value' if v == '' else 'non-finite value ' + repr(v)} (NaN/inf are not accepted)",
                file,
                int(rows[i]),
                name,
            )
        )
    return out


def _directions(col, file, rows, name, problems) -> np.ndarray:
    out = np.empty(len(col), dtype=object)
    for i, v in enumerate(col):
        if isinstance(v, float):
            d = "load" if v == 1 else "unload" if v == -1 else None
        else:
            d = _DIRECTIONS.get(str(v).strip().lower())
        if d is None:
            problems.append(
                Problem(f"direction {v!r}: expected load or unload (+1/-1 in LVM/TDMS)", file, int(rows[i]), name)
            )
        out[i] = d
    return out


def _unique_or_meta(key, idx, values, meta, file, rows, problems, cast=str):
    """A per-test value (material, fiber_turns, sample_id) from its column or the metadata."""
    if key in values:
        col = values[key][idx]
        if col.dtype != object:
            col = col[np.isfinite(col)]
        distinct = list(dict.fromkeys(cast(v) for v in col))
        if len(distinct) > 1:
            i = next(j for j in idx if cast(values[key][j]) != distinct[0])
            problems.append(Problem(f"one test has several {key} values: {distinct}", file, int(rows[i]), key))
        if distinct:
            v = distinct[0]
            if key in meta and meta[key] != v:
                problems.append(
                    Problem(
                        f"mismatched metadata: rows say {key}={v!r}, metadata says {meta[key]!r}",
                        file,
                        int(rows[idx[0]]),
                        key,
                    )
                )
            return v
    return meta.get(key)


def _check_material(tmeta, idx, raw: RawFile, specs, values, origins, problems) -> None:
    """The test's material must be a library material (its properties and Shore A feed the fits);
    a known name is stored in the library's spelling (``pdms`` -> ``PDMS``)."""
    name = tmeta["material"]
    try:
        tmeta["material"] = get_material(name).name
        return
    except InputError:
        pass
    known = ", ".join(material_names())
    if "material" in values:
        i = next((j for j in idx if str(values["material"][j]) == str(name)), idx[0])
        where = dict(file=raw.path, row=int(raw.rows[i]), column=specs["material"].source)
        what = f"material {name!r}"
    else:
        f, row = origins.get("material", (raw.path, None))
        where = dict(file=f, row=row)
        what = f"metadata field material={name!r}"
    problems.append(
        Problem(f"{what} is not a library material (known: {known}); fix the name or add it to the library", **where)
    )


def _defaults_note(tmeta: dict, kind: str) -> str | None:
    """Words for the defaults a test took: the paper's tube geometry, and for force tests the load cell
    and the contact angle."""
    d = set(tmeta.get("defaulted", ()))
    parts = []
    geom = [f"{k[:-2]}_mm={tmeta[k] * 1e3:g}" for k in ("length_m", "r_out_m", "r_in_m") if k in d]
    if geom:
        parts.append("the paper's tube (hea_core.paper) " + ", ".join(geom))
    if kind == "force":
        cell = [f"{k}={tmeta[k]:g}" for k in ("load_cell_capacity_N", "load_cell_noise_N") if k in d]
        if cell:
            parts.append("the paper's load cell " + ", ".join(cell))
        if "contact_angle_rad" in d:
            parts.append(f"contact_angle_deg={np.degrees(tmeta['contact_angle_rad']):g} (tube held straight)")
    if not parts:
        return None
    return f"test {tmeta['test_id']!r}: not in the metadata, defaults used: " + "; ".join(parts)


def _one_test(tid, idx, raw: RawFile, meta, specs, values, problems, origins) -> TestData | None:
    file = raw.path
    rows = np.asarray(raw.rows)[idx]
    tmeta = {k: v for k, v in meta.items()}
    tmeta["test_id"] = tid
    notes: list[str] = []
    tmeta["material"] = _unique_or_meta("material", idx, values, meta, file, np.asarray(raw.rows), problems)
    turns = _unique_or_meta(
        "fiber_turns", idx, values, meta, file, np.asarray(raw.rows), problems, cast=lambda v: int(v)
    )
    tmeta["fiber_turns"] = turns
    tmeta["sample_id"] = _unique_or_meta("sample_id", idx, values, meta, file, np.asarray(raw.rows), problems)
    if not tmeta["material"]:
        problems.append(Problem(f"test {tid!r}: no material (column material or metadata material)", file))
    else:
        _check_material(tmeta, idx, raw, specs, values, origins, problems)
    if tmeta["fiber_turns"] is None:
        problems.append(Problem(f"test {tid!r}: no fiber_turns (column or metadata)", file))
    if tmeta["sample_id"] is None and tmeta["material"] and tmeta["fiber_turns"] is not None:
        tmeta["sample_id"] = f"{tmeta['material']}-{tmeta['fiber_turns']}"
        tmeta["defaulted"] = list(tmeta["defaulted"]) + ["sample_id"]
    p = values["pressure"][idx]
    pcol = specs["pressure"].source
    if "step_Pa" not in meta:
        # not declared: inferred from this test's plateaus, then checked like a declared pattern
        try:
            pat = infer_step_pattern(p, specs["pressure"].unit)
        except InputError as exc:
            problems.append(
                Problem(f"test {tid!r}: no step pattern declared, and none found: {exc.message}", file, None, pcol)
            )
            return None
        meta = dict(meta)
        meta.update(step_start_Pa=pat.start_Pa, step_stop_Pa=pat.stop_Pa, step_Pa=pat.step_Pa, step_unit=pat.unit)
        meta["step_tolerance_Pa"] = 0.1 * pat.step_Pa
        if "pressure_min_Pa" not in meta:
            meta["pressure_min_Pa"] = pat.start_Pa - meta["step_tolerance_Pa"]
            meta["pressure_max_Pa"] = pat.stop_Pa + meta["step_tolerance_Pa"]
        for k in ("step_start_Pa", "step_stop_Pa", "step_Pa", "step_unit", "step_tolerance_Pa"):
            tmeta[k] = meta[k]
        tmeta["pressure_min_Pa"], tmeta["pressure_max_Pa"] = meta["pressure_min_Pa"], meta["pressure_max_Pa"]
        tmeta["steps_inferred"] = True
        tmeta["defaulted"] = list(tmeta["defaulted"]) + ["steps"]
        notes.append(
            f"test {tid!r}: no step pattern declared; inferred from the pressure plateaus of column "
            f"{pcol!r} as {pat.describe()} ({pat.n_steps + 1} levels), tolerance 10 % of a step; "
            "declare steps: {start, stop, step, unit} to have the protocol checked"
        )
    unit = meta.get("step_unit", "Pa")
    f = FACTORS["pressure"][unit]
    start, stop, step, tol = meta["step_start_Pa"], meta["step_stop_Pa"], meta["step_Pa"], meta["step_tolerance_Pa"]
    lo, hi = meta["pressure_min_Pa"], meta["pressure_max_Pa"]
    nsteps = int(round((stop - start) / step))
    ok_p = np.isfinite(p)
    k = np.round((np.where(ok_p, p, start) - start) / step)  # non-finite pressures are reported already
    nominal = start + k * step
    for i in np.flatnonzero(ok_p & ((p < lo) | (p > hi))):
        problems.append(
            Problem(
                f"pressure {p[i] / f:.4g} {unit} outside the declared range [{lo / f:.4g}, {hi / f:.4g}] {unit}",
                file,
                int(rows[i]),
                pcol,
            )
        )
    inside = ok_p & (p >= lo) & (p <= hi)
    off = inside & ((np.abs(p - nominal) > tol) | (k < 0) | (k > nsteps))
    for i in np.flatnonzero(off):
        problems.append(
            Problem(
                f"pressure {p[i] / f:.4g} {unit} does not follow the declared steps "
                f"{start / f:g}:{step / f:g}:{stop / f:g} {unit} within {tol / f:g} {unit}",
                file,
                int(rows[i]),
                pcol,
            )
        )
    good = ok_p & ~off & (k >= 0) & (k <= nsteps)
    kk = np.where(good, k, -1).astype(int)

    direction = values["direction"][idx] if "direction" in values else None
    repeat = values["repeat"][idx] if "repeat" in values else None
    direction, repeat = _infer_sequence(kk, direction, repeat)
    _check_sequence(kk, direction, repeat, rows, file, pcol, problems)

    pts = {
        "row": rows,
        "seq": np.arange(len(idx)),
        "pressure_Pa": p,
        "step": kk,
        "nominal_Pa": np.where(kk >= 0, start + kk * step, np.nan),
        "direction": direction,
        "repeat": repeat.astype(int) if np.all(np.isfinite(repeat)) else repeat,
    }
    if "time" in values:
        pts["time_s"] = values["time"][idx]
    if "force" in specs:
        kind = "force"
        F = values["force"][idx]
        fcol = specs["force"].source
        noise, cap = meta["load_cell_noise_N"], meta["load_cell_capacity_N"]
        for i in np.flatnonzero(np.isfinite(F) & (F < -NOISE_SIGMAS * noise)):
            problems.append(
                Problem(
                    f"negative force {F[i]:.4g} N beyond the load cell noise ({NOISE_SIGMAS:g} x {noise:g} N)",
                    file,
                    int(rows[i]),
                    fcol,
                )
            )
        for i in np.flatnonzero(np.isfinite(F) & (np.abs(F) > cap)):
            problems.append(
                Problem(f"force {F[i]:.4g} N over the load cell range ({cap:g} N)", file, int(rows[i]), fcol)
            )
        pts["force_N"] = F
    else:
        kind = "bending"
        if "angle" in specs:
            pts["angle_rad"] = values["angle"][idx]
        else:
            L = meta["length_m"]
            if "tip_x" in specs:
                x, y = values["tip_x"][idx], values["tip_y"][idx]
                col = specs["tip_x"].source
            else:
                x, y = L + values["tip_dx"][idx], values["tip_dy"][idx]
                col = specs["tip_dx"].source
            pts["tip_x_m"], pts["tip_y_m"] = x, y
            pts["angle_rad"] = _angles(x, y, L, rows, file, col, problems)
    note = _defaults_note(tmeta, kind)
    return TestData(tid, kind, tmeta, pd.DataFrame(pts), ([note] if note else []) + notes)


def _infer_sequence(k, direction, repeat):
    """Direction from the step sequence (rise = load, fall = unload), repeat from fall -> rise turns.

    The plateau at a bottom turning point (entered falling, left rising) is ambiguous: it ends one
    cycle's unloading and starts the next loading. Its samples are split evenly between the two (equal
    dwell per plateau, as a LabVIEW step sequence holds), the larger half to unloading. A file that logs
    ``direction`` has no such ambiguity.
    """
    n = len(k)
    if direction is None:
        direction = np.empty(n, dtype=object)
        # runs of equal valid step (invalid samples, k < 0, join the run they sit in)
        runs: list[list[int]] = []
        for i in range(n):
            if (
                runs
                and (k[i] < 0 or k[runs[-1][0]] == k[i] or k[runs[-1][0]] < 0)
                and (repeat is None or repeat[i] == repeat[runs[-1][0]])
            ):
                runs[-1].append(i)
            else:
                runs.append([i])
        starts = np.zeros(n, dtype=bool)
        cur = "load"
        for r, run in enumerate(runs):
            kr = k[run[0]]
            prev = k[runs[r - 1][0]] if r > 0 else None
            nxt = k[runs[r + 1][0]] if r + 1 < len(runs) else None
            if repeat is not None and r > 0 and repeat[run[0]] != repeat[runs[r - 1][0]]:
                cur, prev = "load", None  # a new logged repeat starts loading
            if prev is not None and kr >= 0 and prev >= 0:
                if kr > prev:
                    if cur == "unload":
                        starts[run[0]] = True
                    cur = "load"
                elif kr < prev:
                    cur = "unload"
            rising_next = (
                nxt is not None
                and nxt >= 0
                and kr >= 0
                and nxt > kr
                and (repeat is None or repeat[runs[r + 1][0]] == repeat[run[0]])
            )
            if cur == "unload" and rising_next and len(run) > 1:
                cut = (len(run) + 1) // 2
                for i in run[:cut]:
                    direction[i] = "unload"
                for i in run[cut:]:
                    direction[i] = "load"
                starts[run[cut]] = True
                cur = "load"
                continue
            for i in run:
                direction[i] = cur
        if repeat is None:
            repeat = 1 + np.cumsum(starts).astype(float)
    elif repeat is None:
        d = np.asarray([x == "load" for x in direction])
        starts = np.zeros(n, dtype=bool)
        starts[1:] = d[1:] & ~d[:-1]
        repeat = 1 + np.cumsum(starts).astype(float)
    return direction, np.asarray(repeat, dtype=float)


def _check_sequence(k, direction, repeat, rows, file, col, problems):
    """Within each (repeat, direction): one contiguous run per step, moving one step at a time."""
    valid = (k >= 0) & np.array([d is not None for d in direction], dtype=bool) & np.isfinite(repeat)
    idx = np.flatnonzero(valid)
    if not idx.size:
        return
    kv, rv = k[idx], repeat[idx]
    dv = np.array([direction[i] == "load" for i in idx])
    # only where (repeat, direction, step) changes does a run start; check those, not every sample
    change = np.ones(idx.size, dtype=bool)
    change[1:] = (kv[1:] != kv[:-1]) | (rv[1:] != rv[:-1]) | (dv[1:] != dv[:-1])
    seen: dict[tuple, int] = {}
    last: dict[tuple, int] = {}
    for j in np.flatnonzero(change):
        i = idx[j]
        key = (rv[j], "load" if dv[j] else "unload")
        prev = last.get(key)
        if prev is not None:
            want = 1 if dv[j] else -1
            if (key + (kv[j],)) in seen:
                problems.append(
                    Problem(
                        f"duplicate step {kv[j]} (repeat {rv[j]:g}, {key[1]}): "
                        f"already measured at row {seen[key + (kv[j],)]}",
                        file,
                        int(rows[i]),
                        col,
                    )
                )
            elif kv[j] - prev != want:
                problems.append(
                    Problem(
                        f"step {kv[j]} after step {prev} does not follow the declared pattern "
                        f"({key[1]} moves one step {'up' if want > 0 else 'down'})",
                        file,
                        int(rows[i]),
                        col,
                    )
                )
        seen.setdefault(key + (kv[j],), int(rows[i]))
        last[key] = kv[j]


def _angles(x, y, L, rows, file, col, problems):

    ok = np.isfinite(x) & np.isfinite(y)
    out = np.full(len(x), np.nan)
    if not ok.any():
        return out
    try:
        out[ok] = angle_from_tip(x[ok], y[ok], L)
    except UnreachableTip as exc:
        where = np.flatnonzero(ok)
        bad = set(int(where[j]) for j in exc.indices)
        for i in sorted(bad):
            problems.append(
                Problem(
                    f"tip ({x[i] * 1e3:.4g}, {y[i] * 1e3:.4g}) mm: no constant-curvature arc of "
                    f"length {L * 1e3:g} mm reaches it",
                    file,
                    int(rows[i]),
                    col,
                )
            )
        good = [i for i in where if i not in bad]
        if good:
            out[good] = angle_from_tip(x[good], y[good], L)
    return out


__all__ = ["TestData", "load_file", "NOISE_SIGMAS"]
