"""Every module a hostile case may reach, imported once before any case runs: a case traces
its own allocations, not those of the imports it happens to be the first to make."""

import pytest


@pytest.fixture(autouse=True, scope="session")
def _imported():
    import matplotlib.pyplot  # noqa: F401
    import pybullet  # noqa: F401

    import sim.cli
    import sim.core.runner
    import sim.experiments.compare
    import sim.experiments.regress
    import sim.experiments.sweep
    import sim.experiments.worlds.gazebo
    import sim.experiments.writers.planner_arena
    import sim.experiments.writers.report
    import sim.media.figures
    import sim.media.sweep_figures
    import sim.media.video

    sim.cli.build_parser()
