"""Hostile inputs, made on demand: files too large to commit, and the scenarios and results
lines that used to exhaust memory or time. `benchmarks/hostile_inputs.py` measures them and
``tests/hostile/`` feeds them to the command line."""

from __future__ import annotations

import json
from pathlib import Path

from sim.core.robot import DEFAULT_URDF

#: One static cylinder model of an SDF world; ``{k}`` is its number.
_SDF_MODEL = (
    '<model name="post_{k}"><static>1</static><pose>{k} 0 0 0 0 0</pose><link name="l">'
    '<collision name="c"><geometry><cylinder><radius>0.1</radius><length>1</length>'
    "</cylinder></geometry></collision></link></model>\n"
)


def malformed_sdf(size: int) -> str:
    """An SDF world of about `size` bytes of static cylinders whose last tag is never closed:
    not well-formed XML, so the importer looks for moving obstacles in its text."""
    models = []
    total = 0
    while total < size:
        models.append(_SDF_MODEL.format(k=len(models)))
        total += len(models[-1])
    return '<sdf version="1.6"><world name="w">\n' + "".join(models) + "<unclosed"


def commented_urdf(comment: int) -> bytes:
    """The bundled robot's URDF with one comment of `comment` bytes inside ``<robot>``."""
    text = DEFAULT_URDF.read_bytes()
    start = text.index(b"<robot")
    inside = text.index(b">", start) + 1
    return text[:inside] + b"<!--" + b"x" * comment + b"-->" + text[inside:]


def scenario(distance: float = 2.0, **tables: dict) -> str:
    """A scenario from the origin to (`distance`, 0) [m] in an open field, with `tables`
    (such as ``sim={"max_time": 1e9}``) as its TOML tables; ``robot`` and ``goal`` add keys
    to those tables."""
    robot = {"start": [0.0, 0.0], **tables.pop("robot", {})}
    goal = {"position": [distance, 0.0], **tables.pop("goal", {})}
    lines = []
    for name, table in {"robot": robot, "goal": goal, **tables}.items():
        lines.append(f"[{name}]")
        lines += [f"{key} = {json.dumps(value)}" for key, value in table.items()]
    return "\n".join(lines) + "\n"


def never_arriving(max_steps: int | None = None) -> str:
    """A run that never ends on its own: ``sim.max_time = 1e9`` and a goal tolerance of 1 nm,
    which the robot comes near but never settles within."""
    sim: dict = {"max_time": 1e9}
    if max_steps is not None:
        sim["max_steps"] = max_steps
    return scenario(goal={"tolerance": 1e-9}, sim=sim)


def huge_generator_line(disks: int = 10**6) -> str:
    """A results line whose world is generated with `disks` disks: ``report`` draws it."""
    generator = {"kind": "random", "seed": 0, "disks": [disks, disks], "radius": [0.1, 0.3],
                 "density": 0.1, "field": None, "overlap": True, "min_distance": None,
                 "clearance": 0.02, "index": 0}  # fmt: skip
    record = {"id": "huge#exact", "world": "huge", "generator": generator, "method": "exact",
              "status": "arrived", "arrival_time": 1.0, "planned_length": 1.0}  # fmt: skip
    return json.dumps(record) + "\n"


def write(folder: Path, name: str, content: str | bytes) -> Path:
    """`content` written to `folder`/`name`; returns the path."""
    path = folder / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path
