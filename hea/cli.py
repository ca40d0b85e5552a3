"""The ``hea`` command line: a thin shell over the library.

Each top-level command is registered by its package's ``cli`` module, which exposes
``register(subparsers)`` and adds a parser whose ``func(args) -> int`` does the job. Those modules import
heavy libraries inside their functions, so ``hea --help`` stays fast.

Exit codes: 0 success, 2 bad input (one line on stderr naming file/row/parameter; no traceback),
1 a model or store failure, 141 stdout closed by its reader (``hea ... | head -1``; quiet).
"""

from __future__ import annotations

import argparse
import functools
import importlib
import os
import re
import sys
import warnings

from hea import __version__
from hea_core.cliargs import NEGATIVE_VALUE
from hea_core.errors import HEAError, InputError, ParameterError
from hea_core.numbacache import set_default_cache_dir

#: command -> (module providing register(), one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "materials": ("elastomers.cli", "elastomer library, Shore A -> modulus, hyperelastic fits"),
    "bench": ("bench.cli", "ingest, validate, store and fit load-cell and bending tests"),
    "design": ("actuator_design.cli", "fiber-reinforced actuator model, sweeps, chosen design, meshes"),
    "control": ("control.cli", "digital hydraulic drive simulation and the paper's controllers"),
    "vision": ("vision.cli", "camera calibration, tube measurement, ground-truth renderer"),
    "rig": ("rig.cli", "run the bench through its device (serial) or the emulator: experiments, self-test"),
    "report": ("hea.report_cli", "HTML reports (materials comparison)"),
    "pipeline": ("hea.pipeline_cli", "the main job: bench data -> design -> drive -> vision loop -> report"),
    "app": ("hea.app.cli", "interactive web app: bench, materials, design, drive, vision"),
}


def _not_yet(name: str, help_: str, sub) -> None:
    p = sub.add_parser(name, help=f"{help_} (not yet available)")
    p.set_defaults(func=lambda args: _unavailable(name))


def _unavailable(name: str) -> int:
    sys.stderr.write(f"hea {name}: not yet available in this version\n")
    return 2


class OneLineParser(argparse.ArgumentParser):
    """argparse parser whose usage errors are one line on stderr and exit code 2."""

    def error(self, message: str):
        # "argument --turns: -3: ..." (a declared bound, hea_core.cliargs) reads "--turns -3: ...", the form
        # of every other message naming an option as typed; argparse's own ("argument --rule: invalid
        # choice ...") reads "--rule: invalid choice ..."
        m = re.match(r"argument (--[\w-]+)(?:/-\w)?: (.*)$", message, re.S)
        if m:
            flag, rest = m.groups()
            message = f"{flag} {rest}" if re.match(r"\S+: ", rest) else f"{flag}: {rest}"
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def _parse_optional(self, arg_string):
        # argparse before Python 3.13 takes "-50,100" (anything but a plain negative number) for an
        # option, so "--pressure-kPa -50,100" failed with "expected one argument"; no option of ours
        # starts with "-<digit>", so such a token is always a value (hea_core.cliargs then checks it)
        if NEGATIVE_VALUE.match(arg_string):
            return None
        return super()._parse_optional(arg_string)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="hea",
        description="Hydraulic elastomer actuator toolkit (materials, design, bench, control, vision).",
        epilog="examples:\n"
        "  hea pipeline --out out/          the main job (what `make demo` runs): out/index.html\n"
        "  hea design evaluate --json       one design's bending, force and tip at 50-200 kPa\n"
        "  hea COMMAND --help               a command's subcommands; add SUBCOMMAND for its options\n"
        "The README's tour runs every command in order.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"hea-toolkit {__version__}")
    parser.add_argument("--traceback", action="store_true", help="show Python tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_) in COMMANDS.items():
        try:
            mod = importlib.import_module(module)
            register = mod.register
        except (ImportError, AttributeError):
            _not_yet(name, help_, sub)
            continue
        register(sub)
        group = sub.choices.get(name)
        if group is not None and not group.description:
            # `hea GROUP --help` opens with the line `hea --help` shows for it
            group.description = help_[0].upper() + help_[1:] + "."
    return parser


#: exit code when the reader of stdout went away (``hea ... | head -1``): 128 + SIGPIPE, what the shell
#: reports for a Unix tool that SIGPIPE ended (``seq 1000000 | head -1`` under ``set -o pipefail``), so
#: scripts can still tell "output cut short" from "all written" (0 would claim the latter)
EXIT_BROKEN_PIPE = 128 + 13


def main(argv: list[str] | None = None) -> int:
    """Run ``hea``; returns the exit code.

    numba's compiled kernels are cached on disk wherever ``hea`` is run from: ``NUMBA_CACHE_DIR`` defaults
    to the checkout's ``.numba-cache/`` (or the user's cache folder for a wheel install;
    :func:`hea_core.numbacache.default_cache_dir`), set here before any command imports numba.

    A closed stdout (the reader exited, as ``head`` does) ends the command quietly with
    :data:`EXIT_BROKEN_PIPE`: no traceback, and stdout pointed at the null device so that the interpreter's
    final flush cannot complain either (Python's own recipe, "Note on SIGPIPE" in the ``signal`` docs).
    """
    set_default_cache_dir()
    try:
        try:
            return _main(argv)
        finally:
            # inside the try: a write buffered until exit would otherwise fail in the interpreter's shutdown
            sys.stdout.flush()
    except BrokenPipeError:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):  # stdout without a file descriptor (embedded, captured)
            pass
        return EXIT_BROKEN_PIPE


@functools.cache
def _parser() -> argparse.ArgumentParser:
    """The parser, built once a process (18 ms): parsing leaves it unchanged, and tests call main() often."""
    return build_parser()


def _main(argv: list[str] | None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        if exc.code in (0, None):
            raise  # --help, --version: argparse's own ending
        return int(exc.code)  # a usage error or a declared bound (hea_core.cliargs): its one line is written
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            rc = args.func(args)
        return 0 if rc is None else int(rc)
    except InputError as exc:
        if args.traceback:
            raise
        sys.stderr.write(f"hea {args.command}: error: {_one_line(_as_flag(exc, parser, args))}\n")
        return 2
    except HEAError as exc:
        if args.traceback:
            raise
        sys.stderr.write(f"hea {args.command}: failed: {_one_line(exc)}\n")
        return 1
    except BrokenPipeError:
        raise  # main() ends a closed stdout quietly
    except OSError as exc:
        # any operating-system failure (a missing, unreadable or damaged file, a full or read-only disk) is
        # the user's to fix: one line naming the file (writes already come as OutputError, hea_core.outpath)
        if args.traceback:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        sys.stderr.write(f"hea {args.command}: error: {where}{_one_line(exc.strerror or exc)}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return 130


def _flags_by_dest(parser: argparse.ArgumentParser, present: set) -> dict[str, set]:
    """``{dest: {long option strings}}`` over every (sub)command's options whose dest is in ``present``."""
    out: dict[str, set] = {}
    todo = [parser]
    while todo:
        p = todo.pop()
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                todo.extend(action.choices.values())
            elif action.dest in present:
                out.setdefault(action.dest, set()).update(o for o in action.option_strings if o.startswith("--"))
    return out


def _as_flag(exc: InputError, parser: argparse.ArgumentParser, args) -> InputError:
    """A ParameterError raised by the library under a keyword name (``duration_s``) is reported under the
    command's option (``--duration-s``), which is what the user typed."""
    if not isinstance(exc, ParameterError) or exc.name.startswith("-"):
        return exc
    flags = _flags_by_dest(parser, set(vars(args))).get(exc.name, set())
    if len(flags) != 1:
        return exc
    return ParameterError(next(iter(flags)), exc.value, exc.expected)


def _one_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
