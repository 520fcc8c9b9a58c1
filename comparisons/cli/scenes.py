"""``centroid-fe scenes``: list the shipped scenes, one line each."""

from __future__ import annotations

import argparse

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "scenes",
        help="list the shipped scenes",
        description=(
            "List the scenes shipped with the package: name and the first line of its "
            "description. Any of them can be given by name to `centroid-fe run`."
        ),
    )
    p.add_argument("--paths", action="store_true", help="also print each scene's file path")
    return p


def run(args: argparse.Namespace) -> int:
    from ..scenes._catalogue import scene_path, shipped_scenes

    rows = shipped_scenes()
    width = max((len(n) for n, _ in rows), default=0)
    for name, line in rows:
        text = f"{name:<{width}}  {line}".rstrip()
        if args.paths:
            text += f"  [{scene_path(name)}]"
        print(text)
    return 0
