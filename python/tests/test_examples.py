"""The examples run and print what they promise."""

import pathlib
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"


def run(name, *args):
    return subprocess.run([sys.executable, str(EXAMPLES / name), *args], check=True, capture_output=True, text=True).stdout


def test_home_once():
    out = run("home_once.py")
    assert "success True" in out, out


def test_gym_agents():
    out = run("gym_agents.py", "2")
    assert "random: success" in out and "tlo2m: success 2/2" in out, out


def test_the_readme_s_python_example():
    readme = (EXAMPLES.parent.parent / "README.md").read_text()
    section = readme[readme.index("## From Python"):]
    code = section[section.index("```python") + len("```python"):]
    code = code[: code.index("```")]
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert "success True" in out, out
