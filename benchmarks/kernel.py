"""``python benchmarks/kernel.py --help``: runs ``comparisons.studies.benchmarks.kernel``.

The measurement lives in the package so that the installed `centroid-fe bench` has it.
"""

from comparisons.studies.benchmarks.kernel import main

if __name__ == "__main__":
    raise SystemExit(main())
