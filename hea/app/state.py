"""What the running app holds: its store, output folder, job runner, uploads and server-side objects.

Pages keep only tokens (random ids) in the browser; the objects they stand for (a calibration, an
uploaded frame, a design document) stay here, so nothing the browser sends is ever taken as a path or
as code.
"""

from __future__ import annotations

import secrets
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

from hea.app.jobs import JobRunner
from hea.app.uploads import Uploads
from hea_core.errors import InputError


class Registry:
    """Server-side objects by random token, the last ``keep`` of them."""

    def __init__(self, keep: int = 128):
        self._d: OrderedDict[str, object] = OrderedDict()
        self._lock = threading.Lock()
        self._keep = keep

    def put(self, obj, token: str | None = None) -> str:
        token = token or secrets.token_hex(12)
        with self._lock:
            self._d[token] = obj
            self._d.move_to_end(token)
            while len(self._d) > self._keep:
                self._d.popitem(last=False)
        return token

    def get(self, token, what: str = "object"):
        with self._lock:
            obj = self._d.get(token) if isinstance(token, str) else None
        if obj is None:
            raise InputError(f"the {what} is no longer on the server (it was replaced or the app restarted); redo it")
        return obj


@dataclass
class AppState:
    db: Path
    out: Path
    jobs: JobRunner
    uploads: Uploads
    objects: Registry = field(default_factory=Registry)
    #: the Bench page's latest ingest jobs, oldest first (its "Earlier uploads")
    recent_ingests: list[str] = field(default_factory=list)

    @property
    def app_design_path(self) -> Path:
        """Where the Design page writes the chosen design.json (read by the Drive page and the CLI)."""
        return self.out / "app" / "design.json"

    @property
    def demo_design_path(self) -> Path:
        """The design.json that ``make demo`` (``hea pipeline``) writes."""
        return self.out / "design" / "design.json"

    def close(self) -> None:
        self.jobs.shutdown()
        self.uploads.close()
