"""Helpers shared by the benchmark scripts.

The scripts run as ``python benchmarks/NAME.py``, which puts this folder on
``sys.path``, so they import it as ``from _common import ...``.
"""

import os
import platform

import numpy as np


def machine() -> str:
    return (
        f"{platform.platform()}, {platform.processor() or platform.machine()}, "
        f"os.cpu_count() = {os.cpu_count()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}"
    )
