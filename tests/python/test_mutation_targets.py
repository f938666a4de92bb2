"""Every planted bug of ``make mutation`` (host_tools/bench/mutation.py)
still names a file and a line that exist: a refactor that moves the code
must move the mutation, or the mutation run silently tests nothing."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_every_mutation_applies() -> None:
    tree = ast.parse((ROOT / "host_tools" / "bench" / "mutation.py").read_text())
    found = 0
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Mutation":
            name, path, text = (ast.literal_eval(a) for a in node.args[:3])
            target = ROOT / path
            assert target.is_file(), f"{name}: {path} does not exist"
            assert target.read_text().count(text) == 1, f"{name}: its line is not once in {path}"
            found += 1
    assert found >= 20
