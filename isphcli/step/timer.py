"""The wall time of each phase of the step (the benchmarks' and the run file's phase shares)."""

from __future__ import annotations

import time
from collections import defaultdict


class PhaseTimer:
    """``clock``: the wall clock by default; a benchmark may set ``time.process_time`` (one thread)."""

    def __init__(self, clock=time.perf_counter):
        self.clock = clock
        self.totals = defaultdict(float)
        self._t = None
        self._name = None

    def start(self, name):
        now = self.clock()
        if self._name is not None:
            self.totals[self._name] += now - self._t
        self._name = name
        self._t = now

    def stop(self):
        self.start(None)
        self._name = None
