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

The modules are imported by name (``from viewinv.applications.scenes import
train_scene``); importing this package imports none of them, so reading a CSV
file never loads the star catalogue.
"""
