"""viewinv: machine-checked view invariants for an observer on a line.

Companion to McKee, Derksen and Christian, "View Invariants for
Three-Dimensional Points with Constrained Observer Motion", J. Guidance,
Control, and Dynamics (2022), doi:10.2514/1.G006793.  Equation numbers in
docstrings refer to that paper.

Subpackages
-----------
symbolic
    Derivations, Lie brackets and certified generic ranks (sympy, python-flint):
    how many view invariants a measurement model has, and which they are.
numeric
    The clocking-angle invariant, the circular index, the DLT and
    identify-and-locate (numpy only).
proofs
    One module per claim of the paper, each returning a certificate; the Coq proofs.
applications
    The paper's Sec. VI scenes, scoring, star catalogues, CSV readers, the
    demos and their figures, built on numeric.
commands
    One module per ``viewinv`` subcommand, run by :mod:`viewinv.cli`.

:mod:`viewinv.errors` is the bottom layer every other imports; CONTRIBUTING.md
draws the layers (enforced by import-linter).

Units: radians, metres (or any consistent length), pixels; vectors are in
the world frame unless a name says camera frame.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
