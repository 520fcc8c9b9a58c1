"""``python benchmarks/fe.py --help``: runs ``comparisons.studies.benchmarks.fe``.

The measurement lives in the package so that the installed `centroid-fe bench` has it.
"""

from comparisons.studies.benchmarks.fe import main

if __name__ == "__main__":
    raise SystemExit(main())
