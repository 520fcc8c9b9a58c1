"""``python benchmarks/report_time.py --help``: runs ``comparisons.studies.benchmarks.report_time``.

The measurement lives in the package so that the installed `centroid-fe bench` has it.
"""

from comparisons.studies.benchmarks.report_time import main

if __name__ == "__main__":
    raise SystemExit(main())
