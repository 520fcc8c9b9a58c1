"""``python benchmarks/lattice_size.py --help``: runs the package's lattice-size benchmark.

The measurement lives in the package so that the installed `centroid-fe bench` has it.
"""

from comparisons.studies.benchmarks.lattice_size import main

if __name__ == "__main__":
    raise SystemExit(main())
