"""Robot sets on disk: MJCF and parameter JSON per robot plus an index, written atomically."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from metaloco import MetalocoError
from metaloco.robots.mjcf import robot_xml
from metaloco.robots.spec import RobotSpec


def write_robot_set(robots: list[RobotSpec], out: Path) -> dict:
    """Write ``out/<name>.xml``, ``out/<name>.json`` and ``out/index.json``. Files go to a temporary folder
    beside ``out`` first and are moved in at the end, so a failure leaves nothing half-written."""
    out = Path(out)
    index = {"robots": [{"name": r.name, "template": r.template, "seed": r.seed, "index": r.index,
                         "xml": f"{r.name}.xml", "json": f"{r.name}.json"} for r in robots]}
    tmp = Path(tempfile.mkdtemp(prefix=".robots-", dir=out.parent))
    try:
        for r in robots:
            (tmp / f"{r.name}.xml").write_text(robot_xml(r))
            (tmp / f"{r.name}.json").write_text(json.dumps(r.to_dict(), indent=2) + "\n")
        (tmp / "index.json").write_text(json.dumps(index, indent=2) + "\n")
        out.mkdir(exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, out / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return index


def read_robot_set(folder: Path) -> list[RobotSpec]:
    """The robots of a folder written by ``write_robot_set`` (its index.json, else every robot .json)."""
    from metaloco.robots.spec import load_robot

    folder = Path(folder)
    if not folder.is_dir():
        raise MetalocoError(f"robots folder not found: {folder}")
    index = folder / "index.json"
    if index.exists():
        try:
            names = [e["json"] for e in json.loads(index.read_text())["robots"]]
        except (json.JSONDecodeError, KeyError, TypeError) as err:
            raise MetalocoError(f"{index} is not a robot index: {err}") from err
        files = [folder / n for n in names]
    else:
        files = sorted(p for p in folder.glob("*.json"))
    if not files:
        raise MetalocoError(f"no robots in {folder}")
    return [load_robot(f) for f in files]
