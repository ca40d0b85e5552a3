"""An emulator started by a host ends with that host, however the host ends (``--with-parent``).

A host killed with ``kill -9`` (or an app that crashed) used to leave its emulator, and a render camera's
process, running for nobody.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

HOST = (
    "from rig.session import start_emulator; import time; "
    "p, d, c = start_emulator(['--camera', 'off']); print(p.pid, flush=True); time.sleep(120)"
)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_an_emulator_ends_when_the_host_that_started_it_is_killed():
    host = subprocess.Popen([sys.executable, "-c", HOST], stdout=subprocess.PIPE, text=True)
    try:
        emu = int(host.stdout.readline())
        assert _alive(emu)
        os.kill(host.pid, signal.SIGKILL)
        host.wait(10)
        end = time.monotonic() + 20
        while _alive(emu) and time.monotonic() < end:
            time.sleep(0.05)
        assert not _alive(emu), "the emulator outlived the host that started it"
    finally:
        host.kill()
        host.stdout.close()
