"""Ground-truth renderer: a ray-cast tube of radius r in front of a chessboard, seen by a calibrated camera.

Every (supersampled) pixel's viewing ray is the exact inverse of the camera model in
:mod:`vision.camera` (OpenCV distortion undone iteratively), so the rendered image is consistent with
``cv2.projectPoints`` to far below a pixel. The scene:

* the board, plane z = 0 of the board frame: a chessboard of ``pattern`` inner corners and ``square_mm``
  squares (the square at the first corner's upper left is black), one square of white margin, a grey wall
  beyond;
* the tube: the solid of points within ``radius_mm`` of the centreline (the envelope of spheres centred on
  it), cut flat at both ends by the planes through the end points perpendicular to the end tangents. The
  centreline is a dense polyline; the solid is the union of per-segment finite cylinders and joint
  spheres, each convex piece near an end intersected with that end's half-space, so the first hit along a
  ray is the smallest entry over the pieces. The sagitta of a 1.5 mm chord on the tightest arc rendered
  here (R = 54 mm at 180 deg over 170 mm) is 0.005 mm.

Anti-aliasing: ``supersample`` x ``supersample`` stratified jittered rays per pixel (fixed seed per Scene),
box-averaged. Shading: Lambert's law with an ambient term plus a Blinn-Phong highlight,
``I = albedo * (ka + kd max(0, n.l)) + ks max(0, n.h)^m``; no cast shadows. Then area-averaging of the
supersamples, Gaussian blur (sigma px), additive Gaussian noise (sigma DN), 8-bit quantisation and optional
JPEG compression. All randomness comes from ``seed``. Images are BGR uint8 (OpenCV's order) and are
synthetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from hea_core.errors import ParameterError
from hea_core.sizes import format_bytes
from vision import camera


@njit(cache=True)
def _raycast(dirs, ox, oy, oz, kind, pa, pb, rad, bbox, planes, use_plane, x_off, y_off, tbuf, nbuf):
    """Z-buffer the convex pieces into ``tbuf`` (ray parameter) and ``nbuf`` (unit normal)."""
    for k in range(kind.shape[0]):
        r = rad
        ax, ay, az = pa[k, 0], pa[k, 1], pa[k, 2]
        if kind[k] == 0:
            ux, uy, uz = pb[k, 0] - ax, pb[k, 1] - ay, pb[k, 2] - az
            h = np.sqrt(ux * ux + uy * uy + uz * uz)
            ux /= h
            uy /= h
            uz /= h
        else:
            ux = uy = uz = 0.0
            h = 0.0
        wx, wy, wz = ox - ax, oy - ay, oz - az
        for y in range(bbox[k, 2], bbox[k, 3]):
            for x in range(bbox[k, 0], bbox[k, 1]):
                dx = dirs[y, x, 0]
                dy = dirs[y, x, 1]
                dz = dirs[y, x, 2]
                face = 0  # 0 curved surface, 1 own cap (-u), 2 own cap (+u), 3 start plane, 4 end plane
                if kind[k] == 0:
                    dd = dx * ux + dy * uy + dz * uz
                    ww = wx * ux + wy * uy + wz * uz
                    dpx, dpy, dpz = dx - dd * ux, dy - dd * uy, dz - dd * uz
                    wpx, wpy, wpz = wx - ww * ux, wy - ww * uy, wz - ww * uz
                    qa = dpx * dpx + dpy * dpy + dpz * dpz
                    qb = dpx * wpx + dpy * wpy + dpz * wpz
                    qc = wpx * wpx + wpy * wpy + wpz * wpz - r * r
                    if qa < 1e-18:
                        if qc > 0:
                            continue
                        tin, tout = -1e30, 1e30
                    else:
                        disc = qb * qb - qa * qc
                        if disc <= 0:
                            continue
                        sq = np.sqrt(disc)
                        tin = (-qb - sq) / qa
                        tout = (-qb + sq) / qa
                    # slab 0 <= ww + t dd <= h
                    if abs(dd) < 1e-18:
                        if ww < 0 or ww > h:
                            continue
                    else:
                        t0 = (0.0 - ww) / dd
                        t1 = (h - ww) / dd
                        f0 = 1
                        if t0 > t1:
                            t0, t1 = t1, t0
                            f0 = 2
                        if t0 > tin:
                            tin = t0
                            face = f0
                        if t1 < tout:
                            tout = t1
                else:
                    qb = wx * dx + wy * dy + wz * dz
                    qa = dx * dx + dy * dy + dz * dz
                    qc = wx * wx + wy * wy + wz * wz - r * r
                    disc = qb * qb - qa * qc
                    if disc <= 0:
                        continue
                    sq = np.sqrt(disc)
                    tin = (-qb - sq) / qa
                    tout = (-qb + sq) / qa
                # end half-spaces: start keeps (X - p0).n0 >= 0, end keeps (X - p1).n1 <= 0
                for j in range(2):
                    if not use_plane[k, j]:
                        continue
                    px, py, pz = planes[j, 0], planes[j, 1], planes[j, 2]
                    nx, ny, nz = planes[j, 3], planes[j, 4], planes[j, 5]
                    sgn = 1.0 if j == 0 else -1.0
                    s = sgn * ((ox - px) * nx + (oy - py) * ny + (oz - pz) * nz)
                    e = sgn * (dx * nx + dy * ny + dz * nz)
                    # keep s + t e >= 0
                    if abs(e) < 1e-18:
                        if s < 0:
                            tin = 1e30
                        continue
                    tb = -s / e
                    if e > 0:
                        if tb > tin:
                            tin = tb
                            face = 3 + j
                    elif tb < tout:
                        tout = tb
                if tin >= tout or tin <= 0:
                    continue
                yy = y - y_off
                xx = x - x_off
                if tin < tbuf[yy, xx]:
                    tbuf[yy, xx] = tin
                    hx, hy, hz = ox + tin * dx, oy + tin * dy, oz + tin * dz
                    if face == 0:
                        cx, cy, cz = hx - ax, hy - ay, hz - az
                        if kind[k] == 0:
                            c = cx * ux + cy * uy + cz * uz
                            cx, cy, cz = cx - c * ux, cy - c * uy, cz - c * uz
                        nrm = np.sqrt(cx * cx + cy * cy + cz * cz)
                        nbuf[yy, xx, 0] = cx / nrm
                        nbuf[yy, xx, 1] = cy / nrm
                        nbuf[yy, xx, 2] = cz / nrm
                    elif face == 1 or face == 2:
                        sg = -1.0 if face == 1 else 1.0
                        nbuf[yy, xx, 0] = sg * ux
                        nbuf[yy, xx, 1] = sg * uy
                        nbuf[yy, xx, 2] = sg * uz
                    else:
                        sg = -1.0 if face == 3 else 1.0
                        nbuf[yy, xx, 0] = sg * planes[face - 3, 3]
                        nbuf[yy, xx, 1] = sg * planes[face - 3, 4]
                        nbuf[yy, xx, 2] = sg * planes[face - 3, 5]


#: peak memory of building a Scene, per supersampled ray (bytes; about fifteen float64 per ray: the ray
#: grid, its directions, the board hits and their shading)
BYTES_PER_RAY = 120
#: most rays a Scene builds (about 2.2 GiB at BYTES_PER_RAY): an 800x600 image up to 6x6 rays a pixel
MAX_RAYS = 2e7


#: wall seconds a rendered 800x600 frame costs at 2x2 rays a pixel, measured included (perf/RESULTS.md,
#: vision: render 60 ms a frame, measure 2 ms); an order of magnitude for refusals
FRAME_SECONDS = 0.062


def frames_seconds(frames: float) -> float:
    """About how long (s) rendering and measuring ``frames`` camera frames takes (time limits a vision loop)."""
    return float(frames) * FRAME_SECONDS


def scene_bytes(width: float, height: float, supersample: float) -> float:
    """Peak memory (bytes) of building a :class:`Scene`: ``width * height * supersample^2`` rays of
    :data:`BYTES_PER_RAY` (tested against tracemalloc's peak of a small scene within a factor 2)."""
    return float(width) * float(height) * float(supersample) ** 2 * BYTES_PER_RAY


@dataclass
class Lighting:
    """Shading constants: ``I = albedo (ambient + diffuse max(0, n.l)) + specular max(0, n.h)^shininess``.

    ``direction`` points from the scene toward the light, in the board frame (z < 0 is toward the camera).
    """

    direction: tuple = (-0.35, -0.45, -1.0)
    ambient: float = 0.35
    diffuse: float = 0.6
    specular: float = 0.12
    shininess: float = 20.0


class Scene:
    """Per-camera precomputation: every supersampled pixel's ray and the rendered board behind.

    Built once per calibration (about 1 s at ``supersample=2``, 3 s at 3) and reused for every frame: the
    closed-loop pipeline renders one frame per camera sample. It holds no state that a render changes.

    Parameters
    ----------
    calib : vision.calibration.Calibration
        Intrinsics, distortion, image size, pattern and the board pose (board -> camera).
    supersample : int
        Samples per pixel along each axis (2 or 3 is plenty with blur sigma >= 0.7 px).
    board_white, board_black, wall : float
        Albedos (0-1) of the white and black squares and of the wall beyond the board.
    lighting : Lighting
    jitter, jitter_seed : bool, int
        Stratified jittered supersampling (default) with this seed; False puts samples on a regular grid.
    """

    def __init__(
        self,
        calib,
        supersample: int = 2,
        *,
        board_white: float = 0.82,
        board_black: float = 0.07,
        wall: float = 0.45,
        lighting: Lighting | None = None,
        jitter: bool = True,
        jitter_seed: int = 12345,
    ):
        if int(supersample) < 1:
            raise ParameterError("supersample", supersample, "an integer >= 1")
        self.calib = calib
        self.ss = ss = int(supersample)
        self.lighting = lighting or Lighting()
        W, H = calib.image_size
        rays = int(W) * int(H) * ss * ss
        if rays > MAX_RAYS:
            raise ParameterError(
                "supersample",
                ss,
                f"at most {MAX_RAYS:.3g} rays: a {W}x{H} image with {ss}x{ss} rays a pixel is {rays:.3g} rays, "
                f"about {format_bytes(scene_bytes(W, H, ss))}",
            )
        self.W, self.H = W, H
        # stratified jittered samples (pixel centres at integer coordinates, OpenCV's convention): a regular
        # ss x ss grid would quantise every edge's coverage to 1/ss of a pixel, a periodic error of up to
        # 1/(2 ss) px along a slanted edge; jitter turns it into unbiased per-pixel noise
        rng = np.random.default_rng(check_seed(jitter_seed, "jitter_seed"))
        base_u = (np.arange(W)[:, None] + np.arange(ss)[None, :] / ss - 0.5).ravel()
        base_v = (np.arange(H)[:, None] + np.arange(ss)[None, :] / ss - 0.5).ravel()
        uu, vv = np.meshgrid(base_u, base_v)
        if jitter:
            uu = uu + rng.random(uu.shape) / ss
            vv = vv + rng.random(vv.shape) / ss
        else:
            uu = uu + 0.5 / ss
            vv = vv + 0.5 / ss
        xy = camera.normalized_rays(calib, np.column_stack([uu.ravel(), vv.ravel()]))
        R = camera.rotation(calib.rvec)
        d = np.column_stack([xy, np.ones(len(xy))]) @ R  # R^T d: rays in the board frame
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        self.origin = camera.camera_centre(calib)
        self.dirs = np.ascontiguousarray(d.reshape(H * ss, W * ss, 3).astype(np.float32))
        L = np.asarray(self.lighting.direction, float)
        self._light = L / np.linalg.norm(L)
        # board: plane z = 0 with normal toward the camera (0, 0, -1)
        t = -self.origin[2] / d[:, 2]
        bx = self.origin[0] + t * d[:, 0]
        by = self.origin[1] + t * d[:, 1]
        sq = calib.square_mm
        cols, rows = calib.pattern
        a = np.floor(bx / sq)
        b = np.floor(by / sq)
        albedo = np.where(((a + b) % 2) == 0, board_black, board_white)
        on_squares = (a >= -1) & (a <= cols - 1) & (b >= -1) & (b <= rows - 1)
        on_margin = (a >= -2) & (a <= cols) & (b >= -2) & (b <= rows)
        albedo = np.where(on_squares, albedo, np.where(on_margin, board_white, wall))
        albedo = np.where(t > 0, albedo, 0.0)
        shade = self._shade(np.tile([0.0, 0.0, -1.0], (len(d), 1)), d, specular=0.0)
        self.bg_ss = (albedo * shade).reshape(H * ss, W * ss).astype(np.float32)
        self.bg = self.bg_ss.reshape(H, ss, W, ss).mean(axis=(1, 3))

    def _shade(self, n, d, specular=None):
        lt = self.lighting
        ks = lt.specular if specular is None else specular
        diff = np.clip(n @ self._light, 0.0, None)
        out = lt.ambient + lt.diffuse * diff
        if ks > 0:
            hv = self._light[None, :] - d
            hv /= np.linalg.norm(hv, axis=1, keepdims=True)
            out = out + ks * np.clip(np.sum(n * hv, axis=1), 0.0, None) ** lt.shininess
        return out

    def render(
        self,
        centreline_board_mm,
        radius_mm: float,
        *,
        tangents=None,
        color_bgr=(40, 110, 230),
        blur_px: float = 0.8,
        noise_dn: float = 2.0,
        jpeg_quality: int | None = 92,
        seed: int = 0,
        segment_mm: float = 1.5,
    ):
        """Render one frame; see :func:`render_tube`."""
        seed = check_seed(seed)  # before the ray-cast: a bad seed costs nothing
        P, T0, T1 = _prepare_centreline(centreline_board_mm, tangents, segment_mm)
        r = float(radius_mm)
        if not r > 0:
            raise ParameterError("radius_mm", radius_mm, "> 0")
        if blur_px < 0:
            raise ParameterError("blur_px", blur_px, ">= 0")
        if noise_dn < 0:
            raise ParameterError("noise_dn", noise_dn, ">= 0")
        ss, W, H = self.ss, self.W, self.H
        calib = self.calib
        if np.any(P[:, 2] + r >= 0):
            raise ParameterError(
                "centreline_board_mm", "z >= -radius", "the tube in front of the board: z + radius_mm < 0 everywhere"
            )
        img = np.repeat(self.bg[:, :, None], 3, axis=2) * 255.0
        # pieces: cylinders between consecutive points (end ones lengthened by r so that the exact end
        # planes, not the chord's caps, make the flat faces) and spheres at the interior joints
        n = len(P)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
        A = P[:-1].copy()
        B = P[1:].copy()
        u0 = (B[0] - A[0]) / np.linalg.norm(B[0] - A[0])
        u1 = (B[-1] - A[-1]) / np.linalg.norm(B[-1] - A[-1])
        A[0] -= r * u0
        B[-1] += r * u1
        kinds = np.concatenate([np.zeros(n - 1, np.int64), np.ones(n - 2, np.int64)])
        pa = np.concatenate([A, P[1:-1]])
        pb = np.concatenate([B, P[1:-1]])
        s_mid = np.concatenate([(s[:-1] + s[1:]) / 2, s[1:-1]])
        near0 = s_mid < 3 * r + 2 * segment_mm
        near1 = s_mid > s[-1] - 3 * r - 2 * segment_mm
        use_plane = np.column_stack([near0, near1]).astype(np.bool_)
        planes = np.array([np.concatenate([P[0], T0]), np.concatenate([P[-1], T1])], float)
        # screen boxes of the pieces (supersampled pixels), from the projected ends +- a generous radius
        ends = np.concatenate([pa, pb])
        uv = camera.project(calib, ends)
        uva, uvb = uv[: len(pa)], uv[len(pa) :]
        depth = np.linalg.norm(ends - self.origin, axis=1)
        rpx = 1.3 * r * max(calib.fx, calib.fy) / np.minimum(depth[: len(pa)], depth[len(pa) :]) + 2.0
        lo = (np.minimum(uva, uvb) - rpx[:, None] + 0.5) * ss
        hi = (np.maximum(uva, uvb) + rpx[:, None] + 0.5) * ss
        bbox = np.column_stack([np.floor(lo[:, 0]), np.ceil(hi[:, 0]), np.floor(lo[:, 1]), np.ceil(hi[:, 1])])
        bbox[:, 0:2] = np.clip(bbox[:, 0:2], 0, W * ss)
        bbox[:, 2:4] = np.clip(bbox[:, 2:4], 0, H * ss)
        bbox = bbox.astype(np.int64)
        # ROI in whole pixels so that supersamples average into whole output pixels
        x0 = int(bbox[:, 0].min()) // ss * ss
        x1 = -(-int(bbox[:, 1].max()) // ss) * ss
        y0 = int(bbox[:, 2].min()) // ss * ss
        y1 = -(-int(bbox[:, 3].max()) // ss) * ss
        truth = _truth(P, T0, T1, s, calib, r)
        if x1 > x0 and y1 > y0:
            tbuf = np.full((y1 - y0, x1 - x0), np.inf, np.float64)
            nbuf = np.zeros((y1 - y0, x1 - x0, 3), np.float64)
            o = self.origin
            _raycast(
                self.dirs,
                float(o[0]),
                float(o[1]),
                float(o[2]),
                kinds,
                pa,
                pb,
                r,
                bbox,
                planes,
                use_plane,
                x0,
                y0,
                tbuf,
                nbuf,
            )
            hit = np.isfinite(tbuf)
            col = np.asarray(color_bgr, float) / 255.0
            roi_bg = self.bg_ss[y0:y1, x0:x1]
            out = np.repeat(roi_bg[:, :, None], 3, axis=2).astype(np.float64)
            if hit.any():
                nn = nbuf[hit]
                dd = self.dirs[y0:y1, x0:x1][hit].astype(np.float64)
                lt = self.lighting
                diff = np.clip(nn @ self._light, 0.0, None)
                hv = self._light[None, :] - dd
                hv /= np.linalg.norm(hv, axis=1, keepdims=True)
                spec = lt.specular * np.clip(np.sum(nn * hv, axis=1), 0.0, None) ** lt.shininess
                out[hit] = col[None, :] * (lt.ambient + lt.diffuse * diff)[:, None] + spec[:, None]
            hh, ww = (y1 - y0) // ss, (x1 - x0) // ss
            img[y0 // ss : y1 // ss, x0 // ss : x1 // ss] = out.reshape(hh, ss, ww, ss, 3).mean(axis=(1, 3)) * 255
        return _finish(img, blur_px, noise_dn, jpeg_quality, seed), truth


def check_seed(seed, name: str = "seed") -> int:
    """``seed`` as the non-negative integer numpy's generators take; a ParameterError naming ``name`` else."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(name, seed, "an integer >= 0 (the noise generator's seed)")
    return int(seed)


def _finish(img, blur_px, noise_dn, jpeg_quality, seed):
    import cv2

    img = img.astype(np.float32)
    if blur_px > 0:
        img = cv2.GaussianBlur(img, (0, 0), float(blur_px))
    if noise_dn > 0:
        rng = np.random.default_rng(seed)
        img += rng.standard_normal(img.shape, dtype=np.float32) * np.float32(noise_dn)
    out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if jpeg_quality is not None:
        q = int(jpeg_quality)
        if not 1 <= q <= 100:
            raise ParameterError("jpeg_quality", jpeg_quality, "1..100 or None")
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, q])
        out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return out


def _prepare_centreline(c, tangents, segment_mm):
    P = np.asarray(c, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 2:
        raise ParameterError("centreline_board_mm", f"shape {P.shape}", "(N >= 2, 3) board mm points")
    if not np.all(np.isfinite(P)):
        raise ParameterError("centreline_board_mm", "non-finite", "finite coordinates")
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    if np.any(seg <= 0):
        raise ParameterError("centreline_board_mm", "repeated point", "distinct consecutive points")
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if tangents is None:
        # second-order one-sided differences in arc length: chord directions would tilt the end faces
        # by half the chord's turning angle
        g = np.gradient(P, s, axis=0, edge_order=2) if len(P) >= 3 else np.repeat(np.diff(P, axis=0), 2, 0)
        T0, T1 = g[0], g[-1]
    else:
        tg = np.asarray(tangents, float)
        T0, T1 = tg[0], tg[-1]
    T0 = T0 / np.linalg.norm(T0)
    T1 = T1 / np.linalg.norm(T1)
    # resample to about segment_mm between points (linear in the given polyline)
    m = max(int(np.ceil(s[-1] / segment_mm)), 1)
    if m + 1 > len(P):
        si = np.linspace(0, s[-1], m + 1)
        P = np.column_stack([np.interp(si, s, P[:, k]) for k in range(3)])
    return P, T0, T1


def _truth(P, T0, T1, s, calib, r):
    d = np.diff(P, axis=0)
    dirs = np.vstack([T0, d / np.linalg.norm(d, axis=1, keepdims=True), T1])
    cross = dirs[:-1, 0] * dirs[1:, 1] - dirs[:-1, 1] * dirs[1:, 0]
    dot = np.sum(dirs[:-1, :2] * dirs[1:, :2], axis=1)
    turn = float(np.sum(np.arctan2(cross, dot)))
    length = float(s[-1])
    tip = P[-1]
    return {
        "synthetic": True,
        "tip_x_mm": float(tip[0]),
        "tip_y_mm": float(tip[1]),
        "tip_z_mm": float(tip[2]),
        "base_x_mm": float(P[0, 0]),
        "base_y_mm": float(P[0, 1]),
        "angle_deg": float(np.degrees(turn)),
        "curvature_1_per_m": turn / length * 1e3,
        "arc_length_mm": length,
        "radius_mm": float(r),
        "tip_px": camera.project(calib, tip[None, :])[0].tolist(),
    }


def render_tube(
    calib, centreline_board_mm, radius_mm: float, *, scene: Scene | None = None, supersample: int = 2, **options
):
    """Render a tube around a centreline in front of the chessboard; returns ``(image, truth)``.

    Parameters
    ----------
    calib : vision.calibration.Calibration
    centreline_board_mm : array (N, 3)
        Centreline from the clamp (first point) to the tip (last), board frame, mm; z < -radius.
    radius_mm : float
        Tube radius, mm (the paper's tubes: 8 mm outer radius).
    scene : Scene, optional
        Precomputed rays and board for ``calib`` (build once, reuse per frame); made here if omitted.
    supersample : int
        Used only when ``scene`` is omitted.
    tangents : array (N, 3) or (2, 3), optional
        Exact tangents; only the first and last are used (they orient the flat end faces).
    color_bgr : (int, int, int)
        Tube albedo, 0-255, BGR.
    blur_px : float
        Gaussian blur sigma in pixels (optics and demosaicing; 0.7-1.2 for a webcam).
    noise_dn : float
        Additive Gaussian noise sigma, digital numbers of 255.
    jpeg_quality : int or None
        JPEG round trip at this quality, or none.
    seed : int
        Noise seed.

    Returns
    -------
    image : ndarray (H, W, 3) uint8, BGR, synthetic
    truth : dict
        ``tip_x_mm, tip_y_mm, tip_z_mm`` (end-face centre), ``angle_deg`` (signed turning of the tangent
        from base to tip, positive toward the board's +y side of +x), ``curvature_1_per_m`` (mean: angle /
        length), ``arc_length_mm``, ``tip_px`` and ``synthetic: True``.
    """
    scene = scene or Scene(calib, supersample)
    return scene.render(centreline_board_mm, radius_mm, **options)


def render_board_view(
    calib,
    *,
    supersample: int = 2,
    blur_px: float = 0.8,
    noise_dn: float = 2.0,
    jpeg_quality: int | None = 92,
    seed: int = 0,
):
    """The chessboard alone as ``calib`` sees it (for calibration tests); BGR uint8, synthetic."""
    seed = check_seed(seed)
    scene = Scene(calib, supersample)
    img = np.repeat(scene.bg[:, :, None], 3, axis=2) * 255.0
    return _finish(img, blur_px, noise_dn, jpeg_quality, seed)
