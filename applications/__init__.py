"""Applications of the numeric core: the paper's Sec. VI scenes, star catalogues, demos.

The core (:mod:`viewinv.numeric`) computes invariants, indexes a catalog,
identifies bearings and locates the observer; this package *uses* it:

===========================  ==============================================================
module                       what it holds
===========================  ==============================================================
:mod:`.scenes`               simulated train, runway and interstellar scenes (Sec. VI)
:mod:`.scoring`              an identification scored against a scene's truth
:mod:`.stars`                star tables, parallaxes to 3-D positions, the Sec. VI.C selection
:mod:`.hipparcos`            reading the Hipparcos (HIP2) catalogue into a star table
:mod:`.io_csv`               catalog and observation CSV files for ``viewinv locate``
:mod:`.demos`                the three demos, one :class:`~.demos.Demo` entry each
:mod:`.plotting`             their figures (matplotlib, imported only when a figure is asked for)
===========================  ==============================================================

Why a package of its own, at the top of the repository beside ``symbolic/``,
``numeric/`` and ``proofs/``: the core stays what the paper defines (Eqs.
4-35) and installs with numpy alone, while simulation, scoring, catalogue
reading, demos and figures, which change with the applications, sit one
layer above it and may use everything below (import-linter's contracts in
``pyproject.toml``); nothing in the core imports them.

The modules are imported by name (``from viewinv.applications.scenes import
train_scene``); importing this package imports none of them, so reading a CSV
file never loads the star catalogue.
"""
