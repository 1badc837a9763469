"""The simulation core: scenario files, the robot, the PyBullet world, the controller and runs.

Imports nothing from the experiments, the media or the command line (docs/architecture.md).
"""
