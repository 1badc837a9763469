"""From lidar scans to disks: clusters of beams, circles fitted to them, and a map of the disks
seen so far that merges repeated sightings.

A scan is cut into clusters where the range jumps between neighbouring beams (or a beam sees
nothing). A cluster is fitted with a circle by Kåsa's algebraic least squares; a cluster
that one circle does not fit (touching disks seen as one wall, a corner) is split where the
two halves fit best, and the halves are fitted again. Radii are clamped to a stated range,
and a cluster too small to fit becomes a disk of the smallest radius behind its points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "DetectorSpec",
    "DiskMap",
    "cluster_scan",
    "detect_disks",
    "disk_rows",
    "fit_circle",
    "match_disks",
    "scan_points",
]


@dataclass(frozen=True, slots=True)
class DetectorSpec:
    """How disks are found in a scan.

    Attributes
    ----------
    jump : float
        Range jump [m] between neighbouring beams that starts a new cluster.
    min_radius, max_radius : float
        The range [m] a fitted radius is clamped to.
    fit_tolerance : float
        RMS distance [m] of a cluster's points from its circle above which the cluster is
        split (a few times the range noise).
    min_points : int
        Fewest points a circle is fitted to; a smaller cluster (a far disk seen by one or two
        beams) becomes a disk of `min_radius` behind its points.
    corner_angle : float
        Left turn [rad] of a cluster's polyline that splits it: the corner where two
        touching disks meet (a disk's own face turns the other way).
    corner_baseline : float
        Distance [m] along the cluster over which a turn is measured, long enough that the
        range noise makes no corner.
    """

    jump: float = 0.1
    min_radius: float = 0.05
    max_radius: float = 1.0
    fit_tolerance: float = 0.004
    min_points: int = 4
    corner_angle: float = 0.5
    corner_baseline: float = 0.03

    def __post_init__(self) -> None:
        for name in ("jump", "min_radius", "fit_tolerance", "corner_angle", "corner_baseline"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be finite and > 0, got {value}")
        if not (math.isfinite(self.max_radius) and self.max_radius >= self.min_radius):
            raise ValueError(
                f"max_radius: must be finite and >= min_radius {self.min_radius:g}, "
                f"got {self.max_radius}"
            )
        if isinstance(self.min_points, bool) or not isinstance(self.min_points, int):
            raise ValueError(f"min_points: must be an integer >= 3, got {self.min_points!r}")
        if self.min_points < 3:
            raise ValueError(f"min_points: must be an integer >= 3, got {self.min_points}")


def scan_points(
    ranges: np.ndarray, angles: np.ndarray, origin: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The world points (n, 2) [m] of the beams that hit something, seen from `origin` (x
    [m], y [m], heading [rad] of the centre beam), and the indices of those beams.

    Examples
    --------
    >>> points, beams = scan_points(np.array([1.0, np.inf]), np.array([0.0, 0.5]), (1, 0, 0))
    >>> points.tolist(), beams.tolist()
    ([[2.0, 0.0]], [0])
    """
    ranges = np.asarray(ranges, dtype=float)
    beams = np.flatnonzero(np.isfinite(ranges))
    x, y, heading = origin
    directions = heading + np.asarray(angles, dtype=float)[beams]
    r = ranges[beams]
    return np.column_stack([x + r * np.cos(directions), y + r * np.sin(directions)]), beams


def cluster_scan(ranges: np.ndarray, jump: float) -> list[np.ndarray]:
    """The beams of a scan (indices into `ranges`) in clusters of neighbours that hit
    something and whose ranges differ by at most `jump` [m].

    Examples
    --------
    >>> [c.tolist() for c in cluster_scan(np.array([2.0, 2.01, np.inf, 3.0, 1.0, 1.02]), 0.1)]
    [[0, 1], [3], [4, 5]]
    """
    ranges = np.asarray(ranges, dtype=float)
    hit = np.flatnonzero(np.isfinite(ranges))
    if not len(hit):
        return []
    # A cluster breaks where a beam in between saw nothing, or the range jumps.
    breaks = (np.diff(hit) > 1) | (np.abs(np.diff(ranges[hit])) > jump)
    return np.split(hit, np.flatnonzero(breaks) + 1)


def _moments(points: np.ndarray) -> np.ndarray:
    """Per point: x, y, x², xy, y², z, xz, yz, z² and 1, with z = x² + y²."""
    x, y = points[:, 0], points[:, 1]
    z = x * x + y * y
    return np.column_stack([x, y, x * x, x * y, y * y, z, x * z, y * z, z * z, np.ones_like(x)])


def _kasa(sums: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Kåsa fits from summed moments (m, 10): centres (m, 2), radii (m,), the sum of squared
    distances from the circle (m,), approximated as algebraic residual / (2 r)², and a mask
    of the fits that are defined."""
    sx, sy, sxx, sxy, syy, sz, sxz, syz, szz, n = sums.T
    a = np.stack(
        [np.stack([sxx, sxy, sx], -1), np.stack([sxy, syy, sy], -1), np.stack([sx, sy, n], -1)],
        axis=-2,
    )
    b = -np.stack([sxz, syz, sz], -1)
    det = np.linalg.det(a)
    scale = np.maximum(np.abs(sxx * syy * n), 1e-300)
    ok = np.abs(det) > 1e-12 * scale
    solution = np.zeros((len(sums), 3))
    if ok.any():
        solution[ok] = np.linalg.solve(a[ok], b[ok][..., None])[..., 0]
    d, e, f = solution.T
    centre = np.column_stack([-0.5 * d, -0.5 * e])
    r2 = 0.25 * (d * d + e * e) - f
    ok &= r2 > 0
    radius = np.sqrt(np.where(ok, r2, 1.0))
    algebraic = (
        szz + d * d * sxx + e * e * syy + f * f * n
        + 2 * (d * sxz + e * syz + f * sz + d * e * sxy + d * f * sx + e * f * sy)
    )  # fmt: skip
    sse = np.maximum(algebraic, 0.0) / (4.0 * radius * radius)
    return centre, radius, sse, ok


def fit_circle(points) -> tuple[tuple[float, float], float, float]:
    """Kåsa's algebraic circle fit: centre (x, y) [m], radius [m] and the RMS distance [m]
    of `points` (n, 2), n >= 3, from the circle.

    Raises
    ------
    ValueError
        If there are fewer than three points, or they are collinear.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> centre, radius, rms = fit_circle(np.column_stack([1 + 2 * np.cos(t), 2 * np.sin(t)]))
    >>> [round(v, 9) + 0.0 for v in (*centre, radius, rms)]
    [1.0, 0.0, 2.0, 0.0]
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(points) < 3:
        raise ValueError(f"points: a circle needs at least 3 points, got {len(points)}")
    mean = points.mean(axis=0)
    centre, radius, _, ok = _kasa(_moments(points - mean).sum(axis=0)[None])
    if not ok[0]:
        raise ValueError("points: collinear, no circle fits them")
    distance = np.hypot(*(points - mean - centre[0]).T)
    rms = float(np.sqrt(np.mean((distance - radius[0]) ** 2)))
    return (float(centre[0, 0] + mean[0]), float(centre[0, 1] + mean[1])), float(radius[0]), rms


def _fit_cluster(points: np.ndarray, sensor: np.ndarray, spec: DetectorSpec, out: list) -> None:
    """Fit `points` (one cluster, in scan order) with circles, splitting as needed; append
    (x, y, r, points) rows to `out`."""
    count = len(points)
    if count < spec.min_points:
        _small_cluster(points, sensor, spec, out)
        return
    mean = points.mean(axis=0)
    moments = _moments(points - mean)
    centre, radius, sse, ok = _kasa(moments.sum(axis=0)[None])
    good = bool(ok[0]) and _acceptable(centre[0] + mean, radius[0], sse[0], points, sensor, spec)
    if good:
        out.append((*(centre[0] + mean), float(np.clip(radius[0], spec.min_radius,
                    spec.max_radius)), count))  # fmt: skip
        return
    if count < 2 * spec.min_points:
        if ok[0] and _faces_sensor(centre[0] + mean, points, sensor):
            r = float(np.clip(radius[0], spec.min_radius, spec.max_radius))
            out.append((*_behind(points, sensor, r, centre[0] + mean), r, count))
        else:
            _small_cluster(points, sensor, spec, out)
        return
    # Every split into two runs of at least min_points, fitted at once from prefix sums.
    prefix = np.cumsum(moments, axis=0)
    cuts = np.arange(spec.min_points, count - spec.min_points + 1)
    left = prefix[cuts - 1]
    right = prefix[-1] - left
    _, _, sse_left, ok_left = _kasa(left)
    _, _, sse_right, ok_right = _kasa(right)
    cost = np.where(ok_left & ok_right, sse_left + sse_right, np.inf)
    cut = int(cuts[np.argmin(cost)]) if np.isfinite(cost).any() else count // 2
    _fit_cluster(points[:cut], sensor, spec, out)
    _fit_cluster(points[cut:], sensor, spec, out)


def _faces_sensor(centre, points, sensor) -> bool:
    """True when the circle's centre lies beyond the points as the sensor sees them (a
    convex surface), not in front of them (a concave corner)."""
    mean = points.mean(axis=0)
    return float(np.dot(centre - sensor, mean - sensor)) > float(np.dot(mean - sensor,
                                                                       mean - sensor))  # fmt: skip


def _acceptable(centre, radius, sse, points, sensor, spec: DetectorSpec) -> bool:
    rms = math.sqrt(sse / len(points))
    return (
        rms <= spec.fit_tolerance
        and radius <= spec.max_radius
        and _faces_sensor(centre, points, sensor)
    )


def _behind(points: np.ndarray, sensor: np.ndarray, radius: float, centre=None) -> tuple:
    """A centre `radius` [m] behind the points' nearest one along its beam, or `centre` kept
    at its bearing but moved to that distance if given."""
    nearest = points[np.argmin(np.hypot(*(points - sensor).T))]
    through = nearest if centre is None else centre
    direction = through - sensor
    norm = float(np.hypot(*direction))
    if norm == 0:
        return (float(nearest[0]), float(nearest[1]))
    reach = float(np.hypot(*(nearest - sensor))) + radius
    return (float(sensor[0] + direction[0] / norm * reach),
            float(sensor[1] + direction[1] / norm * reach))  # fmt: skip


def _small_cluster(points: np.ndarray, sensor: np.ndarray, spec: DetectorSpec, out: list) -> None:
    # A disk at least as wide as the points are apart, behind the nearest of them.
    span = float(np.hypot(*(points[-1] - points[0]))) if len(points) > 1 else 0.0
    radius = float(np.clip(0.5 * span, spec.min_radius, spec.max_radius))
    mean = points.mean(axis=0)
    out.append((*_behind(points, sensor, radius, mean), radius, len(points)))


def _concave_corners(points: np.ndarray, angle: float, baseline: float) -> np.ndarray:
    """Where a cluster (in scan order, counter-clockwise) turns left by more than `angle`
    [rad], measured between neighbours at least `baseline` [m] along it on either side (so
    that range noise makes no corners): a disk's face seen from outside turns right, and two
    touching disks meet in a left turn. Returns the indices at which to split."""
    count = len(points)
    if count < 3:
        return np.zeros(0, dtype=int)
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    before = np.searchsorted(along, along - baseline, side="right") - 1
    after = np.searchsorted(along, along + baseline, side="left")
    inner = np.flatnonzero((before >= 0) & (after < count))
    if not len(inner):
        return np.zeros(0, dtype=int)
    incoming = points[inner] - points[before[inner]]
    outgoing = points[after[inner]] - points[inner]
    cross = incoming[:, 0] * outgoing[:, 1] - incoming[:, 1] * outgoing[:, 0]
    dot = (incoming * outgoing).sum(axis=1)
    turn = np.arctan2(cross, dot)
    sharp = turn > angle
    if not sharp.any():
        return np.zeros(0, dtype=int)
    # One split per run of sharp points, at the sharpest.
    runs = np.split(np.flatnonzero(sharp), np.flatnonzero(np.diff(np.flatnonzero(sharp)) > 1) + 1)
    return np.array([inner[run[np.argmax(turn[run])]] for run in runs], dtype=int)


def detect_disks(
    ranges: np.ndarray,
    angles: np.ndarray,
    origin: tuple[float, float, float],
    spec: DetectorSpec | None = None,
) -> np.ndarray:
    """The disks one scan shows: rows of x [m], y [m], radius [m] and the number of points
    each was fitted to.

    Parameters
    ----------
    ranges : ndarray, shape (beams,)
        Ranges [m], ``inf`` where a beam saw nothing.
    angles : ndarray, shape (beams,)
        Beam directions [rad] relative to the centre beam, increasing.
    origin : tuple of float
        The sensor's x [m], y [m] and centre-beam heading [rad].
    spec : DetectorSpec, optional
        How disks are found; default `DetectorSpec()`.

    Returns
    -------
    ndarray, shape (k, 4)

    Examples
    --------
    >>> from sim.core.sensors import cast_exact
    >>> angles = np.linspace(-0.5, 0.5, 201)
    >>> ranges = cast_exact((0, 0), angles, np.array([[2.0, 0.0]]), np.array([0.3]), None, 30)
    >>> (detect_disks(ranges, angles, (0.0, 0.0, 0.0)).round(6) + 0.0).tolist()
    [[2.0, 0.0, 0.3, 61.0]]
    """
    spec = spec or DetectorSpec()
    ranges = np.asarray(ranges, dtype=float)
    angles = np.asarray(angles, dtype=float)
    sensor = np.array(origin[:2], dtype=float)
    points, _ = scan_points(ranges, angles, origin)
    # Pieces: the clusters, cut again at their concave corners. A corner's own point could
    # lie on either disk, so it goes to neither.
    pieces: list[np.ndarray] = []
    offset = 0
    for beams in cluster_scan(ranges, spec.jump):
        count = len(beams)
        corners = _concave_corners(
            points[offset : offset + count], spec.corner_angle, spec.corner_baseline
        )
        starts = np.concatenate([[0], corners + 1])
        stops = np.concatenate([corners, [count]])
        pieces.extend(np.arange(a, b) + offset for a, b in zip(starts, stops, strict=True) if b > a)
        offset += count
    found: list = []
    if not pieces:
        return np.zeros((0, 4))
    points = points[np.concatenate(pieces)]
    lengths = np.array([len(piece) for piece in pieces])
    bounds = np.concatenate([[0], np.cumsum(lengths)])
    # Every piece big enough is fitted at once; those one circle does not fit are split.
    big = lengths >= spec.min_points
    first = bounds[:-1]
    piece = np.repeat(np.arange(len(lengths)), lengths)
    means = np.add.reduceat(points, first, axis=0) / lengths[:, None]
    moments = _moments(points - means[piece])
    centre, radius, sse, ok = _kasa(np.add.reduceat(moments, first, axis=0))
    centre = centre + means
    rms = np.sqrt(sse / lengths)
    facing = np.einsum("ij,ij->i", centre - sensor, means - sensor) > np.einsum(
        "ij,ij->i", means - sensor, means - sensor
    )
    good = big & ok & (rms <= spec.fit_tolerance) & (radius <= spec.max_radius) & facing
    clipped = np.clip(radius, spec.min_radius, spec.max_radius)
    for k in np.flatnonzero(good):
        found.append((centre[k, 0], centre[k, 1], clipped[k], lengths[k]))
    for k in np.flatnonzero(~good):
        own = points[bounds[k] : bounds[k + 1]]
        if big[k]:
            _fit_cluster(own, sensor, spec, found)
        else:
            _small_cluster(own, sensor, spec, found)
    return np.array(found, dtype=float).reshape(-1, 4)


def disk_rows(disks) -> np.ndarray:
    """`disks` as an array of one row per disk; of no columns when there are none."""
    disks = np.asarray(disks, dtype=float)
    return disks.reshape(len(disks), -1) if disks.size else disks.reshape(len(disks), 0)


def match_disks(found: np.ndarray, truth: np.ndarray, tolerance) -> tuple[np.ndarray, np.ndarray]:
    """Which of `found` (k, >=2: x, y, ...) lie on a disk of `truth` (n, >=2) and which disks
    of `truth` have one: found and true disks are paired nearest first, one to one, when
    their centres are within `tolerance` [m] (a number, or one per true disk).

    Returns
    -------
    tuple of ndarray
        The index of the true disk of each found one (-1 if none), and for each true disk
        the index of its found one (-1 if none).

    Examples
    --------
    >>> truth = np.array([[0.0, 0.0, 0.1], [1.0, 0.0, 0.1]])
    >>> found = np.array([[0.01, 0.0, 0.1], [0.0, 0.02, 0.1], [5.0, 5.0, 0.1]])
    >>> [m.tolist() for m in match_disks(found, truth, 0.05)]
    [[0, -1, -1], [0, -1]]
    """
    found, truth = disk_rows(found), disk_rows(truth)
    of_found = np.full(len(found), -1)
    of_truth = np.full(len(truth), -1)
    if not len(found) or not len(truth):
        return of_found, of_truth
    distance = np.hypot(
        found[:, None, 0] - truth[None, :, 0], found[:, None, 1] - truth[None, :, 1]
    )
    within = distance <= np.broadcast_to(np.asarray(tolerance, dtype=float), (len(truth),))
    order = np.argsort(np.where(within, distance, np.inf), axis=None)
    for flat in order[: int(within.sum())]:
        i, j = divmod(int(flat), len(truth))
        if of_found[i] < 0 and of_truth[j] < 0:
            of_found[i] = j
            of_truth[j] = i
    return of_found, of_truth


class DiskMap:
    """The disks seen so far.

    A sighting whose centre lies within either's radius of a mapped disk's centre is that
    disk; any other is a new disk. Sightings of one disk are averaged, weighted by the points
    each was fitted to, with one exception: a glimpse (fewer than `fitted_points` points:
    the edge of a disk mostly hidden, or a disk far away) is placed poorly, so it adds
    nothing to a disk already fitted, and the first fitted sighting of a disk replaces its
    glimpses.

    Parameters
    ----------
    fitted_points : int
        Points a sighting needs to count as fitted (`DetectorSpec.min_points`).

    Attributes
    ----------
    disks : ndarray, shape (n, 3)
        x [m], y [m] and radius [m] of each mapped disk, in the order they were first seen.
    first_seen : ndarray, shape (n,)
        When each was first seen [s].

    Examples
    --------
    >>> seen = DiskMap()
    >>> seen.add(np.array([[1.0, 0.0, 0.1, 4]]), time=0.0).tolist()
    [0]
    >>> seen.add(np.array([[1.02, 0.0, 0.1, 12], [3.0, 0.0, 0.2, 5]]), time=0.5).tolist()
    [1]
    >>> seen.disks.round(3).tolist()
    [[1.015, 0.0, 0.1], [3.0, 0.0, 0.2]]
    """

    __slots__ = ("_first", "_fitted", "_fitted_points", "_rows", "_weight")

    def __init__(self, fitted_points: int = 4) -> None:
        self._fitted_points = int(fitted_points)
        self._rows = np.zeros((0, 3))
        self._weight = np.zeros(0)
        self._first = np.zeros(0)
        self._fitted = np.zeros(0, dtype=bool)

    def __len__(self) -> int:
        return len(self._rows)

    @property
    def disks(self) -> np.ndarray:
        return self._rows.copy()

    @property
    def first_seen(self) -> np.ndarray:
        return self._first.copy()

    @property
    def fitted(self) -> np.ndarray:
        """Whether each disk has had a fitted sighting (False: glimpses only)."""
        return self._fitted.copy()

    def add(self, sightings: np.ndarray, time: float) -> np.ndarray:
        """Merge `sightings` (k, 4: x, y, radius, points), as `detect_disks` gives them;
        returns the indices of the disks they added to the map."""
        sightings = np.asarray(sightings, dtype=float).reshape(-1, 4)
        added = []
        for x, y, radius, weight in sightings:
            rows = self._rows
            fitted = weight >= self._fitted_points
            distance = np.hypot(rows[:, 0] - x, rows[:, 1] - y)
            same = np.flatnonzero(distance < np.maximum(rows[:, 2], radius))
            if len(same) and self._fitted[same].any():
                if not fitted:
                    continue  # a glimpse of a disk already fitted adds nothing
                same = same[self._fitted[same]]
            if not len(same):
                self._rows = np.vstack([rows, [x, y, radius]])
                self._weight = np.append(self._weight, weight)
                self._first = np.append(self._first, time)
                self._fitted = np.append(self._fitted, fitted)
                added.append(len(self._rows) - 1)
                continue
            k = int(same[np.argmin(distance[same])])
            if fitted and not self._fitted[k]:
                rows[k] = (x, y, radius)  # the first fit replaces the glimpses
                self._weight[k] = weight
                self._fitted[k] = True
                continue
            total = self._weight[k] + weight
            rows[k] = (rows[k] * self._weight[k] + np.array([x, y, radius]) * weight) / total
            self._weight[k] = total
        return np.array(added, dtype=int)
