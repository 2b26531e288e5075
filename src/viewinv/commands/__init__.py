"""Subcommands of ``viewinv``; one module each (see :mod:`viewinv.cli`)."""
