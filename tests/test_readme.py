"""The README's Python example runs as written (so the README does not lie)."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert blocks, "the README has no Python example"
    monkeypatch.chdir(tmp_path)  # it writes pi.csv
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "pi.csv").exists()
