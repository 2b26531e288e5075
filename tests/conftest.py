"""Test-suite settings.

Hypothesis explores new random examples on every local run; under CI (the ``CI``
environment variable is set) it is derandomized, so a CI run is repeatable and
a failure there can be reproduced exactly with ``CI=true python -m pytest``.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
