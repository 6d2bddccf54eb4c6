"""Evaluation result files: their format tag, atomic writing and checked reading."""

from __future__ import annotations

import json
import os
from pathlib import Path

from metaloco import MetalocoError

EVAL_FORMAT = "metaloco-eval-1"


def write_text_atomic(path: Path, text: str) -> None:
    """Write to a temporary file beside ``path``, then rename: the file is whole or absent."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def read_eval(path: Path) -> dict:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise MetalocoError(f"cannot read evaluation results {path}: {err}") from err
    if not isinstance(data, dict) or data.get("format") != EVAL_FORMAT:
        raise MetalocoError(f"{path} is not a metaloco evaluation ({EVAL_FORMAT} expected)")
    return data
