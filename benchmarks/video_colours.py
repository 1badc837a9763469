"""How many pixels of each overlay colour a run's MP4 and GIF show in their last frame: the
video is made by `testbed run --video`, as a user makes it, once in each format.

    python benchmarks/video_colours.py SCENARIO.toml [--frames DIR]

The GIF is counted exactly (its palette holds every overlay colour); the MP4 within a
tolerance, since the codec blurs colours, thin bands most. --frames keeps both last frames
as PNG files to look at.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import imageio.v3 as iio
import numpy as np

from sim.media.overlay import (
    CONTACT_RGB,
    GOAL_RGB,
    PATH_RGB,
    ROBOT_RGB,
    TRACE_ON_GROUND_RGB,
)

COLOURS = {
    "planned path": PATH_RGB,
    "driven trace": TRACE_ON_GROUND_RGB,
    "robot": ROBOT_RGB,
    "goal": GOAL_RGB,
    "contact": CONTACT_RGB,
}
#: Summed |ΔR| + |ΔG| + |ΔB| within which an MP4 pixel counts as a colour.
MP4_TOLERANCE = 40


def last_frame(path: Path) -> np.ndarray:
    if path.suffix == ".gif":
        *_, frame = iio.imiter(path)
    else:
        *_, frame = iio.imiter(path, plugin="FFMPEG")
    return np.asarray(frame)[..., :3]


def count(frame: np.ndarray, colour: tuple[int, int, int], tolerance: int) -> int:
    distance = np.abs(frame.astype(int) - np.asarray(colour)).sum(axis=-1)
    return int((distance <= tolerance).sum())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", type=Path)
    parser.add_argument("--frames", type=Path, help="keep both last frames here as PNG")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        frames = {}
        for suffix in (".mp4", ".gif"):
            video = Path(folder) / f"run{suffix}"
            command = [
                sys.executable,
                "-m",
                "sim",
                "run",
                str(args.scenario),
                "--video",
                str(video),
            ]
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
            frames[suffix] = last_frame(video)
            if args.frames:
                args.frames.mkdir(parents=True, exist_ok=True)
                iio.imwrite(
                    args.frames / f"last_frame{suffix.replace('.', '_')}.png", frames[suffix]
                )
    height, width, _ = frames[".mp4"].shape
    print(f"{args.scenario.name}: last frame {width}x{height} px")
    print(f"{'colour':14} {'rgb':>15} {'GIF (exact)':>12} {f'MP4 (±{MP4_TOLERANCE})':>10}")
    for name, colour in COLOURS.items():
        in_gif = count(frames[".gif"], colour, 0)
        in_mp4 = count(frames[".mp4"], colour, MP4_TOLERANCE)
        print(f"{name:14} {colour!s:>15} {in_gif:12d} {in_mp4:10d}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
