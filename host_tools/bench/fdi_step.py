"""Instructions per fdi_step under callgrind, the arithmetic lower bound
beside them, and the emlearn baselines side by side (issue 9; ``make
bench-fdi``, part of ``make bench``). Writes build/bench/fdi_step.md (and
.json) and prints the markdown.

What it runs (the Makefile builds every binary and object first):

- ``fdi_bench SEQ.csv`` under ``valgrind --tool=callgrind --collect-atstart=no
  --toggle-collect=fdi_step``: one callgrind dump per step, so each holds
  exactly one fdi_step with everything it calls (formulas, powf, memset),
  statically linked (-static -O2). Steps are classed by what they did
  (healthy, detection, collecting, walk, after; see fdi_bench.c) and each
  dump split into detection formulas, fault indices, powf and the runtime.
- ``mlp_bench`` / ``rf_bench`` (emlearn, build/bench/baselines) the same way
  with ``--toggle-collect=bench_infer``: normalisation, the model's class
  probabilities and the window's running sums, per snapshot.
- The lower bound: the floating-point operations of the bundle's formulas as
  the generated C computes them (one per operator of the prefix tree, two per
  normalised input; constant subtrees folded, as the compiler folds them),
  powf counted as one operation.
- ``size`` / ``arm-none-eabi-size`` on the objects and the Cortex-M4 images.

    python fdi_step.py --bundle B --bench-dir build/bench --sequences S.csv ... [--out MD]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
import statistics
import subprocess
import sys
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from jetfdi import bundle as bundle_mod
from jetfdi.gp.primitives import POW
from jetfdi.gp.tree import CONST, OP, PARAM, VAR, arity
from jetfdi.model import ExplicitModel
from jetfdi.snapshots import FAULTS

KINDS = ("healthy", "detection", "collecting", "walk", "after")
TARGET, AIM = 1000, 500
DETECTION_FN = re.compile(r"^(takeoff|cruise)_(external|internal)_\d+$")
INDEX_FN = re.compile(r"^(takeoff|cruise)_index_\d+$")
POW_FN = re.compile(r"powf|__ieee754_pow|__math_.*f$")
EXP_FN = re.compile(r"expf|__ieee754_exp")


# ---- the arithmetic lower bound ------------------------------------------------------
@dataclass(frozen=True)
class Flops:
    """Floating-point operations: normalisation (x - lo) / span, + - * /, and ^ (powf)."""

    norm: int = 0
    arith: int = 0
    pow: int = 0

    def __add__(self, o: Flops) -> Flops:
        return Flops(self.norm + o.norm, self.arith + o.arith, self.pow + o.pow)

    @property
    def total(self) -> int:
        return self.norm + self.arith + self.pow

    @property
    def without_pow(self) -> int:
        return self.norm + self.arith


def formula_flops(m: ExplicitModel) -> Flops:
    """What the generated C of ``m`` computes (jetfdi_codegen.c_expr): each
    used input normalised once, one operation per operator node, except
    operators over constants only, which the compiler folds."""
    used = {int(v) for k, v in m.tree if k == VAR}
    arith = pw = 0
    stack: list[bool] = []  # per operand: depends on an input
    for node in reversed(m.tree):
        kind, value = node
        if kind in (CONST, PARAM):
            stack.append(False)
        elif kind == VAR:
            stack.append(True)
        else:
            args = [stack.pop() for _ in range(arity(node))]
            live = any(args)
            if live and kind == OP and int(value) == POW:
                pw += 1
            elif live:
                arith += 1
            stack.append(live)
    return Flops(2 * len(used), arith, pw)


@dataclass
class PhaseBound:
    phase: str
    regimes: int
    windows: tuple[int, ...]
    iso_window: int
    depth: int
    detection: list[Flops]  # per regime: every variant's formula
    indices: Flops  # every tree node's index
    index_each: list[Flops]

    def runtime(self, kind: str) -> int:
        """fdi_step's own arithmetic beyond the formulas: per variant the
        residual, its scaling and the window mean; per node while collecting
        the residual, its bound and the window sum; per level of the walk
        the mean."""
        n = sum(2 + w + 1 for w in self.windows)
        if kind in ("detection", "collecting", "walk"):
            n += 3 * len(self.index_each)
        if kind == "walk":
            n += self.depth
        return n

    def formulas(self, kind: str, regime: int) -> Flops:
        out = self.detection[regime]
        if kind in ("detection", "collecting", "walk"):
            out = out + self.indices
        return out

    def longest(self) -> tuple[int, Flops]:
        r = max(range(self.regimes), key=lambda k: self.detection[k].total)
        return r, self.formulas("walk", r)


def phase_bounds(b: bundle_mod.Bundle) -> dict[str, PhaseBound]:
    out = {}
    for p in b.phases:
        iso = b.isolation_of(p.phase)
        boxes = p.regime_boxes()
        det = [
            sum((formula_flops(v.regimes[k].model) for v in p.variants), Flops())
            for k in range(len(boxes))
        ]
        each = [formula_flops(nd.index) for nd in iso.nodes] if iso else []
        out[p.phase] = PhaseBound(
            p.phase,
            len(boxes),
            tuple(v.window for v in p.variants),
            iso.window if iso else 0,
            tree_depth(iso.nodes) if iso else 0,
            det,
            sum(each, Flops()),
            each,
        )
    return out


def tree_depth(nodes: Sequence[bundle_mod.IsolationNode]) -> int:
    best, todo = 0, [(0, 1)]
    while todo:
        i, d = todo.pop()
        best = max(best, d)
        todo.extend((c, d + 1) for c in (nodes[i].child_a, nodes[i].child_b) if c is not None)
    return best


# ---- callgrind -----------------------------------------------------------------------
@dataclass
class Dump:
    """One callgrind dump: Ir in all, per function its own Ir, per (caller,
    callee) the Ir of the calls (inclusive)."""

    label: str
    total: int
    self_ir: dict[str, int] = field(default_factory=dict)
    call_ir: dict[tuple[str, str], int] = field(default_factory=dict)
    line_ir: dict[tuple[str, str, int], int] = field(default_factory=dict)  # own, per source line

    def inclusive(self, match: re.Pattern[str]) -> int:
        """Ir of the matching functions and what they call, not counting a
        matching function called from another one twice."""
        own = sum(v for f, v in self.self_ir.items() if match.search(f))
        out = sum(
            v for (a, c), v in self.call_ir.items() if match.search(a) and not match.search(c)
        )
        return own + out

    def called_from(self, caller: re.Pattern[str], callee: re.Pattern[str]) -> int:
        return sum(v for (a, c), v in self.call_ir.items() if caller.search(a) and callee.search(c))


NAME = re.compile(r"^\((\d+)\)(?: (.*))?$")


def parse_dump(path: Path, names: dict[str, str], files: dict[str, str]) -> Dump:
    """The callgrind format (events Ir; positions line, or instr line): fn=
    sets the function, fl=/fi=/fe= the source file, cfn= and calls= announce
    a call whose cost line follows; every other cost line is the function's
    own. Positions may be relative (+n, -n) or repeated (*)."""
    label, total, n_pos = "", 0, 1
    fn, cfn, src = "?", "?", "?"
    pos: list[int] = [0]
    in_call = False
    self_ir: dict[str, int] = defaultdict(int)
    call_ir: dict[tuple[str, str], int] = defaultdict(int)
    line_ir: dict[tuple[str, str, int], int] = defaultdict(int)

    def name_of(spec: str, table: dict[str, str]) -> str:
        m = NAME.match(spec)
        if m is None:
            return spec
        if m.group(2) is not None:
            table[m.group(1)] = m.group(2)
        return table.get(m.group(1), spec)

    for line in path.read_text().splitlines():
        if not line:
            continue
        c = line[0]
        if c.isdigit() or c in "+-*":
            parts = line.split()
            for i, p in enumerate(parts[:n_pos]):
                if p[0] in "+-":
                    pos[i] += int(p, 0)
                elif p != "*":
                    pos[i] = int(p, 0)
            cost = int(parts[n_pos]) if len(parts) > n_pos else 0
            if in_call:
                call_ir[(fn, cfn)] += cost
                in_call = False
            else:
                self_ir[fn] += cost
                line_ir[(fn, src, pos[-1])] += cost
        elif line.startswith("fn="):
            fn = name_of(line[3:], names)
        elif line.startswith(("fl=", "fi=", "fe=")):
            src = name_of(line[3:], files)
        elif line.startswith(("cfi=", "cfl=")):
            name_of(line[4:], files)  # only defines the name
        elif line.startswith("cfn="):
            cfn = name_of(line[4:], names)
        elif line.startswith("calls="):
            in_call = True
        elif line.startswith("desc: Trigger:"):
            label = line.split("Client Request:", 1)[-1].strip() if "Client" in line else ""
        elif line.startswith(("totals:", "summary:")):
            total = int(line.split()[1])
        elif line.startswith("positions:"):
            n_pos = len(line.split()) - 1
            pos = [0] * n_pos
    return Dump(label, total, dict(self_ir), dict(call_ir), dict(line_ir))


DEFINITION = re.compile(r"^[A-Za-z_][\w \*]*?\b(\w+)\s*\([^;]*$")


def source_functions(path: Path) -> dict[int, str]:
    """Line number -> the C function whose body holds it (top-level
    definitions from their first line to the closing brace in column 0)."""
    out: dict[int, str] = {}
    name = ""
    for n, text in enumerate(path.read_text().splitlines(), start=1):
        m = DEFINITION.match(text)
        if m and not name:
            name = m.group(1)
        if name:
            out[n] = name
        if text.startswith("}"):
            name = ""
    return out


def runtime_split(d: Dump, fdi_src: Sequence[Path]) -> dict[str, int]:
    """fdi_step's own Ir by the function of the runtime's files (fdi.c and
    one per method) the line belongs to (static helpers inlined where they
    are called)."""
    where = {p.name: source_functions(p) for p in fdi_src}
    out: dict[str, int] = defaultdict(int)
    for (fn, src, ln), v in d.line_ir.items():
        if fn.startswith("fdi_"):
            name = Path(src).name
            key = where[name].get(ln, "?") if name in where else name
            out[key] += v
    return dict(out)


def callgrind(
    binary: Path, csv: Path, toggle: Sequence[str], work: Path
) -> tuple[str, dict[int, Dump]]:
    """Run binary on csv under callgrind, one dump per step, collecting inside
    the ``toggle`` functions (and what they call); (stdout, dumps by step)."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    cmd = [
        "valgrind",
        "--tool=callgrind",
        "--collect-atstart=no",
        *(f"--toggle-collect={t}" for t in toggle),
        f"--callgrind-out-file={work / 'callgrind.out'}",
        str(binary),
        str(csv),
    ]
    p = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr[-2000:]}")
    names: dict[str, str] = {}
    sources: dict[str, str] = {}
    dumps: dict[int, Dump] = {}
    outs = sorted(work.glob("callgrind.out.*"), key=lambda f: int(f.suffix[1:]))
    for f in outs:
        d = parse_dump(f, names, sources)
        m = re.match(r"step (\d+)", d.label)
        if m:
            dumps[int(m.group(1))] = d
    return p.stdout, dumps


# ---- fdi_step ------------------------------------------------------------------------
@dataclass
class Step:
    step: int
    kind: str
    status: int
    regime: int
    fault: int
    ir: int
    detection: int  # detection formulas, without their powf
    detection_powf: int  # powf (and what it calls) from the detection formulas
    indices: int  # fault-index formulas, without their powf
    indices_powf: int  # powf from the fault indices
    runtime: int  # fdi_step itself and its static helpers
    libc: int  # memset and the like
    runtime_by_function: dict[str, int]  # runtime by the libfdi function of the line

    @property
    def powf(self) -> int:
        return self.detection_powf + self.indices_powf


def fdi_steps(
    binary: Path, csv: Path, work: Path, fdi_src: Sequence[Path]
) -> tuple[list[Step], dict[str, int]]:
    out, dumps = callgrind(binary, csv, ("fdi_step", "fdi_isolate"), work)  # the walk too
    info: dict[str, int] = {}
    steps = []
    for line in out.splitlines():
        if line.startswith("#"):
            words = line[1:].split()
            for key in ("state_bytes", "result_bytes"):
                if key in words:
                    info[key] = int(words[words.index(key) + 1])
            continue
        w = line.split()
        if not w or not w[0].isdigit():
            continue
        k = int(w[0])
        d = dumps.get(k)
        if d is None:
            sys.exit(f"{binary}: no callgrind dump for step {k}")
        det = d.inclusive(DETECTION_FN)
        idx = d.inclusive(INDEX_FN)
        det_pow = d.called_from(DETECTION_FN, POW_FN)
        idx_pow = d.called_from(INDEX_FN, POW_FN)
        fdi_own = sum(v for f, v in d.self_ir.items() if f.startswith("fdi_"))
        steps.append(
            Step(
                step=k,
                kind=w[1],
                status=int(w[2]),
                regime=int(w[3]),
                fault=int(w[8]),
                ir=d.total,
                detection=det - det_pow,
                detection_powf=det_pow,
                indices=idx - idx_pow,
                indices_powf=idx_pow,
                runtime=fdi_own,
                libc=d.total - det - idx - fdi_own,
                runtime_by_function=runtime_split(d, fdi_src),
            )
        )
    return steps, info


def baseline_steps(binary: Path, csv: Path, work: Path) -> tuple[list[int], list[int], list[str]]:
    """Per snapshot: Ir of bench_infer, Ir of expf in it; and the printed rows."""
    out, dumps = callgrind(binary, csv, ("bench_infer",), work)
    rows = [ln for ln in out.splitlines() if ln and ln[0].isdigit()]
    irs, exps = [], []
    for ln in rows:
        d = dumps[int(ln.split()[0])]
        irs.append(d.total)
        exps.append(d.inclusive(EXP_FN))
    return irs, exps, rows


# ---- sizes ---------------------------------------------------------------------------
def size_of(tool: str, files: Iterable[Path]) -> dict[str, tuple[int, int, int]]:
    """Berkeley size (text incl. rodata, data, bss) per file; {} without the tool."""
    files = [f for f in files if f.exists()]
    if not files or shutil.which(tool) is None:
        return {}
    p = subprocess.run([tool, *map(str, files)], capture_output=True, text=True, check=True)
    out = {}
    for ln in p.stdout.splitlines()[1:]:
        w = ln.split()
        out[Path(w[5]).name] = (int(w[0]), int(w[1]), int(w[2]))
    return out


def tool_version(cmd: Sequence[str]) -> str:
    if shutil.which(cmd[0]) is None:
        return "not installed"
    p = subprocess.run(list(cmd), capture_output=True, text=True, check=False)
    return (p.stdout or p.stderr).splitlines()[0].strip()


# ---- report --------------------------------------------------------------------------
def stats(values: Sequence[int]) -> tuple[int, int, int]:
    return min(values), int(statistics.median(values)), max(values)


def fmt_kb(n: int | None) -> str:
    return "n/a" if n is None else f"{n:,} B"


def pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.0f} %"


class Report:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, *lines: str) -> None:
        self.lines.extend(lines)

    def table(self, head: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
        self.lines.append("| " + " | ".join(head) + " |")
        self.lines.append("| " + " | ".join("---" for _ in head) + " |")
        for r in rows:
            self.lines.append("| " + " | ".join(str(c) for c in r) + " |")
        self.lines.append("")


PHASE_NAMES = ("takeoff", "cruise")
OBJECTS = ("fdi", "fdi_model", "mlp_model", "rf_model")
IMAGES = ("empty", "fdi", "mlp", "rf")
BASELINES = (("mlp", "emlearn MLP (14-16-8, relu, softmax)"), ("rf", "emlearn RF (10 trees)"))
ACCURACY_KEY = {"isolator": "isolator", "mlp": "mlp", "rf": "random_forest"}  # in baselines.json
ISOLATING = ("detection", "collecting", "walk")  # steps that evaluate the fault indices


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bundle", required=True)
    ap.add_argument("--bench-dir", default="build/bench")
    ap.add_argument("--sequences", nargs="+", required=True, help="snapshot CSVs, first: main")
    ap.add_argument("--out", default=None, help="markdown (default BENCH_DIR/fdi_step.md)")
    ap.add_argument(
        "--fdi-src",
        nargs="+",
        default=sorted(str(p) for p in Path("libfdi/src").glob("*.c")),
        help="the runtime's files, for its split by function",
    )
    ap.add_argument("--cflags", default="", help="x86-64 flags, as the Makefile used them")
    ap.add_argument("--arm-cflags", default="", help="Cortex-M4 flags")
    return ap.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> None:
    args = parse_args(argv)
    bd = Path(args.bench_dir)
    md_path = Path(args.out) if args.out else bd / "fdi_step.md"
    bounds = phase_bounds(bundle_mod.load(args.bundle))
    data: dict[str, Any] = {"bundle": args.bundle, "sequences": {}}
    rep = Report()
    header(rep, args)
    main_steps: list[Step] = []
    for n_seq, csv in enumerate(args.sequences):
        path = Path(csv)
        steps, info = run_fdi_step(bd, path, [Path(p) for p in args.fdi_src])
        data["sequences"][path.name] = [asdict(s) for s in steps]
        data["state"] = info
        if n_seq == 0:
            main_steps = steps
        sequence_tables(rep, path, steps, bounds[phase_of(path, steps)])
    bound_table(rep, bounds)
    data["bounds"] = {k: asdict(v) for k, v in bounds.items()}
    csv0 = Path(args.sequences[0])
    data["baselines"] = run_baselines(bd, [Path(s) for s in args.sequences], main_steps)
    data["sizes"] = sizes(bd)
    bj_path = bd / "baselines" / "baselines.json"
    bj: dict[str, Any] = json.loads(bj_path.read_text()) if bj_path.exists() else {}
    side_by_side(rep, csv0, main_steps, data, bj)
    rep(*[f"- {n}" for n in notes(args.sequences[1:], main_steps, data, bj)], "")
    write(md_path, rep, data)


def header(rep: Report, args: argparse.Namespace) -> None:
    rep(
        "# fdi_step: instructions per step, lower bound, emlearn baselines",
        "",
        f"Model: `{args.bundle}` (content {b_hash(args.bundle)[:12]}), generated C in "
        "build/gen/fixture. Instructions (Ir) counted by callgrind, one dump per step "
        "(`--toggle-collect=fdi_step` and `fdi_isolate`: the step, the walk when the step fills "
        "the isolation window, and everything they call, libm included), "
        "x86-64, statically linked. Runtime measured: "
        f"`{' '.join(args.fdi_src)}` (sha256 of them in that order "
        f"{files_hash([Path(p) for p in args.fdi_src])[:12]}).",
        "",
        f"- x86-64: `{tool_version(['gcc', '--version'])}`, `{args.cflags}`",
        f"- {tool_version(['valgrind', '--version'])}",
        f"- Cortex-M4: `{tool_version(['arm-none-eabi-gcc', '--version'])}`, `{args.arm_cflags}`",
        "",
    )


# ---- running the binaries --------------------------------------------------------------
def run_fdi_step(bd: Path, csv: Path, fdi_src: Sequence[Path]) -> tuple[list[Step], dict[str, int]]:
    """fdi_bench on one sequence under callgrind: the steps and the state sizes it printed."""
    return fdi_steps(bd / "fdi_bench", csv, bd / "callgrind" / csv.stem, fdi_src)


def run_baselines(
    bd: Path, sequences: Sequence[Path], main_steps: Sequence[Step]
) -> dict[str, Any]:
    """The emlearn baselines under callgrind: Ir and expf per snapshot of the
    main sequence, their window decision there, and Ir on the other sequences."""
    csv0 = sequences[0]
    base: dict[str, Any] = {}
    for kind in ("mlp", "rf"):
        binary = bd / f"{kind}_bench"
        if not binary.exists():
            continue
        irs, exps, rows_out = baseline_steps(binary, csv0, bd / "callgrind" / f"{kind}_{csv0.stem}")
        base[kind] = {"ir": irs, "expf": exps, "window_fault": window_fault(rows_out, main_steps)}
        for op in sequences[1:]:
            o_irs, _, _ = baseline_steps(binary, op, bd / "callgrind" / f"{kind}_{op.stem}")
            base[kind].setdefault("others", {})[op.name] = o_irs
    return base


def sizes(bd: Path) -> dict[str, dict[str, tuple[int, int, int]]]:
    """Berkeley sizes of the objects (x86-64, Cortex-M4) and the Cortex-M4 images."""
    return {
        "x86": size_of("size", [bd / "obj" / "x86" / f"{n}.o" for n in OBJECTS]),
        "arm": size_of("arm-none-eabi-size", [bd / "obj" / "arm" / f"{n}.o" for n in OBJECTS]),
        "arm_elf": size_of("arm-none-eabi-size", [bd / "arm" / f"{n}.elf" for n in IMAGES]),
    }


def write(md_path: Path, rep: Report, data: dict[str, Any]) -> None:
    md = "\n".join(rep.lines)
    md_path.parent.mkdir(parents=True, exist_ok=True)
    md_path.write_text(md)
    md_path.with_suffix(".json").write_text(json.dumps(data, indent=1, default=str) + "\n")
    print(md)


# ---- per sequence ----------------------------------------------------------------------
def sequence_tables(rep: Report, path: Path, steps: Sequence[Step], pb: PhaseBound) -> None:
    """Ir per kind of step against the lower bound, the worst step, and the
    runtime's share by the libfdi function."""
    ok = [s for s in steps if s.status == 0]
    rep(
        f"## Instructions per fdi_step: `{path.name}` ({pb.phase}, {len(steps)} steps)",
        "",
        "Per kind of step: Ir min / median / max over the steps of that kind; the "
        "split is of the step with the most Ir (detection formulas and fault indices "
        "without their powf calls; runtime: fdi_step and its inlined helpers; libc: "
        "whatever else it calls, e.g. memset when not inlined). Lower bound: the "
        "formulas' floating-point operations at that step (regime as measured), "
        "normalisation included, powf as 1; "
        "Ir / flop without powf leaves powf out of both, the last column compares the "
        "formulas' own instructions with their own operations.",
        "",
    )
    rep.table(
        [
            "step",
            "n",
            "Ir min / median / max",
            "detection formulas",
            "fault indices",
            "powf",
            "runtime",
            "libc",
            "lower bound (flops)",
            "Ir / flop",
            "Ir / flop without powf",
            "formulas' own Ir / their flop (no powf)",
        ],
        [kind_row(kind, ks, pb) for kind, ks in by_kind(ok)],
    )
    worst = max(ok, key=lambda s: s.ir)
    verdict = (
        "meets the aim" if worst.ir <= AIM else "meets the target" if worst.ir <= TARGET
        else "misses the target"
    )  # fmt: skip
    rep(
        f"Worst case over the sequence: **{worst.ir:,} Ir** at step {worst.step} "
        f"({worst.kind}, regime {worst.regime}): {verdict} (target <= {TARGET:,}, aim "
        f"{AIM}). Of it powf {worst.powf:,} ({100 * worst.powf / worst.ir:.0f} %), "
        f"detection formulas {worst.detection:,}, fault indices {worst.indices:,}, "
        f"runtime {worst.runtime:,}, libc {worst.libc:,}.",
        "",
        "The runtime column by the libfdi function its instructions come from (the "
        "static helpers are inlined; fdi_locate: finiteness of every field read, "
        "envelope, regime box), same steps:",
        "",
    )
    fns = sorted({f for s in ok for f in s.runtime_by_function})
    fns.sort(key=lambda f: -max(s.runtime_by_function.get(f, 0) for s in ok))
    split_rows = []
    for kind, ks in by_kind(ok):
        w = max(ks, key=lambda s: s.ir)
        split_rows.append(
            [kind, f"{w.runtime:,}", *(f"{w.runtime_by_function.get(f, 0):,}" for f in fns)]
        )
    rep.table(["step", "runtime", *fns], split_rows)


def by_kind(ok: Sequence[Step]) -> list[tuple[str, list[Step]]]:
    """The steps of each kind that occurred, in the order of KINDS."""
    out = [(kind, [s for s in ok if s.kind == kind]) for kind in KINDS]
    return [(kind, ks) for kind, ks in out if ks]


def kind_row(kind: str, ks: Sequence[Step], pb: PhaseBound) -> list[Any]:
    lo, med, hi = stats([s.ir for s in ks])
    w = max(ks, key=lambda s: s.ir)
    fl = pb.formulas(kind, w.regime)
    n_pow = fl.pow
    return [
        kind,
        len(ks),
        f"{lo:,} / {med:,} / **{hi:,}**",
        f"{w.detection:,}",
        f"{w.indices:,}",
        f"{w.powf:,} ({n_pow} calls, {w.powf / n_pow:.0f} each)" if n_pow else "0",
        f"{w.runtime:,}",
        f"{w.libc:,}",
        f"{fl.total} ({fl.norm} norm + {fl.arith} arith + {fl.pow} pow)",
        f"{w.ir / fl.total:.1f}",
        f"{(w.ir - w.powf) / fl.without_pow:.1f}" if fl.without_pow else "n/a",
        f"{(w.detection + w.indices) / fl.without_pow:.1f}" if fl.without_pow else "n/a",
    ]


# ---- the lower bound -------------------------------------------------------------------
def bound_table(rep: Report, bounds: dict[str, PhaseBound]) -> None:
    rep("## Arithmetic lower bound per phase (the model's longest path)", "")
    rep(
        "Floating-point operations of the formulas as generated (two per normalised "
        "input, one per operator; operators on constants only are folded by the compiler "
        "and not counted; fabs not counted; powf as 1). Longest path: every variant's "
        "formula in the costliest regime, every tree node's index (collecting), the "
        "walk. fdi_step's own arithmetic (residual, scale, window mean, node residual, "
        "bound, window sum, walk means) is listed beside it, not in the bound.",
        "",
    )
    rows = []
    for ph in PHASE_NAMES:
        if ph not in bounds:
            continue
        pb = bounds[ph]
        r, fl = pb.longest()
        det = [d.total for d in pb.detection]
        rows.append(
            [
                ph,
                pb.regimes,
                f"{min(det)}-{max(det)}" if pb.regimes > 1 else str(det[0]),
                f"{pb.indices.total} ({len(pb.index_each)} nodes)",
                f"{fl.total} ({fl.norm} + {fl.arith} + {fl.pow} pow), regime {r}",
                pb.runtime("walk"),
                f"{fl.pow} powf + {fl.without_pow} other",
            ]
        )
    rep.table(
        [
            "phase",
            "regimes",
            "detection flops per regime",
            "fault-index flops",
            "longest path: flops (norm + arith + pow)",
            "runtime arithmetic",
            "of which",
        ],
        rows,
    )


# ---- ours beside the baselines ---------------------------------------------------------
def code_bytes(sz: dict[str, tuple[int, int, int]], names: Sequence[str]) -> int | None:
    """Text (with rodata) + data of the objects; None if one was not measured."""
    if not all(n in sz for n in names):
        return None
    return sum(sz[n][0] + sz[n][1] for n in names)


def linked_bytes(elf: dict[str, tuple[int, int, int]], name: str) -> int | None:
    """Text + data the image adds over an empty one (libm and libc included)."""
    if name not in elf or "empty.elf" not in elf:
        return None
    return sum(elf[name][:2]) - sum(elf["empty.elf"][:2])


def accuracy(acc: dict[str, Any], method: str) -> str:
    """Correct isolations of the thesis protocol per phase (protocol all in brackets)."""
    parts = []
    for ph in PHASE_NAMES:
        thesis = acc.get(ph, {}).get("thesis", {}).get(method)
        every = acc.get(ph, {}).get("all", {}).get(method)
        if thesis:
            s = f"{ph} {pct(thesis['correct_rate'])} of {thesis['sequences']}"
            if every:
                s += f" ({pct(every['correct_rate'])} of {every['sequences']})"
            parts.append(s)
    return "; ".join(parts) or "n/a"


def side_by_side(
    rep: Report, csv0: Path, main_steps: Sequence[Step], data: dict[str, Any], bj: dict[str, Any]
) -> None:
    """Ours against each emlearn baseline: Ir per step, code, RAM, accuracy."""
    rep(
        f"## Side by side: ours vs the emlearn baselines (`{csv0.name}`)",
        "",
        "Instructions per step: ours, the worst fdi_step of the sequence (detection, "
        "and while collecting every fault index, and the walk); a baseline isolates "
        "only, so onboard it needs a detector too: our worst detection-only step plus "
        "its worst inference. Isolation per snapshot: ours, a collecting step minus the "
        "median detection-only step (the fault indices, their powf and the runtime's "
        "per-node work; the max is the walk step); a baseline, one snapshot of the "
        "window: normalisation, emlearn's class probabilities and the window's running "
        "sums, max / median over the sequence's 100 snapshots. Code: text (with rodata) "
        "+ data of the objects (ours: fdi.o + fdi_model.o; a baseline: its generated .c; "
        "both phases each); Cortex-M4 linked: the image of size_main.c minus an empty "
        "one (newlib, --gc-sections; libm and libc functions pulled in included). "
        "Accuracy: the isolation study (`isolation_evaluation.evaluate_isolation` on "
        "this bundle, thesis protocol: per isolable fault 6 random severities in its "
        "isolable range; in brackets protocol all: every fault at random severities "
        "in 1-10 %, missed and incomplete sequences counting as wrong; 100-snapshot "
        "sequences, fault from snapshot 50, noise none), correct / sequences; the "
        "baselines classify the same windows as the tree, as scikit-learn models, and "
        "the emlearn C agrees with them (notes).",
        "",
    )
    x86, arm, elf = data["sizes"]["x86"], data["sizes"]["arm"], data["sizes"]["arm_elf"]
    acc = bj.get("accuracy", {})
    ok0 = [s for s in main_steps if s.status == 0]
    coll = [s for s in ok0 if s.kind in ISOLATING]
    healthy = [s.ir for s in ok0 if s.kind == "healthy"]
    det_only = max(healthy) if healthy else 0
    base_ir = int(statistics.median(healthy)) if healthy else 0
    iso_inc = [s.ir - base_ir for s in coll]
    iso_parts = [s.indices + s.indices_powf for s in coll]
    ours = ["fdi.o", "fdi_model.o"]
    trows = [
        [
            "ours: GP detection + fault tree",
            f"**{max(s.ir for s in ok0):,}**",
            f"{det_only:,}",
            f"{max(iso_inc):,} / {int(statistics.median(iso_inc)):,}" if coll else "n/a",
            f"{max(iso_parts):,}" if coll else "n/a",
            fmt_kb(code_bytes(x86, ours)),
            fmt_kb(code_bytes(arm, ours)),
            fmt_kb(linked_bytes(elf, "fdi.elf")),
            f"{data['state'].get('state_bytes', 0):,} B state (caller's)",
            accuracy(acc, ACCURACY_KEY["isolator"]),
        ]
    ]
    for kind, label in BASELINES:
        if kind not in data["baselines"]:
            continue
        _, med, hi = stats(data["baselines"][kind]["ir"])
        obj = f"{kind}_model.o"
        ram = (x86.get(obj, (0, 0, 0))[2]) if obj in x86 else 0
        trows.append(
            [
                label,
                f"**{det_only + hi:,}** (ours {det_only:,} + {hi:,})",
                "none: needs a detector",
                f"{hi:,} / {med:,}",
                f"{hi:,}",
                fmt_kb(code_bytes(x86, [obj])),
                fmt_kb(code_bytes(arm, [obj])),
                fmt_kb(linked_bytes(elf, f"{kind}.elf")),
                f"{ram:,} B static buffers + 32 B window sums",
                accuracy(acc, ACCURACY_KEY[kind]),
            ]
        )
    rep.table(
        [
            "method",
            "Ir per step, detection + isolation (worst)",
            "Ir detection-only step (worst)",
            "Ir isolation per snapshot (max / median)",
            "of which the model (ours: fault indices incl. powf)",
            "code x86-64 -O2",
            "code Cortex-M4 -Os",
            "Cortex-M4 linked, with libm",
            "RAM",
            "isolation accuracy: thesis protocol (all faults, 1-10 %)",
        ],
        trows,
    )


def notes(
    others: Sequence[str], main_steps: Sequence[Step], data: dict[str, Any], bj: dict[str, Any]
) -> list[str]:
    """The notes under the side-by-side table: expf's share, the baselines'
    window decision, the other sequences, what is not isolable, emlearn's
    agreement with scikit-learn, the tree's decision."""
    base = data["baselines"]
    acc = bj.get("accuracy", {})
    out = []
    for kind in base:
        irs, exps = base[kind]["ir"], base[kind]["expf"]
        if any(exps):
            i = max(range(len(irs)), key=lambda j: irs[j])
            out.append(
                f"{kind}: of the worst inference's {irs[i]:,} Ir, expf (softmax) {exps[i]:,}"
            )
        wf = base[kind]["window_fault"]
        if wf:
            out.append(f"{kind}: C window decision over the tree's window of this sequence: {wf}")
    for other in others:
        name = Path(other).name
        o_steps = [Step(**st) for st in data["sequences"][name] if st["status"] == 0]
        o_h = [st.ir for st in o_steps if st.kind in ("healthy", "after")]
        o_w = max(o_steps, key=lambda st: st.ir)
        parts = [f"ours worst {o_w.ir:,} ({o_w.kind}), detection-only up to {max(o_h):,}"]
        for kind in base:
            _, med, hi = stats(base[kind]["others"][name])
            parts.append(f"{kind} per snapshot {hi:,} / {med:,} (max / median)")
        out.append(f"`{name}`: " + "; ".join(parts))
    for ph, a in acc.items():
        missing = a.get("thesis", {}).get("not_isolable") if isinstance(a, dict) else None
        if missing:
            out.append(f"{ph}: not isolable by the tree, left out of the thesis protocol: "
                       f"{', '.join(missing)}")  # fmt: skip
    for ph, a in bj.get("agreement", {}).items():
        for kind in ("mlp", "rf"):
            if kind in a:
                out.append(
                    f"{ph} {kind}: emlearn C vs scikit-learn on {a[kind]['rows']} held-out "
                    f"snapshots: argmax agrees on {pct(a[kind]['argmax_agreement'])}, max "
                    f"|probability difference| {a[kind]['max_abs_probability_difference']:.2g}"
                )
        if "rf_nodes" in a:
            out.append(f"{ph} rf: {a['rf_nodes']} tree nodes, depth up to {a['rf_max_depth']}")
    ok0 = [s for s in main_steps if s.status == 0]
    if any(s.kind in ISOLATING for s in ok0):
        tree_fault = next((s.fault for s in ok0 if s.kind == "walk"), 0)
        out.append(f"ours on this sequence: the tree walk isolated {FAULTS[tree_fault]}")
    if acc.get("wall_time_s") is not None:
        out.append(f"isolation study wall time {acc['wall_time_s']} s ({acc.get('config')})")
    return out


def files_hash(paths: Sequence[Path]) -> str:
    h = hashlib.sha256()
    for p in paths:
        h.update(p.read_bytes())
    return h.hexdigest()


def b_hash(path: str) -> str:
    h = json.loads(Path(path).read_text()).get("content_sha256", "")
    return str(h)


def phase_of(csv: Path, steps: Sequence[Step]) -> str:
    first = csv.read_text().splitlines()[1].split(",")[0] if steps else "takeoff"
    return first if first in ("takeoff", "cruise") else "takeoff"


def window_fault(rows: Sequence[str], steps: Sequence[Step]) -> str:
    """The baseline's decision (argmax of the summed probabilities) over the
    snapshots fdi_step collected (detection step to walk step)."""
    span = [s.step for s in steps if s.kind in ("detection", "collecting", "walk")]
    if not span:
        return ""
    probs = {int(r.split()[0]): [float(v) for v in r.split()[1:]] for r in rows if r[0].isdigit()}
    sums = [sum(probs[k][c] for k in span) for c in range(len(probs[span[0]]))]
    best = max(range(len(sums)), key=lambda c: sums[c])  # ties: the first, as argmax
    return f"{FAULTS[best + 1]} (mean probability {sums[best] / len(span):.2f})"


if __name__ == "__main__":
    main()
