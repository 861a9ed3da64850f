"""Every script's --help is complete: it exits 0, describes the script in more than
its first line, and every option and argument has a description."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted((ROOT / "scripts").glob("*.py"))


def _undescribed(help_text: str):
    """Option or argument lines of argparse's help with no description beside or below."""
    lines = help_text.splitlines()
    start = next(i for i, ln in enumerate(lines) if re.match(r"(options|optional arguments):", ln))
    pos = next((i for i, ln in enumerate(lines) if ln.startswith("positional arguments:")), start)
    out = []
    for i in range(min(pos, start) + 1, len(lines)):
        ln = lines[i]
        if not re.match(r"  \S", ln) or ln.endswith(":"):
            continue
        beside = re.search(r"\S\s{2,}\S", ln.strip())
        below = i + 1 < len(lines) and re.match(r"\s{8,}\S", lines[i + 1])
        if not beside and not below:
            out.append(ln.strip())
    return out


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_script_help_is_complete(script):
    p = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True,
                       timeout=120, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert _undescribed(p.stdout) == [], p.stdout
    description = p.stdout.split("\n\n")[1]
    assert len(description.splitlines()) > 1, description
