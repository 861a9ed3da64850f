"""docs/api.md: its Python examples, run in order in one namespace from a folder that
sees the repository's cases/ (as from the repository's root), on the typical section."""
import os
import re
from pathlib import Path

import matplotlib
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _blocks():
    return re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "api.md").read_text(), re.S)


def test_api_doc_has_examples_of_each_task():
    code = "\n".join(_blocks())
    for call in ("api.load_case(", "api.changed(", "api.run(", ".results[", ".plot()", "run.model()",
                 "run.ran", "run.reused"):
        assert call in code, call


@pytest.mark.slow
def test_api_doc_examples_run(tmp_path, monkeypatch, capsys):
    matplotlib.use("Agg")
    (tmp_path / "cases").symlink_to(ROOT / "cases")
    monkeypatch.chdir(tmp_path)
    ns = {}
    for i, block in enumerate(_blocks()):
        exec(compile(block, f"docs/api.md block {i + 1}", "exec"), ns)
    out = Path("runs/section_wide_gap")
    assert (out / "report.html").exists() and (out / "my_root_locus.png").exists()
    assert ns["run"].results["lowest_lco_speed"]["speed"] is not None
    printed = capsys.readouterr().out
    assert "hinge.freeplay" in printed                     # the CaseError names the bad key
    assert os.path.samefile(ns["run"].report, out / "report.html")
