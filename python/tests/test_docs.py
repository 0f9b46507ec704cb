"""Every class's docstring example runs (doctest), and the package's own module docs too."""

import doctest

import dgpmp2
import dgpmp2.factorgraph as fg


def test_docstring_examples_run():
    for module in (dgpmp2, fg):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.failed == 0
    found = doctest.DocTestFinder().find(fg)
    examples = sum(len(t.examples) for t in found)
    assert examples >= 25, examples


def test_every_class_has_a_docstring():
    missing = [n for n in fg.__all__ if isinstance(getattr(fg, n), type) and not (getattr(fg, n).__doc__ or "").strip()]
    assert missing == []


def test_the_readme_example_runs():
    import pathlib
    import re

    root = pathlib.Path(__file__).resolve().parents[2]
    readme = (root / "README.md").read_text()
    section = readme[readme.index("### Python") :]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    cwd = pathlib.Path.cwd()
    import os

    os.chdir(root)
    try:
        exec(compile(block, "README.md", "exec"), scope)
    finally:
        os.chdir(cwd)
    fg = scope["fg"]
    assert scope["graph"].error(scope["result"]) < 70.0
    v = fg.Values()
    v.insert(fg.X(0), fg.Pose2())
    v.insert(fg.X(1), fg.Pose2(1.0, 0.0, 0.0))
    assert scope["factor"].error(v) == 0.0
