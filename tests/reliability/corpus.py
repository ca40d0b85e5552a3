"""A generated corpus of bad inputs over every command, and how each one ends.

Cases (each must be refused): every numeric option with the values its declared bounds exclude (below the
minimum, above the maximum, nan, inf, text; read from the parser, so a new option joins by itself); every
output option with a place that cannot be written (a file where a folder is wanted and the reverse, a
folder under a file, an unsupported suffix); every file a command reads with damaged files (missing,
empty, header only, binary, UTF-16, a 200 000-character field, truncated LabVIEW/TDMS/PNG/Parquet, JSON
that is not an object, NaN values, foreign SQLite); list options and configurations with bad values.

Each case runs in process (``hea.cli.main``) in its own empty folder, with an alarm as its time limit, and
is classified:

- ``clear``: exit 2 (or 1 for a model failure) with exactly one line on stderr, nothing left in the folder;
- ``traceback``: an exception escaped ``main`` (or "Traceback" on stderr);
- ``silent``: exit 0 (the bad input was accepted);
- ``partial``: refused, but files were left in the folder;
- ``unclear``: refused with more than one line, or none;
- ``hang``: over the time limit.

``python -m tests.reliability.corpus`` prints the counts (the README's reliability section).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import shutil
import signal
import sqlite3
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from hea.cli import _parser, main
from hea_core.cliargs import Bounded, OutputPlace
from hea_core.paths import data_path

#: seconds a case may take (a refusal takes milliseconds; work that should have been refused takes longer)
LIMIT_S = 20


@dataclass
class Case:
    name: str
    argv: list


# --- files ----------------------------------------------------------------------------------------------
def make_files(d: Path) -> dict[str, Path]:
    """Damaged and sound input files in ``d`` (synthetic: written here, no seed needed)."""
    d.mkdir(parents=True, exist_ok=True)
    f: dict[str, Path] = {}

    def put(name, data):
        p = d / name
        p.write_bytes(data if isinstance(data, bytes) else data.encode())
        f[name] = p
        return p

    put("empty.csv", b"")
    put("binary.csv", bytes(range(256)) * 64)
    put("utf16.csv", "mode,stretch,nominal_stress_Pa\nuniaxial,1.1,1000\n".encode("utf-16"))
    put("longfield.csv", "a,b\n" + "x" * 200_000 + ",1\n")
    put("tensile_header.csv", "mode,stretch,nominal_stress_Pa\n")
    put("tensile_nan.csv", "mode,stretch,nominal_stress_Pa\nuniaxial,nan,1000\nuniaxial,1.2,inf\n")
    put("tensile_two_stretch.csv", "mode,stretch,stretch,nominal_stress_Pa\nuniaxial,1.1,1.2,1000\n")
    put("tensile_huge.csv", "mode,stretch,nominal_stress_Pa\nuniaxial,1e9,1000\nuniaxial,1.2,2000\n")
    put("force_header.csv", "pressure_kPa,force_N\n")
    put("force_nan.csv", "pressure_kPa,force_N\n10,nan\n20,1\n")
    put("log_header.csv", "time_s,u_hp,u_lp,pressure_kPa,supply_kPa\n")
    put(
        "log_no_uhp.csv", "time_s,u_lp,pressure_kPa,supply_kPa\n" + "".join(f"{i / 1e3},0,100,600\n" for i in range(50))
    )
    put(
        "log_bad_u.csv",
        "time_s,u_hp,u_lp,pressure_kPa,supply_kPa\n" + "".join(f"{i / 1e3},2,0,100,600\n" for i in range(50)),
    )
    put("sweep_header.csv", "material,fiber_turns,pressure_Pa,angle_rad\n")
    put("fem_header.csv", "material,fiber_turns,pressure_kPa,angle_deg\n")
    put("list.json", "[1, 2, 3]")
    put("broken.json", '{"schema": "hea-design/1", ')
    put("design_nan.json", json.dumps({"schema": "hea-design/1", "design": {"length_m": "nan"}}))
    put("model_bad.json", json.dumps({"model": "ogden", "params": {"mu": [1e5], "alpha": ["x"]}}))
    put("calib_huge.json", json.dumps(_calib(image_size=[100000, 100000])))
    put("calib_nan.json", json.dumps(_calib(camera_matrix=[[float("nan"), 0, 400], [0, 800, 300], [0, 0, 1]])))
    put("text.png", "not an image")
    put("tiny.png", _png(1, 1))
    put("bomb.png", _png(20000, 20000))
    put("centreline_header.csv", "x_m,y_m\n")
    put("bad.toml", "[design\n")
    put("utf16.toml", "[design]\nrule = 'paper'\n".encode("utf-16"))
    put("unknown.toml", "[design]\nturnz = [0, 10, 1]\n")
    put("huge.toml", "[design]\nturns = [0, 1000000000, 1]\n[control]\nrepeats = 1000000000\n")
    put("badmat.toml", "[design]\nmaterials = ['Unobtainium']\n")
    put("loop_huge.toml", "[loop]\nfps = 1000.0\nduration_s = 600.0\n")
    put("duration_huge.toml", "[control]\nduration_s = 1e7\n")
    for src, name in (("bending_PDMS.lvm", "trunc.lvm"), ("force_PDMS_turns.tdms", "trunc.tdms")):
        raw = data_path("bench", src).read_bytes()
        put(name, raw[: len(raw) // 3])
    put("trunc.parquet", b"PAR1" + bytes(100))
    put("text.db", "this is not a database")
    other = d / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE users(id INTEGER, name TEXT)")
    con.commit()
    con.close()
    f["other.db"] = other
    put("afile", "x")
    (d / "afolder").mkdir(exist_ok=True)
    f["afolder"] = d / "afolder"
    f["good_tensile"] = put(
        "good_tensile.csv",
        "mode,stretch,nominal_stress_Pa\n"
        + "".join(f"uniaxial,{1 + 0.1 * i:.2f},{1e5 * i:.0f}\n" for i in range(1, 9)),
    )
    return f


def _calib(**over) -> dict:
    from vision.rig import synthetic_rig

    rig = synthetic_rig()
    p = Path(os.environ.get("TMPDIR", "/tmp")) / f"hea-corpus-cam-{os.getpid()}.json"
    rig.calib.save(p)
    doc = json.loads(p.read_text())
    p.unlink()
    doc.update(over)
    return doc


def _png(w: int, h: int) -> bytes:
    """A PNG header of w x h px of one grey colour (its data cut after 16 rows for large ones)."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    # at most 16 rows of pixels: a header is checked before decoding, so a large image needs no more
    row = b"\x00" + b"\x80" * w
    comp = zlib.compressobj(9)
    body = b"".join(comp.compress(row) for _ in range(min(h, 16))) + comp.flush()
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", body) + chunk(b"IEND", b""))  # fmt: skip


# --- cases ----------------------------------------------------------------------------------------------
#: a valid base command line of each subcommand (what the bad option or file is added to)
def bases(f: dict) -> dict[tuple, list]:
    return {
        ("materials", "modulus"): ["materials", "modulus", "--shore-a", "50"],
        ("materials", "fit"): ["materials", "fit", str(f["good_tensile"]), "--model", "neo-hookean"],
        ("materials", "plot"): ["materials", "plot", str(f["good_tensile"]), "--model", "ogden", "--out", "p.png"],
        ("bench", "export"): ["bench", "export", "--db", str(f["other.db"]), "--out", "x.csv"],
        ("design", "evaluate"): ["design", "evaluate", "--json"],
        ("design", "sweep"): ["design", "sweep", "--turns", "0,240", "--materials", "PDMS", "--out", "sw.csv"],
        ("design", "choose"): ["design", "choose", str(f["sweep_header.csv"]), "--out", "d.json"],
        ("design", "mesh"): ["design", "mesh", "--out", "m.stl"],
        ("design", "fem"): ["design", "fem", "--out", "fem", "--no-cache", "--pressure-kPa", "abc"],
        ("design", "validate"): ["design", "validate", "--reference", str(f["fem_header.csv"])],
        ("design", "report"): ["design", "report", "--out", "r"],
        ("control", "simulate"): ["control", "simulate", "--scenario", "position", "--design", str(f["list.json"])],
        ("control", "identify"): ["control", "identify", str(f["log_header.csv"])],
        ("control", "batch"): ["control", "batch", "--variants", "2", "--dask", "tcp://256.0.0.1:1"],
        ("vision", "calibrate"): ["vision", "calibrate", str(f["text.png"]), "--out", "c.json"],
        ("vision", "measure"): ["vision", "measure", str(f["text.png"]), "--calib", str(f["calib_nan.json"]),
                                "--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"],
        ("vision", "render"): ["vision", "render", "--calib", str(f["calib_huge.json"]), "--angle-deg", "60",
                               "--out", "r.png"],
        ("report", "materials"): ["report", "materials", "--db", str(f["other.db"]), "--out", "rm"],
        ("pipeline",): ["pipeline", "--config", str(f["bad.toml"]), "--out", "po"],
        ("app",): ["app", "--db", "x.db", "--host", "bad host", "--port", "0"],
        ("rig", "run"): ["rig", "run", "--port", "emulator", "--experiment", "chirp", "--db", "r.db", "--out", "rr",
                         "--duration-s", "0.1"],
        ("rig", "emulate"): ["rig", "emulate", "--duration-s", "0.1"],
        ("design", "inverse"): ["design", "inverse", "--target-angle-deg", "90", "--at-kPa", "300", "--out", "i.json"],
        ("bench", "sidecar"): ["bench", "sidecar", str(f["binary.csv"]), "--map", "X=force_N", "--out", "s.yaml"],
    }  # fmt: skip


def _commands():
    """``{(command, subcommand...): argparse parser}`` of every leaf command."""
    out = {}
    top = _parser()
    todo = [((), top)]
    while todo:
        path, p = todo.pop()
        subs = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs:
            out[path] = p
        for a in subs:
            for name, sp in a.choices.items():
                todo.append(((*path, name), sp))
    return out


def _bad_values(t: Bounded) -> list[str]:
    vals = ["nan", "inf", "abc", ""]
    if t.minimum is not None:
        vals.append(f"{t.minimum - 1:g}")
    if t.above is not None:
        vals.append(f"{t.above:g}")
    if t.maximum is not None:
        vals.append(f"{t.maximum * 10 + 10:g}")
    if t.kind is int:
        vals.append("2.5")
    return vals


def option_cases(f: dict) -> list[Case]:
    """Declared bounds and output places of every option of every command, each broken."""
    base = bases(f)
    cases = []
    for path, p in sorted(_commands().items()):
        b = base.get(path)
        if b is None:
            continue
        for a in p._actions:
            if not a.option_strings:
                continue
            flag = next(o for o in a.option_strings if o.startswith("--"))
            if isinstance(a.type, Bounded):
                for v in _bad_values(a.type):
                    cases.append(Case(f"{' '.join(path)} {flag} {v!r}", [*b, flag, v]))
            elif isinstance(a.type, OutputPlace):
                bad = [str(f["afile"]) + "/x" + (a.type.suffixes[0] if a.type.suffixes else "")]
                if a.type.folder:
                    bad.append(str(f["afile"]))
                else:
                    bad += [str(f["afolder"]), "x.unsupported-suffix"]
                for v in bad:
                    cases.append(Case(f"{' '.join(path)} {flag} {Path(v).name!r}", [*b, flag, v]))
    return cases


def file_cases(f: dict) -> list[Case]:
    """Damaged files handed to every command that reads one."""
    tabular = ["empty.csv", "binary.csv", "utf16.csv", "longfield.csv", "trunc.parquet"]
    images = ["text.png", "tiny.png", "bomb.png", "empty.csv", "binary.csv"]
    jsons = ["list.json", "broken.json", "empty.csv", "binary.csv", "design_nan.json"]
    dbs = ["text.db", "other.db", "afolder", "binary.csv"]
    groups = [
        (["materials", "fit"], "{}", [*tabular, "tensile_header.csv", "tensile_nan.csv", "tensile_two_stretch.csv",
                                      "tensile_huge.csv", "missing.csv"], []),
        (["materials", "plot"], "{}", ["tensile_header.csv", "tensile_two_stretch.csv", "binary.csv"],
         ["--out", "x.png"]),
        (["bench", "ingest"], "{}", [*tabular, "force_header.csv", "force_nan.csv", "trunc.lvm", "trunc.tdms",
                                     "missing.csv"], ["--db", "s.db"]),
        (["bench", "sidecar"], "{}", ["binary.csv", "utf16.csv", "empty.csv", "trunc.lvm", "trunc.tdms", "missing.csv",
                                      "afolder"], ["--map", "X=force_N", "--out", "s.yaml"]),
        (["design", "inverse", "--out", "i.json", "--targets"], "{}", ["bad.toml", "utf16.toml", "binary.csv",
                                                                       "missing.toml"], []),
        (["design", "inverse", "--out", "i.json", "--path"], "{}", [*tabular, "missing.csv"], []),
        (["bench", "inspect"], "{}", ["binary.csv", "utf16.csv", "longfield.csv", "missing.csv", "afolder"], []),
        (["design", "choose"], "{}", [*tabular, "sweep_header.csv", "missing.csv"], ["--out", "d.json"]),
        (["design", "validate", "--reference"], "{}", [*tabular, "fem_header.csv", "missing.csv"], ["--out", "v"]),
        (["design", "mesh", "--design"], "{}", [*jsons, "missing.json"], ["--out", "m.stl"]),
        (["design", "evaluate", "--model-json"], "{}", ["list.json", "broken.json", "model_bad.json", "empty.csv"], []),
        (["control", "simulate", "--scenario", "chirp", "--design"], "{}", [*jsons, "missing.json"], []),
        (["control", "identify"], "{}", [*tabular, "log_header.csv", "log_no_uhp.csv", "log_bad_u.csv",
                                         "missing.csv"], []),
        (["control", "identify", str(f["log_header.csv"]), "--design"], "{}", ["list.json", "broken.json"], []),
        (["vision", "calibrate"], "{}", [*images, "missing.png"], ["--out", "c.json"]),
        (["vision", "measure"], "{}", [*images, "missing.png"],
         ["--calib", "CAL", "--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"]),
        (["vision", "measure", "IMG", "--calib"], "{}", ["calib_huge.json", "calib_nan.json", *jsons],
         ["--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"]),
        (["vision", "render", "--calib"], "{}", ["calib_huge.json", "calib_nan.json", "list.json", "broken.json"],
         ["--angle-deg", "60", "--out", "r.png"]),
        (["vision", "render", "--centreline"], "{}", ["centreline_header.csv", *tabular], ["--out", "r.png"]),
        (["bench", "list", "--db"], "{}", [*dbs, "missing.db"], []),
        (["bench", "show", "X", "--db"], "{}", dbs, []),
        (["bench", "fit", "--db"], "{}", dbs, []),
        (["bench", "export", "--out", "x.csv", "--db"], "{}", dbs, []),
        (["bench", "ingest", str(data_path("bench", "bending_PDMS.lvm")), "--db"], "{}", dbs, []),
        (["report", "materials", "--out", "rm", "--db"], "{}", [*dbs, "missing.db"], []),
        (["pipeline", "--out", "po", "--config"], "{}", ["bad.toml", "utf16.toml", "unknown.toml", "huge.toml",
                                                         "badmat.toml", "binary.csv", "missing.toml"], []),
        (["pipeline", "--out", "po", "--stages", "bench", "--db"], "{}", dbs, []),
    ]  # fmt: skip
    good_png = str(f["tiny.png"])
    cases = []
    for head, _, names, tail in groups:
        for n in names:
            p = str(f[n]) if n in f else str(Path(next(iter(f.values()))).parent / n)
            argv = (
                [x.replace("IMG", good_png) for x in head]
                + [p]
                + [x.replace("CAL", str(f["calib_nan.json"])) for x in tail]
            )
            cases.append(Case(f"{' '.join(head[:2])} {n}", argv))
    return cases


def value_cases(f: dict) -> list[Case]:
    """List-valued and text options with bad values."""
    lists = {
        ("design", "evaluate", "--pressure-kPa"): ["abc", "nan", "-5", "0:600:0", "1e9", "5:1:1", "", "1,,x"],
        ("design", "sweep", "--turns"): ["abc", "-1", "1e9", "0:1e9:1", "2.5", ""],
        ("design", "sweep", "--pressure-kPa"): ["abc", "700", "-1", "0:600:0.000001"],
        ("design", "sweep", "--r-in-mm"): ["0", "-1", "nan"],
        ("design", "sweep", "--wall-mm"): ["0", "-3", "inf"],
        ("design", "sweep", "--length-mm"): ["0", "1e12"],
        ("design", "sweep", "--materials"): ["Unobtainium", ",", ""],
        ("design", "fem", "--pressure-kPa"): ["abc", "700", "0:600:0.01", "-1"],
        ("design", "fem", "--turns"): ["1e9", "-1", "abc"],
        ("design", "evaluate", "--material"): ["Unobtainium", "", "Ecoflex 00-30"],
        ("control", "simulate", "--targets-mm"): ["abc", "nan", "1e9"],
        ("vision", "measure", "--base-mm"): ["abc", "1", "nan,1", "1,2,3"],
        ("vision", "render", "--color-bgr"): ["abc", "300,0,0", "1,2"],
        ("vision", "calibrate", "--pattern"): ["abc", "0x0", "1e9x6", "9"],
        ("pipeline", "--stages"): ["", ",", "contorl"],
        ("materials", "fit", "--modes"): ["warp", ","],
    }
    base = bases(f)
    base[("design", "fem")] = ["design", "fem", "--out", "fem", "--no-cache"]
    base[("control", "simulate")] = ["control", "simulate", "--scenario", "position"]
    base[("vision", "measure")] = [*base[("vision", "measure")][:3], str(f["calib_huge.json"]),
                                   *base[("vision", "measure")][4:]]  # fmt: skip
    base[("vision", "calibrate")] = ["vision", "calibrate", str(f["text.png"]), "--out", "c.json"]
    base[("pipeline",)] = ["pipeline", "--out", "po"]
    cases = []
    for (*path, flag), vals in lists.items():
        b = list(base[tuple(path)])
        if flag in b:
            i = b.index(flag)
            del b[i : i + 2]
        for v in vals:
            cases.append(Case(f"{' '.join(path)} {flag} {v!r}", [*b, flag, v]))
    # the reproductions that are no single option's bound
    cases += [
        Case("design evaluate wrong-way yarn", ["design", "evaluate", "--material", "PUR", "--turns", "148",
             "--length-mm", "89.16", "--r-out-mm", "9.937", "--r-in-mm", "4.529", "--fiber-diameter-mm", "0.111"]),
        Case("design evaluate r-in above r-out", ["design", "evaluate", "--r-in-mm", "9", "--r-out-mm", "8"]),
        Case("design evaluate 1e4 turns on 10 mm", ["design", "evaluate", "--turns", "10000", "--length-mm", "10"]),
        Case("control simulate repeats without position", ["control", "simulate", "--scenario", "chirp",
                                                           "--repeats", "5"]),
        Case("app max-upload inf", ["app", "--max-upload-mb", "inf"]),
        Case("rig check on a port that is not there", ["rig", "check", "--port", "/dev/no-such-tty"]),
        Case("rig run on a port that is not there", ["rig", "run", "--port", "/dev/no-such-tty", "--experiment",
                                                     "chirp", "--db", "r.db", "--out", "rr"]),
        Case("rig run --design damaged", ["rig", "run", "--port", "emulator", "--experiment", "chirp", "--design",
                                          str(f["broken.json"]), "--db", "r.db", "--out", "rr"]),
        Case("rig run --silence not START:S", ["rig", "run", "--port", "emulator", "--experiment", "chirp",
                                               "--silence", "abc", "--db", "r.db", "--out", "rr"]),
    ]  # fmt: skip
    return cases


#: a figure of what a request would take, as :mod:`hea_core.sizes` words it ("about 179 GiB", "about 3 h")
FIGURE = re.compile(r"about \d[\d.e+]* (MiB|GiB|TiB|PiB|EiB|s|min|h|days|years)\b")


def size_cases(f: dict) -> list[tuple[Case, str]]:
    """Sizes refused past the parser (products of lists, a design's mesh, a file's image size), each with
    the option or field its message must name beside the figure of what the request would take."""
    fem = ["design", "fem", "--out", "fem", "--no-cache", "--pressure-kPa", "0:100:50"]
    return [
        (Case("size: sweep turns x pressures", ["design", "sweep", "--turns", "0:20000:1", "--pressure-kPa",
                                                "0:600:1", "--out", "sw.csv"]), "--turns"),
        (Case("size: sweep lengths x turns", ["design", "sweep", "--turns", "0:20000:1", "--length-mm", "100:200:1",
                                              "--out", "sw.csv"]), "--length-mm"),
        (Case("size: fem sweep designs x pressures", [*fem, "--turns", "0:20000:1", "--materials", "PDMS,NR"]),
         "--turns"),
        (Case("size: fem mesh of a 2 m tube", [*fem, "--length-mm", "2000", "--mesh", "fine", "--element",
                                               "quadratic"]), "--mesh"),
        (Case("size: surface mesh of 20000 turns on 2 m", ["design", "mesh", "--length-mm", "2000", "--turns",
                                                           "20000", "--fiber-diameter-mm", "0.05", "--out", "m.stl"]),
         "--turns"),
        (Case("size: scenario log of 1e7 s", ["control", "simulate", "--scenario", "chirp", "--duration-s", "1e7"]),
         "--duration-s"),
        (Case("size: calibration image_size 100000x100000", ["vision", "render", "--calib", str(f["calib_huge.json"]),
                                                             "--angle-deg", "60", "--out", "r.png"]), "image_size"),
        (Case("size: vision loop of 600000 frames", ["pipeline", "--config", str(f["loop_huge.toml"]), "--out",
                                                     "po"]), "fps x duration_s"),
        (Case("size: pipeline log of 1e7 s", ["pipeline", "--config", str(f["duration_huge.toml"]), "--out", "po"]),
         "[control].duration_s"),
        (Case("size: image header 20000x20000", ["vision", "calibrate", str(f["bomb.png"]), "--out", "c.json"]),
         "bomb.png"),
    ]  # fmt: skip


def sized_options() -> list[tuple[str, str]]:
    """``(case name, flag)`` of the above-the-maximum case of every option whose bound states a cost."""
    out = []
    for path, p in sorted(_commands().items()):
        for a in p._actions:
            t = a.type
            if isinstance(t, Bounded) and t.maximum is not None and (t.memory or t.seconds or t.disk):
                flag = next(o for o in a.option_strings if o.startswith("--"))
                out.append((f"{' '.join(path)} {flag} {f'{t.maximum * 10 + 10:g}'!r}", flag))
    return out


def all_cases(f: dict) -> list[Case]:
    return option_cases(f) + file_cases(f) + value_cases(f) + [c for c, _ in size_cases(f)]


# --- running --------------------------------------------------------------------------------------------
class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang


def run_case(case: Case, folder: Path) -> tuple[str, str]:
    """``(class, stderr)`` of one case run in ``folder`` (empty; the working directory meanwhile)."""
    folder.mkdir(parents=True, exist_ok=True)
    cwd = os.getcwd()
    err, out = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(LIMIT_S)
    kind = None
    try:
        os.chdir(folder)
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            rc = main(case.argv)
    except _Hang:
        kind, rc = "hang", None
    except SystemExit as exc:  # --help and the like: not a refusal
        rc = exc.code
    except BaseException as exc:  # any escape is the finding
        kind, rc = "traceback", None
        err.write(f"{type(exc).__name__}: {exc}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
        os.chdir(cwd)
    text = err.getvalue()
    # status lines (an ingest's per-file report, progress) may come first; the error is one line of its own
    lines = [ln for ln in text.strip().splitlines() if ": error: " in ln or ": failed: " in ln]
    left = sorted(p.name for p in folder.iterdir())
    if kind is None:
        if "Traceback" in text:
            kind = "traceback"
        elif rc == 0:
            kind = "silent"
        elif left:
            kind = "partial"
        elif len(lines) != 1:
            kind = "unclear"
        else:
            kind = "clear"
    shutil.rmtree(folder, ignore_errors=True)
    return kind, " | ".join(lines)[:300] + (f" [left: {', '.join(left)}]" if left else "")


def run_all(root: Path) -> dict[str, list]:
    """Every case, grouped by class: ``{class: [(case name, stderr), ...]}``."""
    import warnings

    files = make_files(root / "files")
    out: dict[str, list] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for i, c in enumerate(all_cases(files)):
            t0 = time.perf_counter()
            kind, msg = run_case(c, root / f"case{i}")
            TIMES[c.name] = time.perf_counter() - t0
            out.setdefault(kind, []).append((c.name, msg))
    return out


#: seconds each case of the last :func:`run_all` took
TIMES: dict[str, float] = {}


if __name__ == "__main__":  # pragma: no cover - the README's counts
    import tempfile

    os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[2] / ".numba-cache"))
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        res = run_all(Path(d))
    n = sum(len(v) for v in res.values())
    print(
        f"{n} cases in {time.perf_counter() - t0:.1f} s: " + ", ".join(f"{k} {len(v)}" for k, v in sorted(res.items()))
    )
    slow = sorted(TIMES.items(), key=lambda kv: -kv[1])[:12]
    print("slowest: " + "; ".join(f"{k} {v:.2f} s" for k, v in slow))
    for k, v in sorted(res.items()):
        if k != "clear" or "-v" in sys.argv:
            for name, msg in v:
                print(f"{k:9s} {name}: {msg}")
