"""``centroid-fe --version`` prints the installed version and exits 0."""

from __future__ import annotations

import subprocess
import sys

from comparisons.cli import main
from comparisons.provenance import version


def test_version_flag(capsys):
    assert main(["--version"]) == 0
    out = capsys.readouterr().out
    assert out == f"centroid-fe {version()}\n"
    assert version() and " " not in version()


def test_version_flag_needs_no_verb_from_the_shell():
    code = "import sys; from comparisons.cli import main; sys.exit(main(['--version']))"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("centroid-fe ") and res.stderr == ""
