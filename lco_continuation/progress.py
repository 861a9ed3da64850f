"""What a run prints while it works: log lines and progress, both on stderr, never mixed.

On a terminal, progress is a tqdm bar (it disappears when done) and log lines are written
through ``tqdm.write``, which clears the bars, prints the line and redraws them, so a line
never lands inside a bar. Elsewhere (stderr piped to a file or a CI log) there are no bars:
progress is a whole line at most every ``interval`` seconds (``[map] 12/120, 31 s``), so
the file holds complete lines only. ``quiet`` silences both.
"""
from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager
from typing import Iterable, Optional


def _is_terminal(stream) -> bool:
    """A terminal with a width (a pseudo-terminal of width 0 cannot show bars)."""
    import os
    try:
        return bool(stream.isatty()) and os.get_terminal_size(stream.fileno()).columns > 0
    except (AttributeError, OSError, ValueError):
        return False


class Console:
    """Log lines and progress of one run on ``stream`` (stderr by default)."""

    def __init__(self, quiet: bool = False, stream=None, interval: float = 15.0,
                 tty: Optional[bool] = None):
        self.stream = sys.stderr if stream is None else stream
        self.quiet = quiet
        self.interval = interval
        self.tty = _is_terminal(self.stream) if tty is None else tty
        self._lock = threading.Lock()
        self._last_line = time.monotonic()
        self._counting = 0          # bars writing their own progress lines (not on a terminal)

    def log(self, msg: str) -> None:
        """One log line (through the bars on a terminal)."""
        if self.quiet:
            return
        with self._lock:
            self._last_line = time.monotonic()
            if self.tty:
                from tqdm import tqdm
                tqdm.write(msg, file=self.stream)
            else:
                self.stream.write(msg + "\n")
                self.stream.flush()

    def bar(self, iterable: Iterable, total: Optional[int] = None, desc: str = ""):
        """``iterable`` with progress: a bar on a terminal, a line every ``interval``
        seconds (and at the end) elsewhere."""
        if self.quiet:
            return iterable
        if self.tty:
            from tqdm import tqdm
            return tqdm(iterable, total=total, desc=desc, leave=False, file=self.stream,
                        dynamic_ncols=True)
        return self._lines(iterable, total, desc)

    def _lines(self, iterable, total, desc):
        t0 = time.monotonic()
        last = t0
        n = 0
        of = f"/{total}" if total else ""
        self._counting += 1
        try:
            for item in iterable:
                yield item
                n += 1
                now = time.monotonic()
                if now - last >= self.interval:
                    self.log(f"[{desc}] {n}{of}, {now - t0:.0f} s")
                    last = now
        finally:
            self._counting -= 1

    @contextmanager
    def activity(self, desc: str):
        """Progress of work that has no count (a solver's iterations, a tracer's
        branches): on a terminal a bar whose elapsed time ticks every second, elsewhere a
        line ``[desc] working, 45 s`` when nothing else was printed for ``interval``
        seconds and no counted progress (:meth:`bar`) is running. Yields a function that sets the bar's note (e.g. the solver's phase)."""
        if self.quiet:
            yield lambda note: None
            return
        state = {"note": "", "stop": threading.Event()}
        bar = None
        if self.tty:
            from tqdm import tqdm
            bar = tqdm(total=None, desc=desc, leave=False, file=self.stream,
                       bar_format="{desc}: {elapsed}{postfix}", dynamic_ncols=True)
        t0 = time.monotonic()

        def tick():
            while not state["stop"].wait(1.0):
                if bar is not None:
                    bar.set_postfix_str(state["note"], refresh=True)
                elif not self._counting and time.monotonic() - self._last_line >= self.interval:
                    note = f" ({state['note']})" if state["note"] else ""
                    self.log(f"[{desc}] working{note}, {time.monotonic() - t0:.0f} s")

        def set_note(note: str):
            state["note"] = note
        thread = threading.Thread(target=tick, daemon=True)
        thread.start()
        try:
            yield set_note
        finally:
            state["stop"].set()
            thread.join()
            if bar is not None:
                bar.close()
