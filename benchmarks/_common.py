"""Helpers shared by the benchmark scripts.

The scripts run as ``python benchmarks/NAME.py``, which puts this folder on
``sys.path``, so they import it as ``from _common import ...``.
"""

import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def machine() -> str:
    return (
        f"{platform.platform()}, {platform.processor() or platform.machine()}, "
        f"os.cpu_count() = {os.cpu_count()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}"
    )


def viewinv_json(*args: str, cwd: Path | None = None) -> tuple[dict, float]:
    """Run ``viewinv ARGS --json`` in a fresh process: its JSON and the wall time in seconds."""
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "viewinv", *args, "--json"],
        check=True,
        capture_output=True,
        text=True,
        cwd=cwd,
    ).stdout
    return json.loads(out), time.perf_counter() - start
