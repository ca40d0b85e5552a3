"""``hea rig``: drive the bench through its device, or an emulator of it.

    hea rig ports [--json]
    hea rig emulate [--design design.json] [--fixture free|load-cell] [--camera ideal|render|off]
                    [--camera-scale S] [--seed N]
                    [--duration-s S] [--corrupt P] [--loss P] [--silence START:S] [--stuck START]
                    [--offset START:KPA] [--disconnect START] [--leak START:ML_PER_S] [--overpressure START]
                    [--json] [--with-parent]
    hea rig run --port PORT|emulator --experiment chirp|staircase|position|cascade|force-test|bending-test
                [--design design.json] [--duration-s S] --db hea.db --out DIR [--json] [emulator faults]
                [--camera-port PATH]
    hea rig check --port PORT|emulator [--json]

``emulate`` prints the device's pty path (and the camera's named pipe) on its first stdout line and runs until stopped
(or ``--duration-s``); fault times are seconds after the device is first armed. ``run --port emulator``
starts one for the run (with the faults given) and stops it after. A run ends normally on SIGTERM and
with the emergency stop on SIGUSR1 (the app's Stop and EMERGENCY STOP).
"""

from __future__ import annotations

import argparse
import sys

from hea_core.cliargs import bounded, output_folder
from hea_core.output import nan_to_none
from rig.camera import RENDER_SCALE

#: fault start times and emulator durations: at most a day of emulated bench time
DAY_S = 86400.0
SEED = bounded(int, minimum=0, maximum=2**32 - 1)
START = bounded(minimum=0, maximum=DAY_S, unit="s")
PROBABILITY = bounded(minimum=0, maximum=1, why="a probability")


def _log_bytes(duration_s):
    from rig.runlog import log_bytes

    return log_bytes(duration_s)


EXPERIMENTS = ("chirp", "staircase", "position", "cascade", "force-test", "bending-test")

RUN_EPILOG = """examples:
  hea rig run --port emulator --experiment chirp --duration-s 5 --db hea.db --out runs/chirp --json
  hea rig run --port /dev/ttyACM0 --experiment force-test --db hea.db --out runs/force
  hea rig run --port emulator --experiment position --loss 0.01 --corrupt 0.01 --db hea.db --out runs/pos
"""


def _faults(p) -> None:
    g = p.add_argument_group("emulator faults (times in s after the device is first armed)")
    g.add_argument("--corrupt", type=PROBABILITY, default=0.0, help="probability a frame has a flipped bit (each way)")
    g.add_argument("--loss", type=PROBABILITY, default=0.0, help="probability a frame is dropped (each way)")
    g.add_argument("--silence", metavar="START:S", help="host frames dropped for S seconds from START")
    g.add_argument("--stuck", type=START, metavar="START", help="actuator sensor stuck from START")
    g.add_argument("--offset", metavar="START:KPA", help="actuator sensor offset by KPA from START")
    g.add_argument("--disconnect", type=START, metavar="START", help="the link is cut at START")
    g.add_argument("--leak", metavar="START:ML_PER_S", help="a leak of ML_PER_S (at 100 kPa) from START")
    g.add_argument("--overpressure", type=START, metavar="START", help="the tube squeezed above the trip at START")
    g.add_argument("--fault-seed", type=SEED, default=0, dest="fault_seed", help="seed of the link faults")


def _fault_args(args) -> list[str]:
    """The fault options as ``hea rig emulate`` arguments (for ``run --port emulator``)."""
    out = []
    for name in ("corrupt", "loss", "silence", "stuck", "offset", "disconnect", "leak", "overpressure"):
        v = getattr(args, name)
        if v not in (None, 0.0):
            out += [f"--{name}", str(v)]
    return out + ["--fault-seed", str(args.fault_seed)]


def fault_plan(args):
    from rig.faults import FaultPlan, parse_pair

    silence = parse_pair(args.silence, "--silence", "s") if args.silence else None
    offset = parse_pair(args.offset, "--offset", "kPa") if args.offset else None
    leak = parse_pair(args.leak, "--leak", "ml_per_s") if args.leak else None
    return FaultPlan(
        corrupt=args.corrupt,
        loss=args.loss,
        silence_s=silence,
        stuck_s=args.stuck,
        offset=None if offset is None else (offset[0], offset[1] * 1e3),
        disconnect_s=args.disconnect,
        leak=None if leak is None else (leak[0], leak[1] * 1e-6),
        overpressure_s=args.overpressure,
        seed=args.fault_seed,
    ).validate()


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "rig",
        help="run the bench through its device (serial) or the emulator",
        description="Drive the paper's bench: device protocol, emulator, experiments, self-test.",
    )
    sub = p.add_subparsers(dest="rig_command", metavar="SUBCOMMAND")
    fmt = argparse.RawDescriptionHelpFormatter
    ports = sub.add_parser("ports", help="list serial ports")
    ports.add_argument("--json", action="store_true")
    ports.set_defaults(func=_ports)
    e = sub.add_parser("emulate", help="emulate the device and bench behind a pty (prints its path)")
    e.add_argument("--design", help="design.json (default the paper's linear C_A)")
    e.add_argument("--fixture", choices=("free", "load-cell"), default="free", help="tip free or on the load cell")
    e.add_argument("--camera", choices=("ideal", "render", "off"), default="ideal", help="camera side channel")
    e.add_argument(
        "--camera-scale",
        type=bounded(minimum=0.1, maximum=1.0, why="a fraction of the 800x600 camera"),
        default=RENDER_SCALE,
        dest="camera_scale",
        help=f"render camera's resolution as a fraction of 800x600 (default {RENDER_SCALE:g}: 400x300 px, which "
        "renders within the 33 ms frame period; 1 renders the full frame, too slow for 30 frames/s)",
    )
    e.add_argument("--seed", type=SEED, default=0, help="seed of the sensor and camera noise (default 0)")
    e.add_argument(
        "--duration-s",
        type=bounded(above=0, maximum=DAY_S, unit="s", seconds=float, what="emulating {v:g} s in real time"),
        dest="duration_s",
        help="stop after this long (default: run on)",
    )
    e.add_argument("--json", action="store_true", help="the first line is a JSON document with the paths")
    e.add_argument(
        "--with-parent",
        action="store_true",
        help="stop when standard input closes: the program that started the emulator has ended (even killed)",
    )
    _faults(e)
    e.set_defaults(func=_emulate)
    r = sub.add_parser("run", help="run an experiment on the rig", epilog=RUN_EPILOG, formatter_class=fmt)
    r.add_argument("--port", required=True, help="serial port of the device, or 'emulator'")
    r.add_argument("--camera-port", dest="camera_port", help="the camera's side channel (a running emulator's)")
    r.add_argument("--experiment", required=True, choices=EXPERIMENTS)
    r.add_argument("--design", help="design.json (default the paper's linear C_A)")
    r.add_argument(
        "--duration-s",
        type=bounded(
            above=0,
            maximum=3600,
            unit="s",
            disk=_log_bytes,
            what="its log of {v:g} s of 1 kHz samples",
            why="an hour of 1 kHz samples in one run log",
        ),
        dest="duration_s",
        help="length of the experiment (s)",
    )
    r.add_argument("--db", required=True, help="the bench store (SQLite); force and bending tests land there")
    r.add_argument("--out", required=True, type=output_folder(), help="folder for the run's log")
    r.add_argument("--material", default="PDMS", help="the tube's material, for the bench test (default PDMS)")
    r.add_argument(
        "--fiber-turns",
        type=bounded(int, minimum=0, maximum=10000, unit="turns"),
        default=240,
        dest="fiber_turns",
        help="fiber turns (default 240)",
    )
    r.add_argument("--seed", type=SEED, default=0, help="emulator: noise seed")
    r.add_argument("--json", action="store_true")
    _faults(r)
    r.set_defaults(func=_run)
    c = sub.add_parser("check", help="self-test: handshake, loopback latency, noise floor, valve clicks")
    c.add_argument("--port", required=True, help="serial port of the device, or 'emulator'")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=_check)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _ports(args) -> int:
    from serial.tools import list_ports

    from hea_core.output import print_json

    rows = [{"device": q.device, "description": q.description, "hwid": q.hwid} for q in list_ports.comports()]
    if args.json:
        print_json({"ports": rows})
    else:
        for q in rows:
            print(f"{q['device']}\t{q['description']}\t{q['hwid']}")
        if not rows:
            print("no serial ports found (the emulator: hea rig emulate)", file=sys.stderr)
    return 0


def _emulate(args) -> int:
    import json
    import os
    import signal
    import threading
    import time

    from rig.camera import CameraSpec
    from rig.emulator import Emulator, close_fifo, open_fifo, open_pty, print_transition, serve

    emu = Emulator(
        args.design,
        args.fixture,
        fault_plan(args),
        CameraSpec(mode=args.camera, seed=args.seed, scale=args.camera_scale).validate(),
        args.seed,
        on_transition=print_transition,
    )
    # the render camera in its own process, ready before the paths are printed (its first frames would
    # otherwise be dropped while vision loads)
    emu.start_render_worker()
    dev_fd, dev_slave, dev_path = open_pty()
    cam_fd, cam_path = open_fifo() if args.camera != "off" else (None, None)
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *a: stop.update(now=True))
    if args.with_parent:
        # a host that dies without stopping its emulator (kill -9, a crashed app) closes this pipe; an
        # emulator left running would hold a core and its render process for nobody. It runs on for half a
        # second, so the device's watchdog still brings it to its safe state first, as on the bench.
        def watch_parent():
            sys.stdin.buffer.read()
            time.sleep(0.5)
            stop.update(now=True)

        threading.Thread(target=watch_parent, daemon=True).start()
    if args.json:
        print(json.dumps({"device": dev_path, "camera": cam_path}), flush=True)
    else:
        print(dev_path + (f" camera {cam_path}" if cam_path else ""), flush=True)
    try:
        counts = serve(emu, dev_fd, cam_fd, args.duration_s, stop=lambda: stop["now"])
    except KeyboardInterrupt:
        counts = {}
    counts["camera"] = emu.close()
    print(f"emulator: stopped {json.dumps(counts)}", file=sys.stderr, flush=True)
    for fd in (dev_fd, dev_slave):
        os.close(fd)
    if cam_fd is not None:
        close_fifo(cam_fd, cam_path)
    return 0


def _run(args) -> int:
    from hea_core.output import print_json
    from rig.drive import actuator_for
    from rig.runtime import RigFault
    from rig.session import open_links, run_experiment

    fixture = "load-cell" if args.experiment == "force-test" else "free"
    # what the emulator process would refuse is checked here first: a refusal there would leave this host
    # waiting for a device that never answers
    plan = fault_plan(args)
    if args.design is not None:
        actuator_for(args.design)
    extra = [*_fault_args(args), "--seed", str(args.seed)] if args.port == "emulator" else []
    if args.port != "emulator" and plan.any:
        from hea_core.errors import InputError

        raise InputError("fault options act on the emulator only: use --port emulator", column="--port")
    import signal

    from rig.link import FdLink
    from rig.runtime import Host

    links = open_links(args.port, fixture, args.design, extra)
    if args.camera_port:
        links.camera = FdLink(args.camera_port)
    emulated = {"seed": args.seed, "faults": fault_plan(args).to_dict()} if args.port == "emulator" else None
    host = Host(links.device, links.camera)
    # SIGTERM ends the run normally (the device vented, the log complete); SIGUSR1 is the emergency stop
    signal.signal(signal.SIGTERM, lambda *a: setattr(host, "stop_requested", True))
    signal.signal(signal.SIGUSR1, lambda *a: setattr(host, "estop_requested", True))
    try:
        doc = run_experiment(
            links,
            args.experiment,
            args.out,
            db=args.db,
            design=args.design,
            duration_s=args.duration_s,
            material=args.material,
            fiber_turns=args.fiber_turns,
            emulated=emulated,
            host=host,
        )
    except RigFault as e:
        print(f"hea rig run: fault: {e}", file=sys.stderr)
        return 1
    finally:
        links.close()
    if args.json:
        print_json(nan_to_none(doc))
    else:
        m = doc["metrics"]
        print(f"{doc['experiment']}: {doc['status']}, {doc['samples']} samples in {doc['out_dir']}")
        for k in ("rms_error_kPa", "final_error_mm", "latency_p99_ms"):
            if k in m:
                print(f"  {k}: {m[k]:.3g}")
        if doc.get("test_id"):
            print(f"  bench test {doc['test_id']} in {args.db}")
    if doc.get("bench_rejected"):
        print(f"hea rig run: the bench store rejected the test: {doc['bench_rejected']}", file=sys.stderr)
    return 0


def _check(args) -> int:
    from hea_core.output import print_json
    from rig.check import self_test
    from rig.session import open_links

    links = open_links(args.port)
    try:
        rep = self_test(links)
    finally:
        links.close()
    if args.json:
        print_json(nan_to_none(rep))
    else:
        for k, v in rep.items():
            print(f"{k}: {v}")
    return 0 if rep["ok"] else 1
