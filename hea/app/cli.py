"""``hea app``: the interactive web application (imports Dash only when it runs, so ``hea --help`` is fast).

    hea app [--db hea.db] [--out out/] [--port 8050] [--host 127.0.0.1] [--max-upload-mb 200]

Prints the URL and serves until Ctrl-C. A store that does not exist yet is created and filled with the
bundled reference data (synthetic bench set) and the real SRMD tensile tests, and the app says so. An
existing store that lacks some of them (one a tour or a lab filled) gets the missing files added, and the
app says what it held and what it added; ``--no-bundled`` leaves it as it is and says how to fill it.
"""

from __future__ import annotations

from hea_core.cliargs import bounded, output_folder


def _upload_bytes(limit_mb):
    from hea.app.uploads import upload_bytes

    return upload_bytes(limit_mb)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "app",
        help="interactive web app: bench, materials, design, drive, vision",
        description="Serve the interactive web app on a local address until Ctrl-C.",
    )
    p.add_argument("--db", default="hea.db", help="bench store (default hea.db; created and filled on first start)")
    p.add_argument(
        "--out",
        type=output_folder(),
        default="out",
        help="output folder: make demo's results, the app's design.json (default out)",
    )
    p.add_argument(
        "--port",
        type=bounded(int, minimum=0, maximum=65535),
        default=8050,
        help="TCP port (default 8050; 0 picks a free one)",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1, this machine only)")
    p.add_argument(
        "--max-upload-mb",
        type=bounded(
            above=0,
            maximum=10000,
            unit="MB",
            memory=_upload_bytes,
            what="serving an upload of {v:g} MB (its body, its text and its files at once)",
        ),
        default=200.0,
        help="upload size limit per upload (MB, default 200)",
    )
    p.add_argument(
        "--workers", type=bounded(int, minimum=1, maximum=64), default=2, help="background job threads (default 2)"
    )
    p.add_argument(
        "--no-bundled",
        action="store_true",
        help="leave an existing store as it is (by default the bundled data and SRMD tests it lacks are added)",
    )
    p.set_defaults(func=_app)


def _app(args) -> int:
    from pathlib import Path

    from hea_core.errors import ParameterError
    from hea_core.output import info

    if not 0 <= args.port <= 65535:
        raise ParameterError("--port", args.port, "0..65535")
    if not args.max_upload_mb > 0:
        raise ParameterError("--max-upload-mb", args.max_upload_mb, "> 0")
    if args.workers < 1:
        raise ParameterError("--workers", args.workers, ">= 1")
    from hea.app import server
    from hea.app.services.store import create_store, store_counts

    if not server.is_loopback(args.host):
        info(
            f"warning: serving on {args.host}, not this machine only: anyone who reaches port {args.port} can use "
            "the app and upload files (there is no login)"
        )
    server.check_address(args.host, args.port)
    db = Path(args.db)
    if not db.exists():
        info(
            f"{db} does not exist: creating it with the bundled reference data (data/bench, SYNTHETIC) "
            "and the real SRMD tensile tests"
        )
        rep = create_store(db)
        info(f"{db}: {rep['ingested']} files ingested: {_held(store_counts(db))}")
    else:
        _fill(db, info, add=not args.no_bundled)
    app, state = server.create_app(db, args.out, max_upload_mb=args.max_upload_mb, workers=args.workers)
    server.serve(app, state, args.host, args.port, say=info)
    return 0


def _held(c: dict) -> str:
    return f"{c['force']} force and {c['bending']} bending tests (synthetic), {c['tensile']} tensile tests (real)"


def _fill(db, info, add: bool) -> None:
    """Say what an existing store holds; add the bundled files it lacks (unless ``add`` is False)."""
    from hea.app.services.bench import ingest
    from hea.app.services.store import missing_bundled, store_counts

    missing = missing_bundled(db)
    held = _held(store_counts(db))
    if not missing:
        info(f"{db}: {held} (the bundled set and the SRMD tests included)")
        return
    if not add:
        info(
            f"{db}: {held}; it lacks {len(missing)} of the bundled files (data/bench, SRMD): start without "
            f"--no-bundled to add them, or give another --db for a new, full store"
        )
        return
    info(f"{db}: {held}; adding the {len(missing)} bundled files it lacks (data/bench SYNTHETIC, SRMD real)")
    rep = ingest(db, missing)
    if rep["message"]:
        info(f"{db}: {rep['message']}")
    info(f"{db}: now {_held(store_counts(db))}")
