"""Tensile-test readers: a tidy CSV and the Soft Robotics Materials Database (SRMD) semicolon files.

Both give the same tidy DataFrame, SI inside: one row per point with ``mode`` (``uniaxial``,
``equibiaxial``, ``planar``), ``stretch`` (> 0) and ``nominal_stress_Pa`` (force per undeformed area),
plus ``df.attrs`` with where it came from.

Tidy CSV (comma-separated, header row; ``#`` lines before the header are comments, e.g. the
    ``# synthetic: ...`` provenance lines of generated data):
    ``mode`` and either ``stretch`` or ``strain`` (engineering, a fraction; stretch = 1 + strain), and one
    stress column ``nominal_stress_Pa``, ``nominal_stress_kPa`` or ``nominal_stress_MPa``. Mode aliases
    ``biaxial`` (equibiaxial) and ``pure_shear`` / ``pure-shear`` / ``shear`` (planar) are accepted.

SRMD file (Marechal et al., Soft Robotics 8(3) 2021, doi:10.1089/soro.2019.0115), read as published:
    ``PARAMETER;INFO;URL`` metadata rows, a row of separators only, then the header
    ``Time (s);True Strain;True Stress (MPa);Engineering Strain;Engineering Stress (MPa)`` and the data.
    Engineering strain and stress are used (the nominal quantities of a hyperelastic fit): stretch =
    1 + engineering strain. The tests are pulls to failure; the points after the highest engineering
    stress are the rupture (the stress falls as the specimen tears), so the curve is cut at its maximum
    and the number of rows dropped is recorded in ``df.attrs["rows_dropped_after_failure"]``.

Every problem is an :class:`hea_core.errors.InputError` subclass naming the file, the 1-based line of the file
and the column: :class:`~hea_core.errors.DataFormatError` for a file that is not the format (empty, wrong
separator, no header), :class:`~hea_core.errors.ValidationError` with all bad rows at once otherwise.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hea_core.errors import DataFormatError, InputError, Problem, ValidationError
from hea_core.tablefile import csv_rows
from hea_core.units import to_si

MODES = ("uniaxial", "equibiaxial", "planar")
_ALIASES = {
    "uniaxial": "uniaxial",
    "uniaxial tension": "uniaxial",
    "equibiaxial": "equibiaxial",
    "biaxial": "equibiaxial",
    "planar": "planar",
    "pure_shear": "planar",
    "pure-shear": "planar",
    "pure shear": "planar",
    "shear": "planar",
}
#: largest stretch accepted (20): elastomers break below about 10 (Ecoflex 00-30: 900 % elongation), so more is
#: a unit slip, and the fits' exponentials overflow on it (a stretch of 1e9 kept a fit running for minutes)
MAX_STRETCH = 20.0
STRESS_COLUMNS = {"nominal_stress_Pa": "Pa", "nominal_stress_kPa": "kPa", "nominal_stress_MPa": "MPa"}
SRMD_COLUMNS = ("Time (s)", "True Strain", "True Stress (MPa)", "Engineering Strain", "Engineering Stress (MPa)")


def _read_text(path: Path) -> str:
    raw = path.read_bytes()
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def _number(text: str):
    try:
        v = float(text)
    except ValueError:
        return None
    return v if np.isfinite(v) else None


def normalise_mode(value: str) -> str | None:
    """The project's name of a load case, or None if unknown."""
    return _ALIASES.get(str(value).strip().lower())


def _frame(mode, stretch, stress, attrs):
    import pandas as pd

    df = pd.DataFrame(
        {"mode": list(mode), "stretch": np.asarray(stretch, float), "nominal_stress_Pa": np.asarray(stress, float)}
    )
    df.attrs.update(attrs)
    return df


# --- tidy CSV --------------------------------------------------------------------------------------------
def read_tidy_csv(path) -> pd.DataFrame:  # noqa: F821
    """Read a tidy tensile CSV (see the module docstring) into the tidy SI DataFrame."""

    path = Path(path)
    text = _read_text(path)
    lines = [ln for ln in text.splitlines()]
    if not any(ln.strip() for ln in lines):
        raise DataFormatError("empty file; expected a header row with mode, stretch and nominal_stress_Pa", file=path)
    header_line = next((i for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")), None)
    if header_line is None:
        raise DataFormatError(
            "only comment lines; expected a header row with mode, stretch and nominal_stress_Pa", file=path
        )
    header = lines[header_line]
    if "," not in header:
        for sep, name in ((";", "semicolons"), ("\t", "tabs"), ("|", "bars")):
            if sep in header:
                raise DataFormatError(
                    f"columns separated by {name}; expected comma-separated columns "
                    "(an SRMD semicolon file starts with PARAMETER;INFO;URL)",
                    file=path,
                    row=header_line + 1,
                )
    rows = csv_rows("\n".join(lines[header_line:]), path, header_line + 1)
    cols = [c.strip() for c in rows[0]]
    problems: list[Problem] = []
    if "mode" not in cols:
        raise InputError(
            f"missing column 'mode' (have {', '.join(cols)})", file=path, row=header_line + 1, column="mode"
        )
    for name in ("mode", "stretch", "strain", *STRESS_COLUMNS):
        if cols.count(name) > 1:  # one of two same-named columns would be read and the other ignored
            raise InputError(
                f"column {name!r} appears {cols.count(name)} times; expected it once",
                file=path,
                row=header_line + 1,
                column=name,
            )
    if "stretch" in cols and "strain" in cols:
        raise InputError(
            "both 'stretch' and 'strain' columns; expected one of them", file=path, row=header_line + 1, column="strain"
        )
    if "stretch" in cols:
        xcol = "stretch"
    elif "strain" in cols:
        xcol = "strain"
    else:
        raise InputError(
            f"missing column 'stretch' or 'strain' (have {', '.join(cols)})",
            file=path,
            row=header_line + 1,
            column="stretch",
        )
    scols = [c for c in cols if c in STRESS_COLUMNS]
    if len(scols) != 1:
        what = "missing" if not scols else "more than one"
        raise InputError(
            f"{what} stress column; expected exactly one of {', '.join(STRESS_COLUMNS)} (have {', '.join(cols)})",
            file=path,
            row=header_line + 1,
            column="nominal_stress_Pa",
        )
    scol = scols[0]
    im, ix, isg = cols.index("mode"), cols.index(xcol), cols.index(scol)
    modes, xs, ss = [], [], []
    for k, row in enumerate(rows[1:]):
        line = header_line + 2 + k
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(cols):
            problems.append(Problem(f"{len(row)} fields, expected {len(cols)}", file=str(path), row=line))
            continue
        m = normalise_mode(row[im])
        if m is None:
            problems.append(
                Problem(
                    f"unknown mode {row[im].strip()!r}; expected one of {', '.join(MODES)}",
                    file=str(path),
                    row=line,
                    column="mode",
                )
            )
        x = _number(row[ix])
        if x is None:
            problems.append(
                Problem(f"{row[ix].strip() or 'empty'!s} is not a finite number", file=str(path), row=line, column=xcol)
            )
        else:
            lam = x if xcol == "stretch" else 1.0 + x
            if lam <= 0:
                problems.append(
                    Problem(
                        f"stretch {lam:g} <= 0 (expected > 0" + ("" if xcol == "stretch" else "; strain > -1") + ")",
                        file=str(path),
                        row=line,
                        column=xcol,
                    )
                )
            elif lam > MAX_STRETCH:
                problems.append(
                    Problem(
                        f"stretch {lam:g} above {MAX_STRETCH:g} (no elastomer here stretches past about 10 before "
                        "breaking; a strain in percent given as a fraction?)",
                        file=str(path),
                        row=line,
                        column=xcol,
                    )
                )
            x = lam
        s = _number(row[isg])
        if s is None:
            problems.append(
                Problem(
                    f"{row[isg].strip() or 'empty'!s} is not a finite number", file=str(path), row=line, column=scol
                )
            )
        modes.append(m)
        xs.append(x)
        ss.append(s)
    if problems:
        raise ValidationError(problems, file=path)
    if not modes:
        raise DataFormatError("no data rows after the header", file=path, row=header_line + 1)
    return _frame(
        modes,
        xs,
        to_si(np.asarray(ss, float), STRESS_COLUMNS[scol], "stress"),
        {
            "source_file": str(path),
            "format": "tidy-csv",
            "x_column": xcol,
            "stress_column": scol,
            "material": path.stem,
        },
    )


# --- SRMD ------------------------------------------------------------------------------------------------
def is_srmd(path) -> bool:
    """Whether a file looks like an SRMD tensile file (first line ``PARAMETER;INFO...``)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(64).decode("latin-1")
    except OSError:
        return False
    return head.lstrip("\ufeff").upper().startswith("PARAMETER;")


def read_srmd_file(path, *, trim_failure: bool = True):
    """Read an SRMD tensile file as published; uniaxial, engineering strain and stress.

    Parameters
    ----------
    path : str or Path
    trim_failure : bool
        Cut the curve after its highest engineering stress (the rupture; see the module docstring).

    Returns
    -------
    pandas.DataFrame
        Tidy columns plus ``time_s``, ``true_strain``, ``true_stress_Pa``, ``engineering_strain``;
        ``attrs`` holds the metadata (``material``, ``supplier``, ``url``, ``standard``, ``speed_mm_per_min``,
        specimen size in SI, ``rows_dropped_after_failure``, ``source_file``).
    """
    path = Path(path)
    lines = _read_text(path).splitlines()
    if not any(ln.strip() for ln in lines):
        raise DataFormatError("empty file; expected an SRMD tensile file", file=path)
    if not lines[0].lstrip("\ufeff").upper().startswith("PARAMETER;"):
        raise DataFormatError("not an SRMD file: the first line should start with PARAMETER;INFO;URL", file=path, row=1)
    meta: dict[str, str] = {}
    urls: dict[str, str] = {}
    i = 1
    while i < len(lines) and lines[i].replace(";", "").strip():
        parts = lines[i].split(";")
        if len(parts) < 2:
            raise DataFormatError("metadata row without a ';' separated value", file=path, row=i + 1)
        meta[parts[0].strip()] = parts[1].strip()
        if len(parts) > 2 and parts[2].strip():
            urls[parts[0].strip()] = parts[2].strip()
        i += 1
    while i < len(lines) and not lines[i].replace(";", "").strip():
        i += 1
    if i >= len(lines):
        raise DataFormatError("no column header after the metadata block", file=path, row=i)
    header = [h.strip() for h in lines[i].split(";")]
    for c in ("Engineering Strain", "Engineering Stress (MPa)"):
        if c not in header:
            raise InputError(
                f"missing column {c!r} (have {', '.join(h for h in header if h)})", file=path, row=i + 1, column=c
            )
    idx = {c: header.index(c) for c in SRMD_COLUMNS if c in header}
    data = {c: [] for c in idx}
    problems: list[Problem] = []
    line_of: list[int] = []  # 1-based file line of each data row (blank lines are skipped)
    for k in range(i + 1, len(lines)):
        if not lines[k].replace(";", "").strip():
            continue
        line_of.append(k + 1)
        parts = lines[k].split(";")
        vals = {}
        for c, j in idx.items():
            v = _number(parts[j]) if j < len(parts) else None
            if v is None:
                problems.append(
                    Problem(
                        f"{(parts[j].strip() if j < len(parts) else '') or 'empty'} is not a finite number",
                        file=str(path),
                        row=k + 1,
                        column=c,
                    )
                )
            vals[c] = v
        for c in idx:
            data[c].append(vals[c])
    if problems:
        raise ValidationError(problems, file=path)
    if not data["Engineering Strain"]:
        raise DataFormatError("no data rows after the header", file=path, row=i + 1)
    eps = np.asarray(data["Engineering Strain"], float)
    sig = to_si(np.asarray(data["Engineering Stress (MPa)"], float), "MPa", "stress")
    bad = np.flatnonzero(1.0 + eps <= 0)
    if bad.size:
        raise ValidationError(
            [
                Problem(
                    f"engineering strain {eps[b]:g} gives stretch <= 0",
                    file=str(path),
                    row=line_of[int(b)],
                    column="Engineering Strain",
                )
                for b in bad[:20]
            ],
            file=path,
        )
    n_all = eps.size
    end = int(np.argmax(sig)) + 1 if trim_failure else n_all
    attrs = {
        "source_file": str(path),
        "format": "srmd",
        "material": meta.get("Material", path.stem),
        "file_material": path.stem,
        "supplier": meta.get("Material supplier"),
        "url": urls.get("Material supplier"),
        "standard": meta.get("Standard"),
        "test": meta.get("Type of test"),
        "machine": meta.get("Machine"),
        "lab": meta.get("Lab"),
        "strain_measurement": meta.get("Strain Measurement"),
        "rows_read": int(n_all),
        "rows_dropped_after_failure": int(n_all - end),
        "trim_rule": "cut after the highest engineering stress (rupture)" if trim_failure else "none",
        "metadata": meta,
    }
    for key, si_key, unit, q in (
        ("Thickness (mm)", "thickness_m", "mm", "length"),
        ("Width (mm)", "width_m", "mm", "length"),
        ("Length (mm)", "gauge_length_m", "mm", "length"),
    ):
        v = meta.get("Specimen " + key, meta.get(key))
        if v is not None and _number(v) is not None:
            attrs[si_key] = to_si(_number(v), unit, q)
    sp = _number(meta.get("Speed (mm/min)", "") or "")
    if sp is not None:
        attrs["speed_mm_per_min"] = sp
    df = _frame(["uniaxial"] * end, 1.0 + eps[:end], sig[:end], attrs)
    df["engineering_strain"] = eps[:end]
    for c, name, conv in (
        ("Time (s)", "time_s", 1.0),
        ("True Strain", "true_strain", 1.0),
        ("True Stress (MPa)", "true_stress_Pa", 1e6),
    ):
        if c in data:
            df[name] = np.asarray(data[c], float)[:end] * conv
    return df


def srmd_path(srmd_dir, material: str) -> Path:
    """The SRMD file of a material (``"Dragon Skin 30"`` -> ``Dragon Skin 30.csv``), case-insensitive."""
    d = Path(srmd_dir)
    want = material.strip().lower().removesuffix(".csv")
    for p in sorted(d.glob("*.csv")):
        if p.stem.lower() == want:
            return p
    known = ", ".join(p.stem for p in sorted(d.glob("*.csv")))
    raise InputError(f"no SRMD file for material {material!r} in {d}; known: {known}", column="material")


# --- dispatch --------------------------------------------------------------------------------------------
def read_tensile(path):
    """Read a tensile file of either format (SRMD is recognised by its first line)."""
    path = Path(path)
    if not path.exists():
        raise InputError("file not found", file=path)
    if path.is_dir():
        raise InputError("is a directory, expected a tensile data file", file=path)
    return read_srmd_file(path) if is_srmd(path) else read_tidy_csv(path)


def as_tidy(data):
    """Turn what a user passes to ``fit`` into the tidy SI DataFrame (validated).

    Accepts a path, a tidy DataFrame (``mode``, ``stretch`` or ``strain``, ``nominal_stress_Pa|kPa|MPa``),
    or ``{mode: (stretch, stress_Pa)}``.
    """
    import pandas as pd

    if isinstance(data, (str, Path)):
        return read_tensile(data)
    if isinstance(data, dict):
        m, x, s = [], [], []
        for mode, (lam, P) in data.items():
            lam = np.atleast_1d(np.asarray(lam, float))
            P = np.atleast_1d(np.asarray(P, float))
            if lam.shape != P.shape:
                raise InputError(f"mode {mode!r}: {lam.size} stretches but {P.size} stresses", column="stretch")
            m += [mode] * lam.size
            x += list(lam)
            s += list(P)
        data = pd.DataFrame({"mode": m, "stretch": x, "nominal_stress_Pa": s})
    if not isinstance(data, pd.DataFrame):
        raise InputError(f"cannot fit data of type {type(data).__name__}; pass a path, a DataFrame or a dict")
    df = data
    if "mode" not in df.columns:
        raise InputError("missing column 'mode'", column="mode")
    if "stretch" in df.columns:
        lam = df["stretch"].to_numpy(float)
    elif "strain" in df.columns:
        lam = 1.0 + df["strain"].to_numpy(float)
    else:
        raise InputError("missing column 'stretch' or 'strain'", column="stretch")
    scols = [c for c in df.columns if c in STRESS_COLUMNS]
    if len(scols) != 1:
        raise InputError(f"expected exactly one of {', '.join(STRESS_COLUMNS)}", column="nominal_stress_Pa")
    P = to_si(df[scols[0]].to_numpy(float), STRESS_COLUMNS[scols[0]], "stress")
    modes = [normalise_mode(v) for v in df["mode"]]
    problems = []
    for k, (m, l, p) in enumerate(zip(modes, lam, P)):
        if m is None:
            problems.append(
                Problem(
                    f"unknown mode {df['mode'].iloc[k]!r}; expected one of {', '.join(MODES)}", row=k + 1, column="mode"
                )
            )
        if not np.isfinite(l) or l <= 0 or l > MAX_STRETCH:
            problems.append(
                Problem(f"stretch {l} must be finite, > 0 and <= {MAX_STRETCH:g}", row=k + 1, column="stretch")
            )
        if not np.isfinite(p):
            problems.append(Problem(f"stress {p} is not finite", row=k + 1, column=scols[0]))
    if problems:
        raise ValidationError(problems, file=df.attrs.get("source_file"))
    if len(df) == 0:
        raise InputError("no data points", column="stretch")
    out = _frame(modes, lam, P, dict(df.attrs))
    return out
