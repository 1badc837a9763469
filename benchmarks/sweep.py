"""Runs per minute of a local sweep with 1 and 2 worker processes, on one job list.

The job list is `--worlds` random worlds of the default generator, run with the exact
planner. Each measurement is the whole `sim.experiments.sweep.sweep` call, pool start-up
included, into a fresh results file; the results of every worker count must be identical.
"Workers busy" is the CPU time the workers used over their wall time: below 100 %, other
processes shared the cores. The ceiling is the speed-up of a pure-Python loop run side by side
in as many processes, the most any work gets from this machine at that moment.

Usage::

    python benchmarks/sweep.py [--worlds 120] [--workers 1 2] [--repeat 1] [--seed 0]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import resource
import tempfile
import time
from pathlib import Path

from sim.experiments.sweep import TIMING_KEYS, generated_worlds, make_jobs, sweep
from sim.experiments.worlds.generate import WorldSpec


def _spin(iterations: int) -> float:
    """Wall time [s] of a fixed pure-Python loop."""
    started = time.perf_counter()
    total = 0
    for i in range(iterations):
        total += i * i
    return time.perf_counter() - started


def ceiling(workers: int, iterations: int = 5_000_000) -> float:
    """The speed-up `workers` processes get on this machine right now with no shared work:
    `workers` times one loop's time alone over its time beside `workers` - 1 others."""
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        pool.map(_spin, [1] * workers)  # start every process first
        # Best of three, as other processes can only slow a loop down.
        alone = min(pool.map(_spin, [iterations])[0] for _ in range(3))
        together = min(max(pool.map(_spin, [iterations] * workers)) for _ in range(3))
    return workers * alone / together


def _deterministic(records) -> list[dict]:
    return sorted(
        ({k: v for k, v in r.items() if k not in TIMING_KEYS} for r in records),
        key=lambda r: r["id"],
    )


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def measure(jobs, workers: int, folder: Path) -> tuple[float, float, list[dict]]:
    """Wall time [s] of sweeping `jobs` with `workers` processes, the CPU time [s] its
    workers used, and the records."""
    out = folder / f"results-{workers}-{time.monotonic_ns()}.jsonl"
    cpu = _children_cpu()
    started = time.perf_counter()
    report = sweep(jobs, out, workers=workers, progress=False)
    elapsed = time.perf_counter() - started
    if report.errors:
        raise SystemExit(f"{report.errors} runs raised errors; see {out}")
    return elapsed, _children_cpu() - cpu, _deterministic(report.records)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--worlds", type=int, default=120, help="random worlds (default: 120)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts")
    parser.add_argument("--repeat", type=int, default=1, help="best of this many sweeps each")
    parser.add_argument("--seed", type=int, default=0, help="seed of the worlds (default: 0)")
    args = parser.parse_args()

    spec = WorldSpec(seed=args.seed)
    jobs = make_jobs(generated_worlds(spec, args.worlds), ["exact"])
    print(
        f"{len(jobs)} runs: {args.worlds} worlds of {spec.disks[0]}-{spec.disks[1]} disks, "
        f"density {spec.density}, method exact; {os.cpu_count()} cores"
    )
    best: dict[int, tuple[float, float]] = {}
    reference = None
    with tempfile.TemporaryDirectory() as folder:
        for repeat in range(1, args.repeat + 1):
            walls = {}
            for workers in args.workers:
                load = os.getloadavg()[0]
                elapsed, cpu, records = measure(jobs, workers, Path(folder))
                # Below 100 %, other processes took part of the cores the workers had.
                share = cpu / (elapsed * workers)
                print(
                    f"  {workers} workers: {elapsed:6.2f} s, workers busy {100 * share:3.0f} % "
                    f"of their cores (load average before: {load:.2f})"
                )
                walls[workers] = elapsed
                best[workers] = min((elapsed, cpu), best.get(workers, (float("inf"), 0.0)))
                if reference is None:
                    reference = records
                elif records != reference:
                    raise SystemExit(f"results with {workers} workers differ from the first")
            # Measured back to back, so both most likely saw the same load from other processes.
            first = args.workers[0]
            paired = ", ".join(f"{w}: {walls[first] / walls[w]:.2f}x" for w in args.workers[1:])
            print(f"  repeat {repeat}, speed-up vs {first} worker(s) in this repeat: {paired}")

    limits = ", ".join(f"{w} processes {ceiling(w):.2f}x" for w in args.workers if w > 1)
    print(f"  ceiling of this machine now, a pure-Python loop alone vs side by side: {limits}")

    base = best[args.workers[0]][0]
    print(
        f"\n| workers | runs | wall [s] | runs/min | speed-up vs {args.workers[0]} "
        "| worker CPU per run [s] |"
    )
    print("| ---: | ---: | ---: | ---: | ---: | ---: |")
    for workers in args.workers:
        elapsed, cpu = best[workers]
        print(
            f"| {workers} | {len(jobs)} | {elapsed:.2f} | {len(jobs) / elapsed * 60:.1f} | "
            f"{base / elapsed:.2f}x | {cpu / len(jobs):.3f} |"
        )
    print("\nresults identical for every worker count")


if __name__ == "__main__":
    main()
