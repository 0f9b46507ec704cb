"""Every public class and function's docstring example runs (doctest), the modules' too, and the
README's Python example."""

import doctest
import os
import pathlib
import re

import dgpmp2
import dgpmp2.colav
import dgpmp2.colregs
import dgpmp2.factorgraph
import dgpmp2.planning
import dgpmp2.sim

MODULES = [dgpmp2, dgpmp2.factorgraph, dgpmp2.planning, dgpmp2.colregs, dgpmp2.sim, dgpmp2.colav]


def test_docstring_examples_run():
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    examples = 0
    for module in MODULES:
        objects = [(module.__name__, module)] + [(f"{module.__name__}.{n}", getattr(module, n)) for n in getattr(module, "__all__", [])]
        for name, obj in objects:
            for test in finder.find(obj, name, module=False, globs={}):
                runner.run(test)
                examples += len(test.examples)
    assert runner.failures == 0
    assert examples >= 180, examples


def test_every_class_and_function_has_an_example():
    missing = []
    for module in MODULES[1:]:
        for n in module.__all__:
            obj = getattr(module, n)
            if n in ("IndeterminantLinearSystemError", "X", "L", "V", "readG2o", "writeG2o", "check"):
                continue
            if (isinstance(obj, type) or callable(obj)) and ">>>" not in (obj.__doc__ or ""):
                missing.append(f"{module.__name__}.{n}")
    assert missing == []


def test_the_readme_example_runs():
    root = pathlib.Path(__file__).resolve().parents[2]
    readme = (root / "README.md").read_text()
    section = readme[readme.index("### Python") :]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    cwd = pathlib.Path.cwd()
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
