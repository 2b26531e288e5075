"""Sphinx configuration of the viewinv documentation site.

Build it with ``python -m pip install -e ".[docs]"`` and then
``sphinx-build -W -b html docs docs/_build/html`` (warnings are errors).
The teaching notebooks are executed during the build at full size (about
1.5 minutes on two cores; ``VIEWINV_FAST=1`` in the environment makes them
small, and each page says which); ``_ext/viewinv_docs.py`` copies them into
``_generated/`` and writes the generated pages (the Coq theorems as
``viewinv verify --formal`` checks them, the derivations' PDF).
"""

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

# The notebooks' kernels inherit the environment: figures go to inline PNGs.
os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"

project = "viewinv"
author = "the viewinv contributors"
copyright = "the viewinv contributors, MIT licence"

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx-mathjax-offline",  # MathJax 3 served from _static/mathjax: no page needs a network
    "viewinv_docs",
]

# Markdown (MyST) with $...$ and $$...$$ maths; the notebooks are the jupytext
# percent-format sources, read by jupytext.
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_merge_streams = True

# conf.py and the extension are Python files but not notebooks; the committed
# derivations are included by the generated _generated/derivations.md.
exclude_patterns = ["_build", "_ext", "conf.py", "derivations.md", "figures/README*"]

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False}
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
# "Attributes" sections as fields: autodoc documents the dataclass fields themselves once.
napoleon_use_ivar = True

html_theme = "furo"
html_title = "viewinv"
html_static_path: list[str] = []
html_show_sourcelink = False
# A result's summary is fetched from its page, which browsers refuse on file://: titles only.
html_show_search_summary = False
