"""The README's Python examples run as written, from the repository root."""

import re

import pytest

from tests import ROOT

EXAMPLES = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_the_python_example_plans_and_drives_the_shortest_path_scenario(monkeypatch, capsys):
    example = EXAMPLES[0]
    monkeypatch.chdir(ROOT)
    exec(compile(example, "README.md", "exec"), {})
    planned, ran = capsys.readouterr().out.splitlines()
    assert float(planned.split()[0]) > 0
    assert ran.split()[0] == "arrived"


def test_the_gymnasium_example_makes_resets_and_steps_the_environment(monkeypatch):
    pytest.importorskip("gymnasium")
    (example,) = [text for text in EXAMPLES if "gymnasium.make" in text]
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    exec(compile(example, "README.md", "exec"), namespace)
    env = namespace["env"]
    try:
        assert namespace["observation"]["scan"].shape == (720,)
        assert namespace["info"]["time"] == pytest.approx(0.1)
        assert not (namespace["terminated"] or namespace["truncated"])
    finally:
        env.close()
