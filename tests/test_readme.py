"""The README's Python example runs as written, from the repository root."""

import re

from tests import ROOT


def test_the_python_example_plans_and_drives_the_shortest_path_scenario(monkeypatch, capsys):
    (example,) = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    monkeypatch.chdir(ROOT)
    exec(compile(example, "README.md", "exec"), {})
    planned, ran = capsys.readouterr().out.splitlines()
    assert float(planned.split()[0]) > 0
    assert ran.split()[0] == "arrived"
