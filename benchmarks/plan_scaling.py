"""Planning time against the number of disks, for every method and for extremitypathfinder.

For each size and each kind of world (disjoint, overlapping; see ``_worlds``) the script
plans from the left to the right side of the field with every method of `planner` (least
planning time of ``--repeats`` runs, each with garbage collected before it and not during
it, as `timeit` does and reports, since on a shared machine other work only ever adds time;
path length; nodes of the searched tree), then solves
the same world with extremitypathfinder on the inflated disks drawn as circumscribed
16-gons, and prints its preparation and query times beside ``exact`` with the time ratio
and the path-length difference. The circumscribed polygons contain the disks, so the
polygon path can never be shorter than ``exact``'s; it should be longer by about the
polygons' excess only (1/cos(pi/16) - 1, about 2 %), unless the polygons close a gap the
disks leave open. Anything else is reported under "Checks".

extremitypathfinder's preparation grows about quadratically with the number of vertices
(about a minute for 100 disjoint disks), so it runs only up to ``--epf-max`` disks and
the other cells say "skipped". Its preparation is timed once; its query is the least of
``--repeats``.

Progress goes to stderr, the table to stdout, row by row.

Examples
--------
    python benchmarks/plan_scaling.py
    python benchmarks/plan_scaling.py --sizes 10 30 --repeats 5 --seed 3
    python benchmarks/plan_scaling.py --no-epf --sizes 100 300 1000 3000
    python benchmarks/plan_scaling.py --no-epf --methods exact --repeats 1 --sizes 10000 100000
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import time
import tracemalloc
from dataclasses import dataclass, field

import numpy as np
from _timing import timed_plan
from _worlds import KINDS, World, random_world, regular_polygon  # also makes planner importable

from planner import METHODS, InvalidProblemError, Plan, plan

SIDES = 16
#: Relative excess of a circumscribed regular polygon over its disk.
POLYGON_EXCESS = 1.0 / math.cos(math.pi / SIDES) - 1.0
#: Below this [m] a path point is taken to be inside an inflated disk.
CLEARANCE_TOL = 1e-6
#: Relative tolerance of length comparisons.
LENGTH_RTOL = 1e-7

#: (kind, size, limit [s], peak memory limit [MB] or None) targets for `exact`; kind None
#: means every kind.
TARGETS: tuple[tuple[str | None, int, float, float | None], ...] = (
    ("overlapping", 300, 0.1, None),
    (None, 1000, 2.0, None),
    (None, 10_000, 5.0, 1024.0),
    (None, 100_000, 120.0, 4096.0),
)


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def out(line: str = "") -> None:
    print(line, flush=True)


# ---- measurements -----------------------------------------------------------------------


@dataclass
class MethodResult:
    found: bool
    length: float
    nodes: int
    times: list[float]
    min_clearance: float

    @property
    def time(self) -> float:
        return min(self.times)


@dataclass
class EpfResult:
    status: str  # "ok", "no path", "skipped", "not run", "error"
    message: str = ""
    prep: float = math.nan
    query: float = math.nan
    length: float = math.nan
    holes: int = 0
    vertices: int = 0
    closed_gaps: int = 0
    pockets: int = 0
    on_boundary: bool = False
    min_clearance: float = math.nan


@dataclass
class Row:
    world: World
    methods: dict[str, MethodResult] = field(default_factory=dict)
    epf: EpfResult | None = None
    exact_peak_mb: float = math.nan


def exact_peak_mb(world: World) -> float:
    """Peak memory [MB] that numpy and Python allocate while `exact` plans `world`, in a run
    of its own (tracemalloc slows the run, so it is not one of the timed ones)."""
    problem = world.problem()
    tracemalloc.start()
    try:
        plan(problem, "exact")
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def min_clearance(points: np.ndarray, world: World) -> float:
    """Smallest distance [m] from `points` (m, 2) to an inflated disk; negative inside."""
    if not world.disks or len(points) == 0:
        return math.inf
    centers = np.array([d.center for d in world.disks])
    radii = np.array([d.radius for d in world.disks]) + world.inflation
    best = math.inf
    for start in range(0, len(points), 512):
        chunk = points[start : start + 512]
        d = np.hypot(*(chunk[:, None, :] - centers[None]).transpose(2, 0, 1)) - radii
        best = min(best, float(d.min()))
    return best


def polyline_points(vertices, ds: float = 0.01) -> np.ndarray:
    vertices = np.asarray(vertices, dtype=float)
    pieces = [vertices[:1]]
    for p, q in itertools.pairwise(vertices):
        count = max(math.ceil(math.dist(p, q) / ds), 1)
        t = np.linspace(0.0, 1.0, count + 1)[1:, None]
        pieces.append(p + t * (q - p))
    return np.vstack(pieces)


def run_method(world: World, method: str, repeats: int) -> MethodResult:
    problem = world.problem()
    plans: list[Plan] = [timed_plan(problem, method) for _ in range(repeats)]
    first = plans[0]
    clearance = math.inf
    if first.found:
        clearance = min_clearance(first.trajectory.sample(0.01)[:, :2], world)
    return MethodResult(
        found=first.found,
        length=first.length,
        nodes=first.tree.counts()["nodes"],
        times=[p.plan_time for p in plans],
        min_clearance=clearance,
    )


def epf_holes(world: World):
    """The inflated disks as clockwise hole polygons, overlapping ones merged.

    Returns (holes, closed_gaps, pockets): `closed_gaps` counts pairs of disjoint inflated
    disks whose polygons overlap; `pockets` counts free regions enclosed by a merged
    polygon, which are dropped (start and goal lie outside every polygon's hull).
    """
    import shapely
    from scipy.spatial import cKDTree
    from shapely.geometry import Polygon
    from shapely.geometry.polygon import orient

    inflated = world.inflated()
    polygons = [Polygon(regular_polygon(d, SIDES)) for d in inflated]
    closed_gaps = 0
    if len(inflated) > 1:
        centers = np.array([d.center for d in inflated])
        radii = np.array([d.radius for d in inflated])
        reach = 2.0 * float(radii.max()) * (1.0 + POLYGON_EXCESS)
        pairs = cKDTree(centers).query_pairs(reach, output_type="ndarray")
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            apart = np.hypot(*(centers[i] - centers[j]).T) > radii[i] + radii[j]
            geoms = np.array(polygons, dtype=object)
            closed_gaps = int(
                np.count_nonzero(shapely.intersects(geoms[i[apart]], geoms[j[apart]]))
            )
    union = shapely.unary_union(polygons)
    parts = [] if union.is_empty else list(getattr(union, "geoms", [union]))
    holes, pockets = [], 0
    for part in parts:
        pockets += len(part.interiors)
        shell = Polygon(part.exterior).simplify(0.0)
        shell = orient(shell, sign=-1.0)  # clockwise, as extremitypathfinder wants holes
        holes.append(np.asarray(shell.exterior.coords)[:-1])
    return holes, closed_gaps, pockets


def run_epf(world: World, repeats: int) -> EpfResult:
    from extremitypathfinder import PolygonEnvironment
    from extremitypathfinder.utils import check_data_requirements

    holes, closed_gaps, pockets = epf_holes(world)
    x0, y0, x1, y1 = world.bounds()
    margin = max(x1 - x0, y1 - y0)
    # Counter-clockwise, far enough out that no shortest path comes near it.
    boundary = np.array(
        [(x0 - margin, y0 - margin), (x1 + margin, y0 - margin),
         (x1 + margin, y1 + margin), (x0 - margin, y1 + margin)]
    )  # fmt: skip
    result = EpfResult(
        status="ok",
        holes=len(holes),
        vertices=sum(len(h) for h in holes),
        closed_gaps=closed_gaps,
        pockets=pockets,
    )
    check_data_requirements(boundary, holes)
    log(
        f"    extremitypathfinder: preparing {result.holes} holes, {result.vertices} "
        "vertices (timed once) ..."
    )
    env = PolygonEnvironment()
    started = time.perf_counter()
    env.store(boundary, holes, validate=False)
    if not env.prepared:  # store() prepares in 2.7; older versions need prepare()
        env.prepare()
    result.prep = time.perf_counter() - started
    log(f"    extremitypathfinder: prepared in {result.prep:.2f} s")
    for name, point in (("start", world.start), ("goal", world.goal)):
        if not env.within_map(np.asarray(point, dtype=float)):
            result.status = "error"
            result.message = f"{name} not in the polygon free space"
            return result
    times, path, length = [], [], None
    for _ in range(repeats):
        started = time.perf_counter()
        path, length = env.find_shortest_path(world.start, world.goal, verify=False)
        times.append(time.perf_counter() - started)
    result.query = min(times)
    if length is None:
        result.status = "no path"
        return result
    result.length = float(length)
    points = np.asarray(path, dtype=float)
    result.on_boundary = bool(
        np.isclose(points[:, 0], boundary[0, 0]).any()
        or np.isclose(points[:, 0], boundary[1, 0]).any()
        or np.isclose(points[:, 1], boundary[0, 1]).any()
        or np.isclose(points[:, 1], boundary[2, 1]).any()
    )
    result.min_clearance = min_clearance(polyline_points(points), world)
    return result


# ---- table ------------------------------------------------------------------------------

WORLD_W = 17
METHOD_W = 24
EPF_W = 62


def fmt_ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f}" if seconds * 1e3 < 1e5 else f"{seconds * 1e3:.0f}"


def fmt_ratio(ratio: float) -> str:
    if not math.isfinite(ratio):
        return "-"
    return f"{ratio:.0f}x" if ratio >= 100 else f"{ratio:.1f}x"


def header(epf_label: str, methods) -> list[str]:
    top = f"{'world':<11} {'disks':>6}"
    sub = " " * (WORLD_W + 1)
    for method in methods:
        top += f" | {method:^{METHOD_W}}"
        sub += f" | {'ms':>8} {'length':>8} {'nodes':>6}"
    top += f" | {'exact':>7}"
    sub += f" | {'peak MB':>7}"
    top += f" | {epf_label:^{EPF_W}}"
    sub += (
        f" | {'prep s':>7} {'query ms':>8} {'length':>8} {'tot/ex':>8} {'qry/ex':>7}"
        f" {'length - exact':>18}"
    )
    return [top, sub, "-" * len(sub)]


def row_line(row: Row) -> str:
    line = f"{row.world.kind:<11} {row.world.size:>6}"
    for r in row.methods.values():
        length = f"{r.length:.3f}" if r.found else "no path"
        line += f" | {fmt_ms(r.time):>8} {length:>8} {r.nodes:>6}"
    line += f" | {row.exact_peak_mb:>7.1f}"
    epf, exact = row.epf, row.methods.get("exact")
    if epf is None or epf.status in ("skipped", "not run", "error"):
        text = epf.message if epf is not None else ""
        line += f" | {text:<{EPF_W}}"
        return line.rstrip()
    length = f"{epf.length:.3f}" if epf.status == "ok" else "no path"
    total_ratio = (epf.prep + epf.query) / exact.time
    query_ratio = epf.query / exact.time
    if epf.status == "ok" and exact.found:
        diff = epf.length - exact.length
        delta = f"{diff:+.4f} ({diff / exact.length:+.2%})"
    else:
        delta = "-"
    line += (
        f" | {epf.prep:>7.2f} {fmt_ms(epf.query):>8} {length:>8} {fmt_ratio(total_ratio):>8}"
        f" {fmt_ratio(query_ratio):>7} {delta:>18}"
    )
    return line


# ---- checks -----------------------------------------------------------------------------


def checks(row: Row) -> list[str]:
    """Anything unexpected about one world's results."""
    w, notes = row.world, []
    tag = f"{w.kind} n={w.size} seed={w.seed}"
    exact = row.methods["exact"]
    for method, r in row.methods.items():
        if r.found and r.min_clearance < -CLEARANCE_TOL:
            notes.append(
                f"{tag}: {method} path enters an inflated disk by {-r.min_clearance:.3g} m"
            )
        if method == "exact":
            continue
        if r.found and exact.found and r.length < exact.length * (1 - LENGTH_RTOL):
            notes.append(
                f"{tag}: {method} ({r.length:.6f} m) is shorter than exact "
                f"({exact.length:.6f} m): exact is not optimal"
            )
        if exact.found and not r.found:
            notes.append(f"{tag}: {method} found no path; exact found {exact.length:.3f} m")
        elif r.found and exact.found and r.length > exact.length * 1.05:
            notes.append(
                f"{tag}: {method} path is {r.length / exact.length - 1:.1%} longer than exact's"
            )
        if r.found and not exact.found:
            notes.append(f"{tag}: {method} found a path but exact did not")
    epf = row.epf
    if epf is None or epf.status in ("skipped", "not run"):
        return notes
    if epf.status == "error":
        notes.append(f"{tag}: extremitypathfinder failed: {epf.message}")
        return notes
    if epf.status == "no path":
        if exact.found:
            notes.append(
                f"{tag}: extremitypathfinder found no path (16-gons closed "
                f"{epf.closed_gaps} gaps); exact found {exact.length:.3f} m"
            )
        return notes
    if not exact.found:
        notes.append(f"{tag}: extremitypathfinder found {epf.length:.3f} m but exact no path")
        return notes
    rel = epf.length / exact.length - 1.0
    if rel < -LENGTH_RTOL:
        notes.append(
            f"{tag}: extremitypathfinder ({epf.length:.6f} m) is shorter than exact "
            f"({exact.length:.6f} m) around polygons that contain the disks: a bug"
        )
    elif rel > POLYGON_EXCESS:
        why = (
            f"the 16-gons close {epf.closed_gaps} gaps between disjoint disks"
            if epf.closed_gaps
            else "the 16-gons close no gap, so this is unexplained"
        )
        notes.append(
            f"{tag}: extremitypathfinder is {rel:.2%} longer than exact, more than the "
            f"16-gon excess {POLYGON_EXCESS:.2%}; {why}"
        )
    if epf.min_clearance < -CLEARANCE_TOL:
        notes.append(
            f"{tag}: extremitypathfinder path enters an inflated disk by {-epf.min_clearance:.3g} m"
        )
    if epf.on_boundary:
        notes.append(f"{tag}: extremitypathfinder path touches the outer boundary")
    return notes


def target_lines(rows: list[Row]) -> list[str]:
    lines = []
    for kind, size, limit, memory in TARGETS:
        kinds = [kind] if kind else list(KINDS)
        for k in kinds:
            label = f"exact, {k} {size} disks <= {fmt_ms(limit)} ms"
            if memory is not None:
                label += f", <= {memory:.0f} MB"
            match = [r for r in rows if r.world.kind == k and r.world.size == size]
            if not match:
                lines.append(f"  {label:<56} not measured (size or kind not run)")
                continue
            measured = match[0].methods["exact"].time
            peak = match[0].exact_peak_mb
            ok = measured <= limit and (memory is None or peak <= memory)
            verdict = "PASS" if ok else "FAIL"
            lines.append(
                f"  {label:<56} {verdict}  measured {fmt_ms(measured)} ms, {peak:.0f} MB peak"
            )
    return lines


# ---- main -------------------------------------------------------------------------------


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=(
            "Planning time of every planner method against the number of disks, on "
            "seeded disjoint and overlapping worlds, beside extremitypathfinder on the "
            "same disks as circumscribed 16-gons."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument(
        "--sizes", type=int, nargs="+", default=[10, 30, 100, 300, 1000], help="disk counts"
    )
    parser.add_argument(
        "--repeats", type=int, default=3, help="runs per method; the least time is shown"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of every world")
    parser.add_argument(
        "--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="kinds of world"
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        choices=METHODS,
        default=list(METHODS),
        help="methods to run (exact always runs); the paper's two are slow beyond 3000 disks",
    )
    parser.add_argument("--no-epf", action="store_true", help="do not run extremitypathfinder")
    parser.add_argument(
        "--epf-max",
        type=int,
        default=100,
        help="largest disk count extremitypathfinder is run on (it is slow)",
    )
    args = parser.parse_args(argv)
    args.methods = [m for m in METHODS if m in args.methods or m == "exact"]
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    if any(n < 0 for n in args.sizes):
        parser.error("--sizes must be >= 0")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    began = time.perf_counter()
    epf_available = False
    epf_version = ""
    if not args.no_epf:
        try:
            from importlib.metadata import version

            import extremitypathfinder  # noqa: F401
            import shapely  # noqa: F401

            epf_available = True
            epf_version = version("extremitypathfinder")
        except ImportError as err:
            log(f"extremitypathfinder comparison unavailable: {err}")

    # Warm up imports and caches so the first timed run is not penalised.
    warm = random_world("overlapping", 10, seed=args.seed).problem()
    for method in METHODS:
        plan(warm, method)

    out(
        f"Planning time vs number of disks: least of {args.repeats} runs; "
        f"worlds random_world(kind, n, seed={args.seed})"
    )
    epf_label = f"extremitypathfinder {epf_version}, {SIDES}-gons".strip()
    for line in header(epf_label, args.methods):
        out(line)

    rows: list[Row] = []
    for kind in args.kinds:
        for n in args.sizes:
            world = random_world(kind, n, seed=args.seed)
            try:
                world.problem()
            except InvalidProblemError as err:  # the generator guarantees this never happens
                log(f"{kind} n={n}: invalid world: {err}")
                continue
            log(f"[{kind} n={n}] field {world.field[2]:.1f} m square, seed {args.seed}")
            row = Row(world)
            for method in args.methods:
                r = run_method(world, method, args.repeats)
                row.methods[method] = r
                what = f"{r.length:.3f} m" if r.found else "no path"
                spread = f"{fmt_ms(min(r.times))}..{fmt_ms(max(r.times))}"
                log(f"    {method}: {fmt_ms(r.time)} ms ({spread}), {what}, {r.nodes} nodes")
            row.exact_peak_mb = exact_peak_mb(world)
            log(f"    exact: {row.exact_peak_mb:.1f} MB peak")
            if args.no_epf:
                row.epf = EpfResult("not run", "not run (--no-epf)")
            elif not epf_available:
                row.epf = EpfResult("not run", "not run (extremitypathfinder not installed)")
            elif n > args.epf_max:
                row.epf = EpfResult("skipped", f"skipped (> {args.epf_max} disks, --epf-max)")
            else:
                try:
                    row.epf = run_epf(world, args.repeats)
                except Exception as err:  # report, never stop the table
                    row.epf = EpfResult("error", f"error: {type(err).__name__}: {err}")
                epf = row.epf
                if epf.status in ("ok", "no path"):
                    what = f"{epf.length:.3f} m" if epf.status == "ok" else "no path"
                    log(f"    extremitypathfinder: query {fmt_ms(epf.query)} ms, {what}")
                else:
                    log(f"    extremitypathfinder: {epf.message}")
            rows.append(row)
            out(row_line(row))

    out()
    out("Columns: ms = planning time [ms] (Plan.plan_time); length = path length [m];")
    out("nodes = nodes of the searched tree; exact peak MB = peak of what Python and numpy")
    out("allocate while exact plans (tracemalloc, one untimed run).")
    out(f"extremitypathfinder: each inflated disk as a {SIDES}-gon circumscribed about it,")
    out("overlapping polygons merged (shapely), inside a")
    out("far rectangle; prep s = store() including prepare(), one run; query ms = least of")
    out(f"{args.repeats} find_shortest_path(); tot/ex = (prep + query) / exact, qry/ex = query /")
    out("exact; length - exact in m and relative. Polygon conversion time is not included.")
    epf_rows = [r for r in rows if r.epf is not None and r.epf.status in ("ok", "no path")]
    for r in epf_rows:
        e = r.epf
        out(
            f"  {r.world.kind} n={r.world.size}: {e.holes} polygons, {e.vertices} vertices, "
            f"{e.closed_gaps} gaps between disjoint disks closed by the {SIDES}-gons, "
            f"{e.pockets} enclosed pockets dropped"
        )
    skipped = [r for r in rows if r.epf is not None and r.epf.status == "skipped"]
    if skipped:
        sizes = sorted({r.world.size for r in skipped})
        out(
            f"extremitypathfinder skipped for {', '.join(map(str, sizes))} disks "
            f"(> --epf-max {args.epf_max}); raise --epf-max to run it (slow)."
        )

    out()
    out("Targets for exact:")
    for line in target_lines(rows):
        out(line)

    notes = [note for row in rows for note in checks(row)]
    out()
    out("Checks:" if notes else "Checks: nothing unexpected.")
    for note in notes:
        out(f"  - {note}")
    out()
    out(f"Total run time {time.perf_counter() - began:.0f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
