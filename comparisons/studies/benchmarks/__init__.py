"""Measurement modules of `centroid-fe bench` (also runnable as scripts under benchmarks/)."""
