"""The house's layers (issue 25): no import cycle between modules, counting
imports inside functions; jetfdi never imports jetfdi_codegen (codegen
reaches the command line through its entry point); only the GP imports
numba and sympy, so the command line starts fast; shared code names no
method outside the three registries."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = {
    "jetfdi": ROOT / "host_tools" / "src" / "jetfdi",
    "jetfdi_codegen": ROOT / "codegen" / "src" / "jetfdi_codegen",
}
FIXTURES = ROOT / "tests" / "data"


def _modules() -> dict[str, Path]:
    out = {}
    for pkg, base in PACKAGES.items():
        for f in base.rglob("*.py"):
            parts = [pkg, *f.relative_to(base).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """Every module of ours that ``name`` imports, anywhere in the file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
    return {m for m in found if m in known and m != name}


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    return {m: _imports(m, p, set(mods)) for m, p in mods.items()}


def test_no_import_cycle() -> None:
    graph = _graph()
    state: dict[str, int] = {}  # 1 on the path, 2 done
    cycles: list[list[str]] = []

    for start in sorted(graph):
        if state.get(start):
            continue
        stack: list[tuple[str, list[str]]] = [(start, sorted(graph[start]))]
        path = [start]
        state[start] = 1
        while stack:  # iterative depth-first search
            node, todo = stack[-1]
            if not todo:
                stack.pop()
                path.pop()
                state[node] = 2
                continue
            nxt = todo.pop()
            if state.get(nxt) == 1:
                cycles.append([*path[path.index(nxt) :], nxt])
            elif not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append((nxt, sorted(graph[nxt])))
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_jetfdi_does_not_import_codegen() -> None:
    graph = _graph()
    bad = {m: sorted(d) for m, d in graph.items() if m.startswith("jetfdi.") or m == "jetfdi"}
    bad = {m: [d for d in ds if d.startswith("jetfdi_codegen")] for m, ds in bad.items()}
    assert not {m: d for m, d in bad.items() if d}


# The only shared modules that may name a method: the registries.
REGISTRIES = {"jetfdi.bundle", "jetfdi.detector", "jetfdi.training"}


def test_bundle_and_detector_layers_name_methods_only_in_their_registries() -> None:
    """The bundle container, the detector and the shared training modules
    reach methods only through the registries."""
    graph = _graph()
    shared = [
        m
        for m in graph
        if m.startswith(("jetfdi.bundle", "jetfdi.detector"))
        or m
        in ("jetfdi.phase_rows", "jetfdi.train_config", "jetfdi.bundle_fields", "jetfdi.status")
    ]
    for m in shared:
        if m in REGISTRIES:
            continue
        named = sorted(d for d in graph[m] if d.startswith("jetfdi.methods."))
        assert not named, f"{m} imports {named}: shared code reaches methods through a registry"


HEAVY = ("numba", "sympy")
PROBE = """
import sys
from jetfdi.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
print("HEAVY", sorted(m for m in {heavy} if m in sys.modules))
"""


@pytest.mark.parametrize(
    "argv",
    [
        ["--help"],
        ["codegen", "--bundle", str(FIXTURES / "bundle_rv_small.json"), "--out-dir", "{tmp}"],
        ["evaluate", "--help"],
    ],
    ids=["help", "codegen rv", "evaluate help"],
)
def test_the_command_line_does_not_import_the_gp(argv: list[str], tmp_path: Path) -> None:
    """``jetfdi --help`` and ``jetfdi codegen`` of a residual_vector bundle
    never import numba or sympy (only the thesis's GP needs them)."""
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    r = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=HEAVY), *args],
        capture_output=True,
        text=True,
        check=False,
    )
    last = r.stdout.strip().splitlines()[-1]
    assert last == "HEAVY []", (last, r.stderr[-2000:])


def test_evaluating_a_residual_vector_bundle_does_not_import_the_gp(tmp_path: Path) -> None:
    rows = tmp_path / "rows.csv"
    engine_sim = ROOT / "build" / "bin" / "engine_sim"
    if not engine_sim.exists():
        pytest.skip("engine_sim not built")
    with rows.open("w") as f:
        subprocess.run(
            [str(engine_sim), "generate", "--phase", "takeoff", "--n", "30", "--seed", "3"],
            stdout=f,
            check=True,
        )
    args = ["evaluate", "--bundle", str(FIXTURES / "bundle_rv_small.json"), "--data", str(rows)]
    r = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=HEAVY), *args],
        capture_output=True,
        text=True,
        check=False,
    )
    assert "Traceback" not in r.stderr, r.stderr[-2000:]
    assert r.stdout.strip().splitlines()[-1] == "HEAVY []", r.stderr[-2000:]
