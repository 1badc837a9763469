"""What hostile inputs cost: the parse time of a malformed SDF world and of a URDF holding a
long comment, and the exit code, wall time and peak memory of the commands fed the inputs
that used to exhaust the machine.

Part 1 times, in this process, `sim.experiments.worlds.gazebo.read_sdf` on a malformed world
of --sdf-kb kilobytes and `sim.core.robot.load_robot_geometry` on the bundled robot's URDF
with a --comment-mb megabyte comment (its size limit raised to let it in), best of
--repeat. With --old it also times what they replaced: the regular expression that looked
for moving obstacles in the text, and ``xml.etree.ElementTree.parse``.

Part 2 runs each command in a child process (``python -m sim`` from the repository root, so
it is this checkout's code) and reports its exit code, the start of its one line on stderr,
its wall time and its peak resident memory, from the resource usage ``os.wait4`` returns
for it. The never-arriving run (``sim.max_time = 1e9``) goes to the default step limit,
about 1.5 minutes on one core; --quick gives it a limit of 50 000 steps instead.

Usage::

    python benchmarks/hostile_inputs.py [--sdf-kb 800] [--comment-mb 20] [--repeat 3]
        [--old] [--quick]
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from _hostile import commented_urdf, huge_generator_line, malformed_sdf, never_arriving, scenario
from _hostile import write as write_file
from _measure import measured

from sim.core.robot import load_robot_geometry
from sim.errors import TestbedError
from sim.experiments.worlds.gazebo import read_sdf

ROOT = Path(__file__).resolve().parent.parent

# The expression the importer used before (one scan of the rest of the file per model).
_OLD_PLUGIN = re.compile(
    r"<model\s+name=['\"]([^'\"]*)['\"].*?<plugin[^>]*filename=['\"]([^'\"]*)", re.DOTALL
)


def _best(repeat: int, work) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        work()
        times.append(time.perf_counter() - started)
    return min(times)


def _refused(call) -> None:
    with contextlib.suppress(TestbedError):  # the malformed world is refused, as it must be
        call()


def parse_times(folder: Path, sdf_kb: int, comment_mb: float, repeat: int, old: bool) -> None:
    sdf = write_file(folder, "malformed.world", malformed_sdf(sdf_kb * 1000))
    urdf = write_file(folder, "commented.urdf", commented_urdf(int(comment_mb * 1e6)))
    limit = int(2 * urdf.stat().st_size)
    rows = [
        (f"malformed SDF, {sdf.stat().st_size / 1e3:.0f} kB", "read_sdf",
         _best(repeat, lambda: _refused(lambda: read_sdf(sdf)))),
        (f"URDF with a {comment_mb:g} MB comment", "load_robot_geometry",
         _best(repeat, lambda: load_robot_geometry(urdf, max_bytes=limit))),
    ]  # fmt: skip
    if old:
        text = sdf.read_text()
        rows.append((rows[0][0], "the old regular expression",
                     _best(1, lambda: _OLD_PLUGIN.search(text))))  # fmt: skip
        rows.append((rows[1][0], "xml.etree.ElementTree.parse",
                     _best(1, lambda: ElementTree.parse(urdf))))  # fmt: skip
    print("| Input | Parsed by | Time [s] |")
    print("| --- | --- | --- |")
    for what, how, seconds in rows:
        print(f"| {what} | {how} | {seconds:.3f} |")


def command_costs(folder: Path, quick: bool) -> None:
    write_file(folder, "never.toml", never_arriving(50_000 if quick else None))
    write_file(folder, "tiny_step.toml", scenario(sim={"timestep": 1e-9}))
    write_file(folder, "far.toml", scenario(100_000.0))
    write_file(folder, "huge.jsonl", huge_generator_line())
    big = folder / "big.urdf"
    with big.open("wb") as handle:  # 200 MB: written once, refused by its size
        handle.write(commented_urdf(200_000_000))
    write_file(folder, "big_urdf.toml", scenario(robot={"urdf": str(big)}))
    cases = [
        ("sim.max_time = 1e9, never arrives" + (" (50 000 steps)" if quick else ""),
         ["run", "never.toml"]),
        ("sim.timestep = 1e-9", ["run", "tiny_step.toml"]),
        ("goal 100 km away", ["run", "far.toml"]),
        ("a results line asking for 10^6 disks", ["report", "huge.jsonl", "--out", "r.html"]),
        ("world generate --disks 1e8 1e8",
         ["world", "generate", "--disks", "100000000", "100000000", "--out", "w.toml"]),
        ("a URDF of 200 MB", ["run", "big_urdf.toml"]),
        ("/dev/zero as the scenario", ["run", "/dev/zero"]),
        ("/dev/zero as the results", ["report", "/dev/zero", "--out", "z.html"]),
    ]  # fmt: skip
    print()
    print("| Input | Command | Exit | Wall time [s] | Peak memory [MB] | stderr |")
    print("| --- | --- | --- | --- | --- | --- |")
    for what, argv in cases:
        done = measured([sys.executable, "-m", "sim", *argv], folder, env=_env())
        line = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""
        shown = line if len(line) <= 90 else line[:87] + "..."
        print(f"| {what} | testbed {argv[0]} | {done.code} | {done.seconds:.1f} | "
              f"{done.peak_mb:.0f} | {shown.replace('|', '/')} |")  # fmt: skip


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sdf-kb", type=int, default=800, help="size of the malformed SDF")
    parser.add_argument("--comment-mb", type=float, default=20.0, help="the URDF's comment")
    parser.add_argument("--repeat", type=int, default=3, help="parses timed; the least shown")
    parser.add_argument("--old", action="store_true", help="also time the old parsers")
    parser.add_argument("--quick", action="store_true", help="stop the endless run early")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        parse_times(Path(folder), args.sdf_kb, args.comment_mb, args.repeat, args.old)
        command_costs(Path(folder), args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
