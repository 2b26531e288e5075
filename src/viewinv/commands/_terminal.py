"""Progress on a terminal, shared by the long-running commands."""

import sys
import time

__all__ = ["PROGRESS_DELAY", "DelayedProgress"]

#: Seconds a command runs before its progress line appears (quick runs print nothing).
PROGRESS_DELAY = 1.0


class DelayedProgress:
    """A one-line progress message on stderr, shown only on a terminal and after ``delay`` s.

    Call it with a short text at each step; :meth:`close` clears the line.
    Quick runs print nothing, and nothing is printed when stderr is not a
    terminal (pipes, files, CI logs).
    """

    def __init__(
        self, command: str, stream=None, *, delay: float | None = None, enabled: bool | None = None
    ):
        self.command = command
        self.stream = sys.stderr if stream is None else stream
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.start = time.perf_counter()
        self.delay = PROGRESS_DELAY if delay is None else delay
        self.shown = False

    def __call__(self, text: str) -> None:
        if not self.enabled or time.perf_counter() - self.start < self.delay:
            return
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\r\033[Kviewinv {self.command}: {text} ... ({elapsed:.0f} s)")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
