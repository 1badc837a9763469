"""Build the BARN world bundle that ships with the package from the challenge's world files.

Reads every ``world_N.world`` of FOLDER (laid out as the challenge's
``jackal_helper/worlds/BARN``, with ``path_files/path_N.npy`` or ``path_N.npy`` beside each
world) with the testbed's own SDF importer, and writes their cylinders and reference paths
as one compressed NumPy archive.

Usage::

    python tools/barn/bundle.py FOLDER [--out scenarios/barn/worlds.npz]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.errors import TestbedError
from sim.experiments.worlds.barn import read_bundle, read_world_folder, write_bundle

ROOT = Path(__file__).resolve().parents[2]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="folder of world_N.world files")
    parser.add_argument(
        "--out", type=Path, default=ROOT / "scenarios" / "barn" / "worlds.npz", help="bundle"
    )
    args = parser.parse_args(argv)
    try:
        worlds = read_world_folder(args.folder)
        write_bundle(worlds, args.out)
        again = read_bundle(args.out)
    except TestbedError as err:
        print(f"bundle: {err}", file=sys.stderr)
        return 2
    cylinders = sum(len(w.obstacles) for w in again.values())
    print(
        f"wrote {len(again)} worlds ({cylinders} cylinders) to {args.out}: "
        f"{args.out.stat().st_size / 1024:.1f} KiB"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
