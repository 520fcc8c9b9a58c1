"""``python benchmarks/claim_cost.py --help``: runs ``comparisons.studies.benchmarks.claim_cost``.

The measurement lives in the package so that the installed `centroid-fe bench` has it.
"""

from comparisons.studies.benchmarks.claim_cost import main

if __name__ == "__main__":
    raise SystemExit(main())
