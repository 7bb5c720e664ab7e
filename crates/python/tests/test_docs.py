"""The Python docs stay true: every ```python block of docs/python.md runs
in order in one namespace, and the example script runs, writing its plot
when matplotlib is installed."""

import importlib.util
import re
import subprocess
import sys


def test_every_block_of_the_python_doc_runs(root, capsys):
    text = (root / "docs/python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 6
    ns = {}
    for b in blocks:
        exec(compile(b, "docs/python.md", "exec"), ns)
    out = capsys.readouterr().out
    assert "['thesis:AA-RR-RR']" in out
    assert "['trajectory', 'law', 'payload']" in out
    assert "pass ignore_limits=True to accept" in out


def test_the_design_example_runs_and_plots(root, tmp_path):
    png = tmp_path / "ws.png"
    p = subprocess.run([sys.executable, str(root / "examples/python/design_for_a_task.py"), str(png)],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "accepted: thesis:AA-RR-RR" in p.stdout
    assert "torque: j2" in p.stdout
    if importlib.util.find_spec("matplotlib"):
        assert png.stat().st_size > 10_000
    else:
        assert "matplotlib is not installed" in p.stdout
