"""DWA's costmap grid: marking lidar points counts each new cell once."""

from __future__ import annotations

import numpy as np

from sim.core.dwa import _Grid


def test_marking_counts_only_the_new_cells_on_the_grid():
    grid = _Grid((0.0, 0.0, 1.0, 1.0), 0.1)
    assert grid.mark(np.array([[0.05, 0.05], [0.06, 0.04], [0.95, 0.15], [2.0, 0.5]])) == 2
    assert grid.mark(np.array([[0.01, 0.01], [0.55, 0.55]])) == 1
    assert np.argwhere(grid.marks).tolist() == [[0, 0], [1, 9], [5, 5]]
