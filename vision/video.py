"""Frame sources (video file, folder or list of images) and tracking the tube through them.

Tracking carries explicit state from frame to frame, nothing hidden: the colour model found on the first
good frame (so the tube's colour is not searched for again), and the previous frame's region of interest
(its centreline's box plus a margin), inside which the colour model is re-learnt after a failed frame.
The centreline march itself only samples pixels along the tube, a few thousand per frame. A frame that
cannot be measured is kept in the track with ``ok = False`` and its flag; the track goes on.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from hea_core.errors import DataFormatError, InputError
from vision import imagefile

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm"}
COLUMNS = [
    "frame",
    "time_s",
    "tip_x_mm",
    "tip_y_mm",
    "angle_deg",
    "curvature_1_per_m",
    "arc_length_mm",
    "ok",
    "flags",
    "free_angle_deg",
    "fit_rms_mm",
]


def is_image_path(path) -> bool:
    return Path(path).suffix.lower() in IMAGE_SUFFIXES


def read_image(path) -> np.ndarray:
    """BGR uint8 image; raises InputError (missing) or DataFormatError (unreadable, or a header declaring
    more than :data:`vision.imagefile.MAX_PIXELS`) naming the file."""
    return imagefile.read_image(path)


def frames(source, fps: float = 30.0):
    """Yield ``(index, time_s, image_or_None, name)`` from a video file, a folder of images (sorted by
    name) or a list of image paths. Images in a folder or list are ``1/fps`` s apart; a video's own
    timestamps are used when it has them. An unreadable image yields ``None`` (marked, not fatal)."""
    import cv2

    if isinstance(source, (list, tuple)):
        paths = [Path(p) for p in source]
    else:
        src = Path(source)
        if src.is_dir():
            paths = sorted(p for p in src.iterdir() if is_image_path(p))
            if not paths:
                raise InputError("no images in the folder", file=src)
        elif not src.exists():
            raise InputError("not found", file=src)
        elif is_image_path(src):
            paths = [src]
        else:
            cap = cv2.VideoCapture(str(src))
            if not cap.isOpened():
                raise DataFormatError("cannot open as a video", file=src)
            w, h = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
            problem = imagefile.size_problem(w, h)
            if problem:
                cap.release()
                raise DataFormatError(problem.replace("the image is", "the video's frames are", 1), file=src)
            vfps = cap.get(cv2.CAP_PROP_FPS) or fps
            i = 0
            try:
                while True:
                    ok, img = cap.read()
                    if not ok:
                        break
                    ms = cap.get(cv2.CAP_PROP_POS_MSEC)
                    t = ms / 1e3 if ms and ms > 0 else i / vfps
                    yield i, t, img, f"{src.name}#{i}"
                    i += 1
            finally:
                cap.release()
            if i == 0:
                raise DataFormatError("video has no readable frames", file=src)
            return
    for i, p in enumerate(paths):
        try:
            img = read_image(p)
        except InputError:
            img = None
        yield i, i / fps, img, str(p)


def count_frames(source) -> int | None:
    """Number of frames when cheap to know (folders, lists, videos with a frame count)."""
    import cv2

    if isinstance(source, (list, tuple)):
        return len(source)
    src = Path(source)
    if src.is_dir():
        return sum(1 for p in src.iterdir() if is_image_path(p))
    if is_image_path(src):
        return 1
    cap = cv2.VideoCapture(str(src))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) if cap.isOpened() else 0
    cap.release()
    return n or None


def track(
    source,
    calib,
    base_mm,
    axis_deg,
    plane_offset_mm,
    length_mm=170.0,
    radius_mm=8.0,
    *,
    color=None,
    background=None,
    fps: float = 30.0,
    progress: bool = True,
    on_frame=None,
):
    """Measure every frame; returns ``(DataFrame with COLUMNS, measurements, stats)``.

    ``on_frame(done, total)``, when given, is called after each frame (``total`` None when the source's
    length is not known in advance): a progress hook for callers other than the terminal.

    ``stats`` holds ``frames``, ``ok_frames``, ``seconds`` (measurement time only), ``first_frame_s`` and
    ``fps`` (frames per second of measurement after the first frame, which also loads the compiled
    kernels and learns the tube's colour). ``progress``: a bar on stderr when it is a terminal (or with
    ``HEA_PROGRESS=1``); False keeps it quiet (``--json``).
    """
    import pandas as pd

    from hea_core.progress import bar as progress_bar
    from vision.measure import failed, make_model, measure

    rows, ms, busy = [], [], []
    model = None
    roi = None
    total = count_frames(source)
    bar = progress_bar(total, "measure", unit="frame", enabled=None if progress else False)
    try:
        for i, t, img, name in frames(source, fps):
            t0 = time.perf_counter()
            if img is None:
                m = failed("unreadable")
            else:
                m = None
                try:
                    m = measure(
                        img,
                        calib,
                        base_mm,
                        axis_deg,
                        plane_offset_mm,
                        length_mm,
                        radius_mm,
                        color=color,
                        background=background,
                        model=model,
                        where=name,
                    )
                except InputError as exc:
                    if model is not None:
                        # re-learn the colour inside the last region of interest, once
                        try:
                            sub = img if roi is None else _crop_model_source(img, roi)
                            model2 = make_model(sub, color=color, background=_crop_bg(background, roi), where=name)
                            m = measure(
                                img,
                                calib,
                                base_mm,
                                axis_deg,
                                plane_offset_mm,
                                length_mm,
                                radius_mm,
                                model=model2,
                                where=name,
                            )
                        except InputError:
                            m = failed("no_tube")
                    else:
                        if isinstance(exc, DataFormatError):
                            raise
                        m = failed("no_tube")
                if m.ok and m.model is not None:
                    model, roi = m.model, m.roi
            busy.append(time.perf_counter() - t0)
            d = m.to_dict()
            rows.append(
                {"frame": i, "time_s": t, **{k: d[k] for k in COLUMNS if k in d}, "flags": ";".join(d["flags"])}
            )
            ms.append(m)
            bar.update(1)
            if on_frame is not None:
                on_frame(len(rows), total)
    finally:
        bar.close()
    df = pd.DataFrame(rows, columns=COLUMNS)
    n = len(rows)
    # the first frame also loads the compiled kernels and learns the colour: left out of the rate
    steady = busy[1:] if n > 1 else busy
    sec = float(sum(steady))
    stats = {
        "frames": n,
        "ok_frames": int(df["ok"].sum()) if n else 0,
        "seconds": float(sum(busy)),
        "first_frame_s": busy[0] if busy else None,
        "fps": (len(steady) / sec) if sec > 0 else None,
    }
    return df, ms, stats


def _crop_model_source(img, roi):
    x0, y0, x1, y1 = roi
    out = np.zeros_like(img)
    out[y0:y1, x0:x1] = img[y0:y1, x0:x1]
    return out


def _crop_bg(bg, roi):
    if bg is None or roi is None:
        return bg
    return _crop_model_source(bg, roi)


def write_track(df, path) -> Path:
    """Write the track as CSV or Parquet (by suffix), atomically (temp file, then rename)."""
    from hea_core.atomic import write_table

    return write_table(df, path)
