"""Shape and energy metrics of the comparisons (``metrics.json``), pure numpy/scipy.

Everything here works on plain arrays, so each function can be checked on a
constructed case:

* :func:`rms_error`, :func:`max_error` -- displacement differences at the lattice
  nodes, normalised by ``U`` (the largest prescribed displacement magnitude);
* :func:`boundary_loop` -- the boundary nodes of a 2D lattice in
  counter-clockwise order, the reference loop whose images are the deformed
  boundary polylines of every model;
* :func:`hausdorff` -- exact Hausdorff distance between two polylines (segment
  to segment, not only vertex to vertex);
* :func:`convexity_defect` -- largest distance of a boundary point from the
  boundary of the polygon's convex hull, globally or within a radius of a point
  (:func:`convexity_witness`: the same with the point attaining it, for figures);
* :func:`polygon_area` -- shoelace area;
* :func:`fit_stretched_exponential` -- ``E(t)/E(0) = exp(a t^b)`` fitted in log
  space (paper, Fig. 11: ``a ~ -0.59``, ``b ~ 0.52``) on the window
  ``E/E0 > DEE_FIT_FLOOR``, the one window every caller uses (report, ``compare``,
  ``check``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "MetricError",
    "rms_error",
    "max_error",
    "boundary_loop",
    "hausdorff",
    "directed_hausdorff",
    "convexity_defect",
    "ConvexityDefect",
    "convexity_witness",
    "polygon_area",
    "DEE_FIT_FLOOR",
    "StretchedExponentialFit",
    "fit_stretched_exponential",
]

_EPS = 1e-12


class MetricError(ValueError):
    """A metric was asked of data it is not defined for."""


# --------------------------------------------------------------- displacements
def _pair(u_a: np.ndarray, u_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(u_a, dtype=float)
    b = np.asarray(u_b, dtype=float)
    if a.shape != b.shape:
        raise MetricError(f"displacement arrays differ in shape: {a.shape} vs {b.shape}")
    if a.ndim == 1:
        a, b = a[:, None], b[:, None]
    return a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])


def _check_scale(scale: float) -> float:
    if not (np.isfinite(scale) and scale > 0):
        raise MetricError(f"scale U must be a positive finite number (got {scale!r})")
    return float(scale)


def rms_error(u_a: np.ndarray, u_b: np.ndarray, scale: float = 1.0) -> float:
    """``sqrt(mean_k |u_a(k) - u_b(k)|^2) / U`` over the lattice nodes.

    Parameters
    ----------
    u_a, u_b : (n, d) float64
        Displacements at the same ``n`` points (length units).
    scale : float
        ``U``, the largest prescribed displacement magnitude (length units).

    Returns
    -------
    float
        Dimensionless root-mean-square distance.
    """
    a, b = _pair(u_a, u_b)
    s = _check_scale(scale)
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))) / s)


def max_error(u_a: np.ndarray, u_b: np.ndarray, scale: float = 1.0) -> float:
    """``max_k |u_a(k) - u_b(k)| / U``; arguments as :func:`rms_error`."""
    a, b = _pair(u_a, u_b)
    s = _check_scale(scale)
    return float(np.max(np.sqrt(np.sum((a - b) ** 2, axis=1))) / s)


# ------------------------------------------------------------- reference loop
def boundary_loop(shape: tuple[int, int]) -> np.ndarray:
    """Boundary nodes of an ``(nx, ny)`` lattice, counter-clockwise, each once.

    The loop starts at ``(0, 0)``, runs along the bottom row (``j = 0``), up the
    right column, back along the top row and down the left column. With axis 0
    = ``x`` this is counter-clockwise in the reference configuration.

    Parameters
    ----------
    shape : (nx, ny)
        Numbers of true elements per axis, both >= 2.

    Returns
    -------
    (2 (nx + ny) - 4,) int64
        C-order ranks ``i * ny + j`` of the boundary nodes, so that
        ``positions.reshape(-1, 2)[loop]`` is the boundary polygon.
    """
    if len(shape) != 2:
        raise MetricError(f"a boundary loop needs a 2D lattice (got shape {tuple(shape)})")
    nx, ny = (int(n) for n in shape)
    if nx < 2 or ny < 2:
        raise MetricError(f"a boundary loop needs at least 2 x 2 elements (got {nx} x {ny})")
    i = np.concatenate(
        [
            np.arange(0, nx - 1),  # bottom, left to right
            np.full(ny - 1, nx - 1),  # right, bottom to top
            np.arange(nx - 1, 0, -1),  # top, right to left
            np.zeros(ny - 1, dtype=int),  # left, top to bottom
        ]
    )
    j = np.concatenate(
        [
            np.zeros(nx - 1, dtype=int),
            np.arange(0, ny - 1),
            np.full(nx - 1, ny - 1),
            np.arange(ny - 1, 0, -1),
        ]
    )
    return (i * ny + j).astype(np.int64)


# ------------------------------------------------------------------ polylines
def _as_polyline(points: np.ndarray, closed: bool, name: str) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 1:
        raise MetricError(f"{name} must be an (m, 2) array of points (got shape {p.shape})")
    if not np.all(np.isfinite(p)):
        raise MetricError(f"{name} has non-finite coordinates")
    if closed and len(p) > 1 and not np.array_equal(p[0], p[-1]):
        p = np.vstack([p, p[:1]])
    return p


def _point_segment_distances(x: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of each point ``x`` (k, 2) to each segment of ``poly`` (m, 2): (k, m - 1)."""
    q0, q1 = poly[:-1], poly[1:]
    e = q1 - q0
    ee = np.einsum("ij,ij->i", e, e)
    w = x[:, None, :] - q0[None, :, :]
    u = np.einsum("kij,ij->ki", w, e) / np.where(ee > 0, ee, 1.0)
    u = np.clip(np.where(ee > 0, u, 0.0), 0.0, 1.0)
    d = w - u[..., None] * e[None]
    return np.sqrt(np.einsum("kij,kij->ki", d, d))


def _point_polyline_distance(x: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of each point ``x`` (k, 2) to the polyline ``poly`` (m, 2)."""
    if len(poly) == 1:
        return np.linalg.norm(x - poly[0], axis=1)
    return _point_segment_distances(x, poly).min(axis=1)


def _segment_distance_pieces(
    p0: np.ndarray, dvec: np.ndarray, q0: np.ndarray, q1: np.ndarray
) -> list[tuple[float, float, float, float, float]]:
    """Squared distance from ``p0 + t dvec`` (t in [0, 1]) to segment ``q0 q1``.

    Returns the pieces ``(t_lo, t_hi, A, B, C)`` with ``dist^2 = A t^2 + B t + C``
    on ``[t_lo, t_hi]``: nearest point at ``q0``, in the interior, or at ``q1``.
    """
    e = q1 - q0
    ee = float(e @ e)
    w0 = p0 - q0

    def to_point(q: np.ndarray) -> tuple[float, float, float]:
        w = p0 - q
        return float(dvec @ dvec), 2.0 * float(w @ dvec), float(w @ w)

    if ee <= _EPS * _EPS:
        return [(0.0, 1.0, *to_point(q0))]
    # projection parameter on the segment: u(t) = alpha + beta t
    alpha, beta = float(w0 @ e) / ee, float(dvec @ e) / ee
    # interior: squared distance to the line = (c0 + c1 t)^2 / ee
    c0 = float(w0[0] * e[1] - w0[1] * e[0])
    c1 = float(dvec[0] * e[1] - dvec[1] * e[0])
    line = (c1 * c1 / ee, 2 * c0 * c1 / ee, c0 * c0 / ee)
    if abs(beta) < 1e-15:
        which = to_point(q0) if alpha < 0 else to_point(q1) if alpha > 1 else line
        return [(0.0, 1.0, *which)]
    ta, tb = -alpha / beta, (1.0 - alpha) / beta  # where u = 0 and u = 1
    first, last = (to_point(q0), to_point(q1)) if beta > 0 else (to_point(q1), to_point(q0))
    lo, hi = min(ta, tb), max(ta, tb)
    pieces = []
    for t_lo, t_hi, coef in ((-np.inf, lo, first), (lo, hi, line), (hi, np.inf, last)):
        a, b = max(t_lo, 0.0), min(t_hi, 1.0)
        if b >= a:
            pieces.append((a, b, *coef))
    return pieces


def _segment_pair_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Minimum distance between every segment of ``a`` and of ``b``: (na - 1, nb - 1)."""
    da = _point_segment_distances(a, b)  # (na, nb - 1): vertices of a to segments of b
    db = _point_segment_distances(b, a)  # (nb, na - 1)
    d = np.minimum(np.minimum(da[:-1], da[1:]), np.minimum(db[:-1], db[1:]).T)
    p0, r = a[:-1, None, :], (a[1:] - a[:-1])[:, None, :]
    q0, s = b[None, :-1, :], (b[1:] - b[:-1])[None, :, :]
    den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    w = q0 - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * s[..., 1] - w[..., 1] * s[..., 0]) / den
        u = (w[..., 0] * r[..., 1] - w[..., 1] * r[..., 0]) / den
    crossing = (np.abs(den) > _EPS) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return np.where(crossing, 0.0, d)


def _directed_exact(a: np.ndarray, b: np.ndarray) -> float:
    """``sup_{x in A} dist(x, B)`` for polylines A, B, exactly.

    Along one segment of A, ``dist(x(t), B)`` is the lower envelope of the
    convex functions ``dist(x(t), S_j)``; its maximum is at an end of the
    segment or where two of them are equal. Those crossing points are the
    roots of differences of the piecewise-quadratic squared distances, so the
    candidates are found in closed form; only segments of B that can be the
    nearest somewhere on the segment (distance below an upper bound of the
    envelope) take part.
    """
    best = float(_point_polyline_distance(a, b).max())
    if len(a) < 2 or len(b) < 3:
        return best  # A is a point, or B one segment (convex: the maximum is at an end)
    seg_dist = _segment_pair_distances(a, b)
    for i, (p0, p1) in enumerate(zip(a[:-1], a[1:], strict=True)):
        dvec = p1 - p0
        if float(dvec @ dvec) <= _EPS * _EPS:
            continue
        # every f_j is convex on the segment, so f_j <= max(f_j(0), f_j(1)) bounds the envelope
        ends = _point_segment_distances(np.array([p0, p1]), b)
        upper = float(ends.max(axis=0).min())
        near = np.flatnonzero(seg_dist[i] <= upper + 1e-12).tolist()
        if len(near) < 2:
            continue
        pieces = [_segment_distance_pieces(p0, dvec, b[j], b[j + 1]) for j in near]
        cand: list[float] = []
        for ii in range(len(pieces)):
            for jj in range(ii + 1, len(pieces)):
                for lo1, hi1, a1, b1, c1 in pieces[ii]:
                    for lo2, hi2, a2, b2, c2 in pieces[jj]:
                        lo, hi = max(lo1, lo2), min(hi1, hi2)
                        if hi < lo:
                            continue
                        cand.extend(_quadratic_roots(a1 - a2, b1 - b2, c1 - c2, lo, hi))
        if cand:
            t = np.asarray(cand)
            d = _point_polyline_distance(p0 + t[:, None] * dvec, b)
            best = max(best, float(d.max()))
    return best


def _quadratic_roots(A: float, B: float, C: float, lo: float, hi: float) -> list[float]:
    """Real roots of ``A t^2 + B t + C`` in ``[lo, hi]``."""
    scale = max(abs(A), abs(B), abs(C), _EPS)
    A, B, C = A / scale, B / scale, C / scale
    if abs(A) < 1e-13:
        roots = [] if abs(B) < 1e-13 else [-C / B]
    else:
        disc = B * B - 4 * A * C
        if disc < 0:
            if disc > -1e-12:
                disc = 0.0
            else:
                return []
        sq = np.sqrt(disc)
        q = -0.5 * (B + np.copysign(sq, B))
        roots = [q / A] + ([C / q] if q != 0 else [])
    return [float(r) for r in roots if lo - 1e-12 <= r <= hi + 1e-12]


def _densify(p: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or len(p) < 2:
        return p
    t = np.arange(n)[None, :, None] / n
    seg = p[:-1, None, :] + t * (p[1:] - p[:-1])[:, None, :]
    return np.vstack([seg.reshape(-1, 2), p[-1:]])


def directed_hausdorff(
    a: np.ndarray, b: np.ndarray, *, closed: bool = True, densify: int | None = None
) -> float:
    """``sup_{x in A} dist(x, B)`` for two polylines; see :func:`hausdorff`."""
    pa, pb = _as_polyline(a, closed, "a"), _as_polyline(b, closed, "b")
    if densify is not None:
        return float(_point_polyline_distance(_densify(pa, int(densify)), pb).max())
    return _directed_exact(pa, pb)


def hausdorff(
    a: np.ndarray, b: np.ndarray, *, closed: bool = True, densify: int | None = None
) -> float:
    """Hausdorff distance between two polylines (or closed polygons).

    Parameters
    ----------
    a, b : (m, 2), (k, 2) float64
        Vertices in order (length units). ``m`` and ``k`` may differ.
    closed : bool
        Join the last vertex to the first (boundary polygons).
    densify : int or None
        ``None`` (default): exact distance between the polylines as sets of
        points -- the supremum over every point of each segment, not only the
        vertices. An integer ``n``: the approximation that samples each segment
        of the first argument of each directed distance at ``n`` equal steps
        and measures to the exact other polyline (a lower bound that converges
        to the exact value, useful as a cross-check).

    Returns
    -------
    float
        ``max(sup_A dist(., B), sup_B dist(., A))`` in length units.
    """
    return max(
        directed_hausdorff(a, b, closed=closed, densify=densify),
        directed_hausdorff(b, a, closed=closed, densify=densify),
    )


# ------------------------------------------------------------------ convexity
def _hull(points: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull, QhullError

    try:
        h = ConvexHull(points)
    except QhullError as e:
        raise MetricError(
            f"the polygon has no 2D convex hull (all points collinear?): {str(e).splitlines()[0]}"
        ) from None
    return points[h.vertices]  # counter-clockwise in 2D


@dataclass(frozen=True)
class ConvexityDefect:
    """Where the convexity defect of a polygon is attained, for drawing it.

    Attributes
    ----------
    defect : float
        The defect in units of ``unit`` (what :func:`convexity_defect` returns).
    point : (2,) float64 or None
        The boundary point farthest from the hull boundary (length units);
        ``None`` when no boundary point counts (none within the radius).
    foot : (2,) float64 or None
        Its nearest point on the hull boundary: ``|point - foot| = defect * unit``.
    hull : (h, 2) float64
        Vertices of the polygon's convex hull, counter-clockwise.
    """

    defect: float
    point: np.ndarray | None
    foot: np.ndarray | None
    hull: np.ndarray


def convexity_witness(
    polygon: np.ndarray,
    *,
    centre: np.ndarray | None = None,
    radius: float | None = None,
    unit: float = 1.0,
) -> ConvexityDefect:
    """The convexity defect of :func:`convexity_defect` with the point attaining it.

    Same arguments; the defect is the very number :func:`convexity_defect`
    returns, so a figure that draws ``point - foot`` draws the number it prints.
    """
    p = _as_polyline(polygon, True, "polygon")
    if (centre is None) != (radius is None):
        raise MetricError("convexity_defect: give both centre and radius, or neither")
    hull = _hull(p[:-1])
    h0, h1 = hull, np.roll(hull, -1, axis=0)
    e = h1 - h0
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]  # inward
    off = np.einsum("ij,ij->i", n, h0)  # inward distance of x to edge line = n.x - off

    best, point, foot = 0.0, None, None
    for x0, x1 in zip(p[:-1], p[1:], strict=True):
        lo, hi = 0.0, 1.0
        d = x1 - x0
        if centre is not None:
            c = np.asarray(centre, dtype=float)
            interval = _disk_interval(x0, d, c, float(radius))
            if interval is None:
                continue
            lo, hi = interval
        # g_k(t) = n_k.(x0 + t d) - off_k = alpha_k + beta_k t
        alpha = n @ x0 - off
        beta = n @ d
        cand = [lo, hi]
        da = alpha[:, None] - alpha[None, :]
        db = beta[None, :] - beta[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = da / db
        t = t[np.isfinite(t) & (t > lo) & (t < hi)]
        cand.extend(t.tolist())
        tt = np.asarray(cand)
        gk = alpha[None, :] + tt[:, None] * beta[None, :]
        g = np.min(gk, axis=1)
        i = int(np.argmax(g))
        if point is None or float(g[i]) > best:
            # inside a convex polygon the nearest boundary point is the foot on the nearest line
            k = int(np.argmin(gk[i]))
            point = x0 + tt[i] * d
            foot = point - gk[i, k] * n[k]
        best = max(best, float(g.max()))
    return ConvexityDefect(max(best, 0.0) / float(unit), point, foot, hull)


def convexity_defect(
    polygon: np.ndarray,
    *,
    centre: np.ndarray | None = None,
    radius: float | None = None,
    unit: float = 1.0,
) -> float:
    """Largest distance of a boundary point from the convex hull's boundary.

    The polygon lies inside its convex hull; a convex polygon has every
    boundary point on the hull boundary (defect 0), a dent of depth ``h`` has
    defect ``h``. Along each polygon edge the distance to the hull boundary is
    the minimum of the distances to the hull edges' lines, a concave piecewise
    linear function, so its maximum is found exactly among the edge ends and
    the crossings of those linear functions.

    Parameters
    ----------
    polygon : (m, 2) float64
        Closed polygon, vertices in order (the last vertex joins the first).
    centre : (2,) float64, optional
        Only boundary points within ``radius`` of ``centre`` count (e.g. a
        pulled vertex in its deformed position).
    radius : float, optional
        Radius around ``centre`` (length units); required with ``centre``.
    unit : float
        The result is divided by ``unit`` (pass the lattice step ``a`` to get
        units of ``a``).

    Returns
    -------
    float
        Defect in units of ``unit``; 0 when no boundary point lies in the disk.
        :func:`convexity_witness` also gives the point attaining it.
    """
    return convexity_witness(polygon, centre=centre, radius=radius, unit=unit).defect


def _disk_interval(x0: np.ndarray, d: np.ndarray, c: np.ndarray, r: float):
    """Parameter range ``[lo, hi]`` of ``x0 + t d`` (t in [0, 1]) inside the disk."""
    w = x0 - c
    A, B, C = float(d @ d), 2.0 * float(w @ d), float(w @ w) - r * r
    if A <= _EPS * _EPS:
        return (0.0, 0.0) if C <= 0 else None
    disc = B * B - 4 * A * C
    if disc < 0:
        return None
    sq = np.sqrt(disc)
    lo, hi = max((-B - sq) / (2 * A), 0.0), min((-B + sq) / (2 * A), 1.0)
    return (lo, hi) if hi >= lo else None


def polygon_area(polygon: np.ndarray, *, signed: bool = False) -> float:
    """Shoelace area of a closed polygon ``(m, 2)``; counter-clockwise is positive."""
    p = np.asarray(polygon, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise MetricError(f"polygon must be an (m, 2) array (got shape {p.shape})")
    x, y = p[:, 0], p[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return area if signed else abs(area)


# ----------------------------------------------------------- energy decay fit
#: The fit window of a DEE decay: from ``E/E0 = 1`` down to this floor. Below it,
#: every spontaneous relaxation measured here (13x13 FNI, white and smoother
#: random starts) has already become geometric: one slowest mode is left, whose
#: decay rate per step is constant to within 10 %, which ``exp(a t^b)`` cannot
#: describe and which, having most of the points, would otherwise decide the
#: fit. It lies nine decades above the round-off end of those runs (about 1e-15).
DEE_FIT_FLOOR = 1e-6


@dataclass(frozen=True)
class StretchedExponentialFit:
    """``E(t)/E(0) ~ exp(a t^b)``.

    Attributes
    ----------
    a, b : float
        Fitted constants (``t`` in steps).
    residual : float
        Root-mean-square misfit of ``log(E/E0)`` over the points used.
    n_points : int
        Points used (``t > 0`` and ``E > floor E0``).
    n_dropped : int
        Points left out because ``E <= floor E0`` or non-finite.
    t_end : float
        The last time used (the end of the fit window, ``t - t[0]``).
    """

    a: float
    b: float
    residual: float
    n_points: int
    n_dropped: int
    t_end: float = float("nan")

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """The fitted ``E(t)/E(0)``."""
        return np.exp(self.a * np.asarray(t, dtype=float) ** self.b)


def fit_stretched_exponential(
    t: np.ndarray, energy: np.ndarray, *, floor: float = DEE_FIT_FLOOR
) -> StretchedExponentialFit:
    """Fit ``E(t)/E(0) = exp(a t^b)`` by least squares on ``log(E/E0)``.

    The start value comes from the straight line ``log(-log(E/E0)) = log(-a) +
    b log t`` through the points that decay; the fit itself minimises the
    misfit of ``y = log(E/E0)`` against ``a t^b`` (Levenberg-Marquardt style,
    ``scipy.optimize.least_squares``), so points that rise above ``E0`` (a
    non-monotone decay) still count.

    Parameters
    ----------
    t : (n,) float64
        Times (steps); ``t[0]`` is the reference time ``0`` of ``E0 = energy[0]``.
    energy : (n,) float64
        DEE at those times.
    floor : float
        Energies ``<= floor * E0`` (or non-finite) are dropped: the log is
        undefined at zero, and the tail of a linear relaxation (asymptotically
        geometric, not stretched-exponential, and soon at round-off) would
        dominate a least-squares fit in log space. Default :data:`DEE_FIT_FLOOR`;
        another value is for sensitivity studies of the window only.

    Returns
    -------
    StretchedExponentialFit
    """
    from scipy.optimize import least_squares

    tt = np.asarray(t, dtype=float).ravel()
    ee = np.asarray(energy, dtype=float).ravel()
    if tt.shape != ee.shape or tt.size < 3:
        raise MetricError(
            f"need matching t and energy with >= 3 entries (got {tt.shape} and {ee.shape})"
        )
    e0 = ee[0]
    if not (np.isfinite(e0) and e0 > 0):
        raise MetricError(f"E(0) must be positive and finite to normalise (got {e0!r})")
    t0 = tt[0]
    tau = tt - t0
    ok = np.isfinite(ee) & (ee > floor * e0) & (tau > 0)
    dropped = int(np.count_nonzero(~(np.isfinite(ee) & (ee > floor * e0))))
    if np.count_nonzero(ok) < 2:
        raise MetricError("fewer than 2 usable points (t > 0 and E > 0) for the fit")
    x, y = tau[ok], np.log(ee[ok] / e0)

    decaying = y < 0
    if np.count_nonzero(decaying) >= 2:
        slope, icpt = np.polyfit(np.log(x[decaying]), np.log(-y[decaying]), 1)
        a0, b0 = -np.exp(icpt), float(slope)
    else:
        a0, b0 = float(np.mean(y / x)), 1.0

    def resid(p: np.ndarray) -> np.ndarray:
        return p[0] * x ** p[1] - y

    sol = least_squares(resid, x0=[a0, b0], method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14)
    a, b = (float(v) for v in sol.x)
    res = float(np.sqrt(np.mean(resid(sol.x) ** 2)))
    return StretchedExponentialFit(
        a=a, b=b, residual=res, n_points=int(x.size), n_dropped=dropped, t_end=float(x.max())
    )
