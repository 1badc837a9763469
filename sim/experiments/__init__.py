"""Experiments built on runs: regression against baselines, comparisons, sweeps, world generation.

May import the core and the media; never the command line (docs/architecture.md).
"""
