"""The firmware for the real board: the AVR image builds with Debian's avr-gcc and fits the ATmega2560, and
runs in simavr (Debian's AVR simulator) as the host drives it. Skipped, saying which tool is missing, only
where avr-gcc or libsimavr-dev is not installed (.ci/run installs both)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from tests.firmware import fwhost

FLASH_B = 256 * 1024 - 8 * 1024  # the Mega 2560's flash less its 8 KiB bootloader section
RAM_B = 8 * 1024
STACK_RESERVE_B = 2 * 1024  # left for the stack: the deepest path (main loop -> frame -> reply) needs far less

needs_avr = pytest.mark.skipif(
    shutil.which("avr-gcc") is None, reason="avr-gcc not installed (Debian: apt-get install gcc-avr avr-libc)"
)
needs_simavr = pytest.mark.skipif(
    not Path("/usr/include/simavr/sim_avr.h").exists(),
    reason="libsimavr-dev not installed (Debian: apt-get install simavr libsimavr-dev)",
)


@needs_avr
def test_avr_image_builds_and_fits_the_atmega2560():
    elf = fwhost.build("avr") / "hea-fw.elf"
    out = subprocess.run(["avr-size", "-A", str(elf)], check=True, capture_output=True, text=True).stdout
    size = {f[0]: int(f[1]) for f in (line.split() for line in out.splitlines()) if len(f) >= 2 and f[1].isdigit()}
    assert 1000 < size[".text"] + size[".data"] <= FLASH_B
    assert size[".data"] + size[".bss"] <= RAM_B - STACK_RESERVE_B
    assert (fwhost.build("avr") / "hea-fw.hex").read_text().startswith(":")


@needs_avr
@needs_simavr
def test_avr_image_in_simavr_follows_the_commands_and_trips():
    n = 24
    r = fwhost.run_simbench(n, tick_us=5000, samples_per_tick=5)
    assert r["done"] and r["ack"] is not None and r["trip"] is not None
    # power-up: LP pin high (safe), HP low, within the first microseconds after reset
    assert {(p, v) for c, p, v in r["edges"] if c < 16 * 10} == {(0, 0), (1, 1)}
    # each commanded tick changes the bits (HP, LP, none, both, ...): the pins' state after each boundary
    state = {0: 0, 1: 1}
    seen = []
    edges = [e for e in r["edges"] if e[0] >= 16 * 10 and e[0] < r["trip"]]
    bounds = r["boundaries"]
    for b0, b1 in zip(bounds, bounds[1:]):
        changed = [e for e in edges if b0 <= e[0] < b1]
        for _, p, v in changed:
            state[p] = v
        if changed:
            seen.append(state[0] | state[1] << 1)
    assert len(seen) >= n - 2
    order = [0b01, 0b10, 0b00, 0b11]
    body = seen[:-1]  # the last command opens HP whatever the pattern says
    assert all(order[(order.index(a) + 1) % 4] == b for a, b in zip(body, body[1:]))
    # the ADC chain: 5 rows a tick; 2.5 V and 0.6 V of the 5 V reference are 511.5 and 122.8 counts
    rows = [x for x in r["samples"] if x[0] > 1]
    assert rows and all(x[1] == 5 for x in rows)
    before_trip = rows[: n // 2]
    assert all(abs(x[2] - 511.5) <= 1.5 and abs(x[3] - 122.8) <= 1.5 and abs(x[4] - 511.5) <= 1.5 for x in before_trip)
    # overpressure: the safe bits (HP closed, LP open) after the trip, then nothing moves
    after = [e for e in r["edges"] if e[0] >= r["trip"]]
    for _, p, v in after:
        state[p] = v
    assert after and state == {0: 0, 1: 1}


@needs_avr
@needs_simavr
def test_avr_image_in_simavr_goes_safe_when_the_host_falls_silent():
    r = fwhost.run_simbench(12, tick_us=5000, samples_per_tick=5, fault="silence")
    assert r["done"] and r["quiet"] is not None
    after = [e for e in r["edges"] if e[0] > r["quiet"]]  # the last commands' ticks, then the watchdog
    state = {}
    for _, p, v in after:
        state[p] = v
    safe_at = after[-1][0]
    assert state == {0: 0, 1: 1} and [code for code, _ in r["events"]][-1] == 1  # safe bits; EVENT 1, watchdog
    # on the simulated clock: after the watchdog's 50 ms, within one more tick (16 cycles a microsecond)
    assert 50_000 <= (safe_at - r["quiet"]) / 16 <= 50_000 + 5_000
