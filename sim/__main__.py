"""``python -m sim`` runs the ``testbed`` command line."""

from sim.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
