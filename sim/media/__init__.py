"""What a person looks at: offscreen videos of runs and every matplotlib figure.

May import the core; never the experiments or the command line (docs/architecture.md).
"""
