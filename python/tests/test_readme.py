"""The README's Python blocks run as written (from the repository root),
and the Table 5 example script runs."""

import re
import runpy
import sys

from conftest import ROOT


def test_the_readme_python_blocks_run(monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has no python block"
    monkeypatch.chdir(ROOT)
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})


def test_the_table5_example_runs(capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["table5.py", "6"])
    runpy.run_path(str(ROOT / "examples" / "python" / "table5.py"), run_name="__main__")
    out = capsys.readouterr().out
    # Calibrated to the paper's tri seat value, 0.65 m/s^2.
    assert re.search(r"^tri\s+0\.650\s+0\.65", out, flags=re.M), out
    assert "hpi against tri" in out
