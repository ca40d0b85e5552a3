"""The host's byte links to the device and the camera: a serial port (pyserial; a pty path works too), a
plain path for the camera (the emulator's named pipe, or a pty), and the in-process lockstep link to an
:class:`rig.emulator.Emulator`.

A link has ``write(data)``, ``read(timeout_s) -> bytes`` (what arrived, waiting at most ``timeout_s``; b""
when nothing did) and ``close()``; a link that has gone raises :class:`LinkLost`.
"""

from __future__ import annotations

import os
import select

from hea_core.errors import HEAError, InputError

DEFAULT_BAUD = 1_000_000
#: bytes a camera read takes at most (a few rendered frames)
MAX_READ = 1 << 20


class LinkLost(HEAError):
    """The device's or camera's link went away (cable pulled, emulator stopped)."""


class SerialLink:
    """USB serial (8N1, default 1 000 000 baud) through pyserial."""

    def __init__(self, port: str, baud: int = DEFAULT_BAUD):
        import serial

        try:
            self.ser = serial.Serial(port, baudrate=baud, timeout=0, write_timeout=0.05)
        except (serial.SerialException, OSError) as e:
            raise InputError(f"cannot open serial port {port!r}: {e}", column="--port") from None
        self.ser.reset_input_buffer()  # what the device sent before this host: not this connection's
        self.port = port

    def write(self, data: bytes) -> None:
        import serial

        try:
            self.ser.write(data)
        except serial.SerialTimeoutException:
            pass  # the device is not reading: its watchdog acts; the frame counts as lost on its side
        except (serial.SerialException, OSError) as e:
            raise LinkLost(f"{self.port}: write failed: {e}") from None

    def read(self, timeout_s: float) -> bytes:
        import serial

        try:
            r, _, _ = select.select([self.ser.fileno()], [], [], max(0.0, timeout_s))
            if not r:
                return b""
            n = self.ser.in_waiting
            data = self.ser.read(max(n, 1))
        except (serial.SerialException, OSError, TypeError) as e:
            raise LinkLost(f"{self.port}: read failed: {e}") from None
        return data

    def close(self) -> None:
        self.ser.close()


class FdLink:
    """A readable path opened non-blocking (the emulator's camera pipe); a read takes all that is there."""

    def __init__(self, path: str):
        try:
            self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        except OSError as e:
            raise InputError(f"cannot open camera channel {path!r}: {e}", column="--camera-port") from None
        try:
            import tty

            tty.setraw(self.fd)
        except Exception:
            pass
        self.path = path

    def write(self, data: bytes) -> None:
        os.write(self.fd, data)

    def read(self, timeout_s: float) -> bytes:
        r, _, _ = select.select([self.fd], [], [], max(0.0, timeout_s))
        if not r:
            return b""
        out = bytearray()
        while len(out) < MAX_READ:
            try:
                chunk = os.read(self.fd, 1 << 16)
            except BlockingIOError:
                break
            except OSError as e:
                raise LinkLost(f"{self.path}: {e}") from None
            if not chunk:
                break
            out += chunk
        return bytes(out)

    def close(self) -> None:
        os.close(self.fd)


class LockstepLink:
    """The host's link to an in-process emulator without a clock: each ``read`` is one device tick.

    Deterministic and as fast as the code runs (tests and the offline comparison); the real-time path is
    :func:`rig.emulator.serve` behind a pty.
    """

    def __init__(self, emulator):
        self.emu = emulator
        self._pending = bytearray()
        self.camera = CameraBuffer()

    def write(self, data: bytes) -> None:
        self._pending += data

    def clock(self) -> float:
        """Device time (s): the lockstep run's clock."""
        return self.emu.dev.tick_start_us * 1e-6

    def read(self, timeout_s: float) -> bytes:
        data = bytes(self._pending)
        self._pending.clear()
        out, cam = self.emu.step(data)
        self.camera.buf += cam
        return out

    def close(self) -> None:
        pass


class CameraBuffer:
    """The camera side of a :class:`LockstepLink` (filled as the emulator steps)."""

    def __init__(self) -> None:
        self.buf = bytearray()

    def read(self, timeout_s: float) -> bytes:
        data = bytes(self.buf)
        self.buf.clear()
        return data

    def write(self, data: bytes) -> None:
        pass

    def close(self) -> None:
        pass
