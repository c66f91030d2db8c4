"""Shared helpers: the repository's examples and the `fixel` CLI to compare with.

The CLI is ``$FIXEL_BIN`` when set, else the workspace's ``release/fixel`` or
``debug/fixel`` (the newer one) under ``$CARGO_TARGET_DIR`` or ``target/``. The tests fail, not skip, when
neither exists: they are the package's check against the CLI.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Dict, List

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def fixel_bin() -> str:
    if os.environ.get("FIXEL_BIN"):
        return os.environ["FIXEL_BIN"]
    target = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target")
    found = [p for p in (target / "release/fixel", target / "debug/fixel") if p.exists()]
    if not found:
        raise RuntimeError("no fixel CLI: build it (cargo build) or set FIXEL_BIN")
    return str(max(found, key=lambda p: p.stat().st_mtime))


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the CLI; with ``check``, a non-zero exit fails the test with its stderr."""
    r = subprocess.run([fixel_bin(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"fixel {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
    return r


def cli_json(*args: str) -> Dict[str, Any]:
    return json.loads(cli(*args, "--json").stdout)


def cli_lines(*args: str) -> List[Dict[str, Any]]:
    return [json.loads(l) for l in cli(*args).stdout.splitlines() if l.strip()]


def cli_error(*args: str) -> str:
    """The CLI's error message for bad input (exit 2), without the ``fixel: `` prefix."""
    r = cli(*args, check=False)
    assert r.returncode == 2, (r.returncode, r.stderr)
    msg = r.stderr.strip().splitlines()[-1]
    assert msg.startswith("fixel: "), msg
    return msg[len("fixel: "):]


@pytest.fixture
def examples() -> Path:
    return EXAMPLES
