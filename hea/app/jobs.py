"""Background jobs: long work (a sweep, a drive scenario, a batch of frames) off the request threads.

A small pool of worker threads in the server process runs the jobs; each page keeps only the job's id
and polls :meth:`JobRunner.status` (a ``dcc.Interval``) for its progress, so no request waits for the
work and two browser tabs' jobs run side by side. Threads rather than Dash's background callbacks
(diskcache + one process per call): a job's result (a sweep table, meshes, a design document) stays in
memory for the page's figures and downloads instead of being pickled through a disk cache, the compiled
numba kernels and loaded models stay warm across jobs, and the app needs no extra dependency. Python
switches between threads every few milliseconds and numpy, OpenCV and SQLite release the interpreter in
their loops, so pages stay responsive while a job runs (``perf/bench_app.py`` measures a page load while a
sweep runs); a compiled numba kernel holds the interpreter for the length of one call.

A job function is called as ``fn(progress, *args, **kwargs)``; ``progress(fraction, text)`` reports
(``fraction`` in 0..1, or None when unknown: the page then shows an indeterminate bar). Errors become the
CLI's one line (``error: ...`` for bad input, ``failed: ...`` for a model or store failure); anything else
is logged with its traceback on the server's stderr and shown as one line, never as a traceback.
"""

from __future__ import annotations

import sys
import threading
import time
import traceback
import uuid
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

from hea.app.messages import error_line, one_line
from hea_core.errors import HEAError


@dataclass
class Job:
    id: str
    label: str
    state: str = "queued"  # queued, running, done, error
    fraction: float | None = 0.0
    text: str = "waiting for a worker"
    error: str | None = None
    result: object = field(default=None, repr=False)
    submitted: float = field(default_factory=time.monotonic)
    started: float | None = None
    finished: float | None = None

    def elapsed_s(self) -> float:
        if self.started is None:
            return 0.0
        return (self.finished or time.monotonic()) - self.started


class JobRunner:
    """A thread pool with job ids, progress and the last ``keep`` jobs' results.

    ``cache_key`` (optional, hashable) makes a job reusable: submitting the same key again while the
    earlier job is queued, running or done returns that job's id (for pure functions of their inputs).
    """

    def __init__(self, workers: int = 2, keep: int = 64):
        self.workers = int(workers)
        self._pool = ThreadPoolExecutor(max_workers=self.workers, thread_name_prefix="hea-app-job")
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._keys: dict = {}
        self._lock = threading.Lock()
        self._keep = int(keep)

    def submit(self, label: str, fn, *args, cache_key=None, **kwargs) -> str:
        with self._lock:
            if cache_key is not None:
                jid = self._keys.get(cache_key)
                if jid in self._jobs and self._jobs[jid].state != "error":
                    self._jobs.move_to_end(jid)
                    return jid
            job = Job(uuid.uuid4().hex, label)
            self._jobs[job.id] = job
            if cache_key is not None:
                self._keys[cache_key] = job.id
            while len(self._jobs) > self._keep:
                old, _ = self._jobs.popitem(last=False)
                self._keys = {k: v for k, v in self._keys.items() if v != old}
        self._pool.submit(self._run, job, fn, args, kwargs)
        return job.id

    def _run(self, job: Job, fn, args, kwargs) -> None:
        def progress(fraction=None, text=""):
            job.fraction = None if fraction is None else min(max(float(fraction), 0.0), 1.0)
            job.text = str(text)

        job.state, job.started, job.text = "running", time.monotonic(), "running"
        try:
            job.result = fn(progress, *args, **kwargs)
            job.fraction, job.state = 1.0, "done"
        except HEAError as exc:
            job.error, job.state = error_line(exc), "error"
        except (FileNotFoundError, IsADirectoryError, PermissionError) as exc:
            job.error, job.state = f"error: {exc.filename or ''}: {exc.strerror}", "error"
        except Exception as exc:
            sys.stderr.write(f"hea app: job {job.label} ({job.id}) failed:\n{traceback.format_exc()}")
            job.error = f"failed: unexpected {type(exc).__name__}: {one_line(exc)} (details on the console)"
            job.state = "error"
        finally:
            job.finished = time.monotonic()

    def get(self, job_id) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id) if isinstance(job_id, str) else None

    def status(self, job_id) -> dict | None:
        j = self.get(job_id)
        if j is None:
            return None
        return {
            "id": j.id,
            "label": j.label,
            "state": j.state,
            "fraction": j.fraction,
            "text": j.text,
            "error": j.error,
            "elapsed_s": round(j.elapsed_s(), 2),
        }

    def result(self, job_id):
        j = self.get(job_id)
        return None if j is None or j.state != "done" else j.result

    def wait(self, job_id, timeout_s: float = 60.0) -> dict | None:
        """Block until the job ends (for tests and benchmarks); returns its status."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout_s:
            s = self.status(job_id)
            if s is None or s["state"] in ("done", "error"):
                return s
            time.sleep(0.01)
        return self.status(job_id)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
