"""Odd, truncated and corrupted robot files: the importer imports them or refuses with one line, never a
traceback (the CLI prints that line as ``error:`` and exits 2)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from metaloco import MetalocoError
from metaloco.robots.importer import import_robot

CORPUS = Path("tests/assets/corpus")
GO = (CORPUS / "tq_go_style.xml").read_text()
URDF = (CORPUS / "tq_unitree_style.urdf").read_text()


def _refusal(path: Path, **options) -> str:
    with pytest.raises(MetalocoError) as err:
        import_robot(path, **options)
    message = str(err.value)
    assert "\n" not in message and message.startswith("cannot import")
    return message


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _sub(text: str, old: str, new: str, count: int = 1) -> str:
    assert old in text, old
    return text.replace(old, new, count)


ODD = {
    "empty.xml": ("", "empty file"),
    "empty.urdf": ("", "empty file"),
    "binary.xml": (np.random.default_rng(0).bytes(4000), "cannot parse"),
    "page.urdf": ("<!DOCTYPE html><html><body><h1>404 Not Found</h1></body></html>", "model type: 'html'"),
    "model.sdf.xml": ('<sdf version="1.6"><model name="m"/></sdf>', "model type: 'sdf'"),
    "no_bodies.xml": ("<mujoco><worldbody/></mujoco>", "no bodies"),
    "one_link.urdf": ('<robot name="r"><link name="a"/></robot>', "12 leg hinge joints .* found 0"),
    "truncated.xml": (GO[: len(GO) // 2], "cannot parse"),
    "truncated.urdf": (URDF[: len(URDF) // 3], "cannot parse"),
    # 11 joints: a calf joint gone; 13: a tail on the trunk.
    "eleven.xml": ("\n".join(line for line in GO.splitlines() if '"RL_calf_joint"' not in line),
                   "12 leg hinge joints .* found 11"),
    "thirteen.xml": (_sub(GO, '<site name="imu"', '<body name="tail" pos="-0.2 0 0"><joint name="wag" axis="0 0 1"/>'
                          '<geom size="0.02"/></body>\n      <site name="imu"'), "12 leg hinge joints .* found 13"),
    "no_feet.xml": (re.sub(r'<geom name="(FR|FL|RR|RL)" class="foot"/>', "", GO).replace('type="sphere" size="0.022"',
                                                                                        'size="0.022"'),
                    "feet not found"),
    "nan_mass.urdf": (_sub(URDF, '<mass value="1.013"/>', '<mass value="nan"/>'), "mass and inertia"),
    # MuJoCo 3 finds some of these unstable at compile time; MuJoCo 4 compiles them and the importer refuses.
    "nan_position.xml": (_sub(GO, 'pos="0.1934 -0.0465 0"', 'pos="nan -0.0465 0"'),
                         "'FR_hip' has a non-finite pos|unstable"),
    "inf_foot.xml": (_sub(GO, 'pos="0 0 -0.213" priority', 'pos="0 0 inf" priority'), "non-finite pos"),
    "huge_mass.xml": (_sub(GO, 'mass="6.921"', 'mass="1e30"'), "implausible total mass|unstable"),
    "huge_legs.urdf": (URDF.replace('xyz="0 0 -0.2"', 'xyz="0 0 -2000"'), "implausible thigh length 2000 m"),
    "huge_foot.xml": (_sub(GO, 'size="0.022" pos', 'size="1e6" pos'), "implausible foot radius"),
    "zero_thigh.xml": (GO.replace('<body name="FR_calf" pos="0 0 -0.213">', '<body name="FR_calf" pos="0 0 0">')
                       .replace('<body name="FL_calf" pos="0 0 -0.213">', '<body name="FL_calf" pos="0 0 0">')
                       .replace('<body name="RR_calf" pos="0 0 -0.213">', '<body name="RR_calf" pos="0 0 0">')
                       .replace('<body name="RL_calf" pos="0 0 -0.213">', '<body name="RL_calf" pos="0 0 0">'),
                       "implausible thigh length"),
    "zero_foot.xml": (_sub(GO, 'size="0.022" pos', 'size="0" pos'), "size 0 must be positive"),
}


@pytest.mark.parametrize("name", list(ODD))
def test_odd_files_are_refused_in_one_line(tmp_path, name):
    text, reason = ODD[name]
    assert re.search(reason, _refusal(_write(tmp_path, name, text)))


def test_wrong_suffix_missing_file_and_folder(tmp_path):
    with pytest.raises(MetalocoError, match="expected an MJCF"):
        import_robot(_write(tmp_path, "robot.sdf", GO))
    with pytest.raises(MetalocoError, match="not found"):
        import_robot(tmp_path / "absent.xml")
    (tmp_path / "folder.xml").mkdir()
    with pytest.raises(MetalocoError, match="not found"):
        import_robot(tmp_path / "folder.xml")


@pytest.mark.parametrize("source", ["tq_go_style.xml", "tq_unitree_style.urdf", "tq_heavy.xml"])
def test_every_truncation_and_corruption_imports_or_fails_in_one_line(tmp_path, source):
    """Cut at 40 points, and 40 copies with 8 random bytes overwritten: whatever MuJoCo makes of them."""
    data = (CORPUS / source).read_bytes()
    rng = np.random.default_rng(1)
    variants = [data[:n] for n in np.linspace(0, len(data) - 1, 40).astype(int)]
    for _ in range(40):
        buf = bytearray(data)
        for i in rng.integers(0, len(buf), 8):
            buf[i] = int(rng.integers(0, 256))
        variants.append(bytes(buf))
    refused = 0
    for k, variant in enumerate(variants):
        path = _write(tmp_path, f"v{k}{Path(source).suffix}", variant)
        try:
            import_robot(path)
        except MetalocoError as err:
            assert "\n" not in str(err)
            refused += 1
    assert refused >= 40  # the truncations at least (the whole file is never among them)


def test_cli_prints_one_error_line_and_exits_2(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "egl"}
    for name in ("binary.xml", "nan_position.xml"):
        path = _write(tmp_path, name, ODD[name][0])
        run = subprocess.run([sys.executable, "-m", "metaloco.cli", "robots", "import", str(path), "--out",
                              str(tmp_path)], capture_output=True, text=True, env=env, timeout=120)
        assert run.returncode == 2 and "Traceback" not in run.stdout  # MuJoCo may print a warning there
        lines = [line for line in run.stderr.splitlines() if line.startswith("error:")]
        assert len(lines) == 1 and "Traceback" not in run.stderr and "cannot import" in lines[0]
