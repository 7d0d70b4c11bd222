"""Progress bar for long runs: simulated time, steps/s and ETA (tqdm).

tqdm replaces a hand-written terminal progress bar. The bar appears only when
stderr is a terminal, only after 2 s, and never with ``--quiet``.
"""

from __future__ import annotations

import sys

from tqdm import tqdm


class Progress:
    """Context manager around a tqdm bar counting master steps."""

    def __init__(self, n_steps: int, dt_s: float, enabled: bool = True):
        self.enabled = enabled and sys.stderr.isatty()
        self.dt_s = dt_s
        self._bar = None
        self._n = 0
        self.n_steps = n_steps

    def __enter__(self):
        if self.enabled:
            self._bar = tqdm(total=self.n_steps, unit="step", delay=2.0, dynamic_ncols=True,
                             bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} steps "
                                        "[{elapsed}<{remaining}, {rate_fmt}{postfix}]")
        return self

    def update(self) -> None:
        """Count one step; show the simulated time every 100 steps."""
        if self._bar is None:
            return
        self._n += 1
        if self._n % 100 == 0 or self._n == self.n_steps:
            self._bar.update(100 if self._n % 100 == 0 else self._n % 100)
            self._bar.set_postfix_str(f"t={self._n * self.dt_s:.4f} s", refresh=False)

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.close()
        return False
