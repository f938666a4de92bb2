"""``make demo``: the default chain end to end, from snapshots to firmware
flying on an emulated Cortex-M4, and a report a person wants to read.

    python demo/run_demo.py [--quick] [--data A.csv B.csv ...] [--out build/demo]
                            [--report build/report] [--seed 1]

Stages (each timed; a failure names its stage and its log): simulate
take-off and cruise snapshots (or read ``--data``), train the default bundle
(every sensor's residual, fault signatures) with thresholds for the
false-alarm budget, retune it for the default sensor noise, generate the C,
embed fault scenarios with the specification's verdict on each, build the
demo firmware (demo/firmware) for the host and the Cortex-M4, fly both
(the M4 on QEMU's mps2-an386), evaluate the bundle as it ships, measure
"unknown" on two faults and sensor biases, write the report (HTML and
Markdown) and check it in headless Chromium.

Everything is written under ``OUT.partial`` and moved to OUT (and
OUT.partial/report to ``--report``) only when every stage passed: nothing
half-written looks finished. ``--quick`` (``make demo DEMO_QUICK=1``, what
``make test`` runs) is the same chain on fewer rows and sequences.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / ".venv" / "bin"
ENGINE_SIM = ROOT / "build" / "bin" / "engine_sim"
PHASES = ("takeoff", "cruise")


@dataclass(frozen=True)
class Settings:
    """How much the demo simulates and measures."""

    rows: dict[str, int]  # healthy training rows per phase
    sequences: int  # evaluate --simulate: fault sequences per fault and severity
    healthy_sequences: int  # ... and healthy sequences per phase
    unknown_sequences: int  # two-fault and sensor-bias sequences per phase
    flight_rows: int  # rows of each firmware scenario
    isolation_sequences: int  # evaluate --simulate: per fault and protocol
    oracle: bool  # evaluate beside the all-sensor oracle (its calibration flies 10^5 flights)
    baselines: bool
    fleet: tuple[int, int] = (200, 500)  # the ageing fleet: engines, flights each


FULL = Settings({"takeoff": 1520, "cruise": 2400}, 100, 5000, 40, 80, 50, True, True)
QUICK = Settings({"takeoff": 400, "cruise": 600}, 6, 400, 6, 60, 8, False, False, (12, 160))

# The firmware's scenarios: per phase, a healthy flight and faults at 2-3 %,
# from snapshot ONSET on, with the default sensor noise.
ONSET = 30
SCENARIOS: dict[str, list[tuple[str, float]]] = {
    "takeoff": [("none", 0.0), ("HT_eff", 2.0), ("LC_eff", 3.0), ("HC_flow", 2.0)],
    "cruise": [("none", 0.0), ("LT_eff", 2.0), ("LC_flow", 3.0), ("HT_flow", 2.0)],
}

# Seconds each stage took on this 2-core machine (full settings): the time
# left is these, scaled by how the stages so far compared with them.
EXPECTED = {
    "simulate": 1, "train": 20, "retune": 12, "codegen": 3, "scenarios": 10,
    "firmware": 25, "fly-host": 1, "fly-m4": 10, "evaluate": 180, "unknown": 60,
    "fleet": 180, "report": 10, "browser": 10,
}  # fmt: skip
EXPECTED_QUICK = {**EXPECTED, "train": 15, "retune": 8, "evaluate": 35, "unknown": 5,
                  "fleet": 20}  # fmt: skip


class StageError(Exception):
    """A stage failed: what, and where its log is."""


@dataclass
class Run:
    args: argparse.Namespace
    settings: Settings
    work: Path
    stages: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    started: float = field(default_factory=time.monotonic)
    ratio: float = 1.0  # actual / expected time of the stages so far

    @property
    def logs(self) -> Path:
        return self.work / "logs"

    def left(self, remaining: list[str]) -> float:
        table = EXPECTED_QUICK if self.args.quick else EXPECTED
        return self.ratio * sum(table.get(s, 5) for s in remaining)

    def cmd(self, stage: str, argv: Sequence[object], out: Path | None = None) -> str:
        """Run one command of ``stage``: stdout to ``out`` (or returned),
        stderr to the stage's log, its last progress line shown live."""
        self.logs.mkdir(parents=True, exist_ok=True)
        log = self.logs / f"{stage}.log"
        with log.open("a", encoding="utf-8") as lf:
            lf.write("$ " + " ".join(map(str, argv)) + "\n")
            lf.flush()
            sink = out.open("w", encoding="utf-8") if out else subprocess.PIPE
            try:
                p = subprocess.Popen(
                    list(map(str, argv)), stdout=sink, stderr=subprocess.PIPE, text=True,
                    cwd=ROOT,
                )  # fmt: skip
                assert p.stderr is not None
                for line in p.stderr:
                    lf.write(line)
                    self.live(stage, line.strip())
                text = p.stdout.read() if p.stdout else ""
                rc = p.wait()
            finally:
                if out:
                    sink.close()  # type: ignore[union-attr]
            if text:
                lf.write(text)
        if rc != 0:
            last = [ln for ln in log.read_text(encoding="utf-8").splitlines() if ln.strip()]
            raise StageError(f"{Path(str(argv[0])).name} exited {rc}: {last[-1] if last else ''}")
        return text

    def live(self, stage: str, line: str) -> None:
        if sys.stderr.isatty() and line:
            el = time.monotonic() - self.started
            sys.stderr.write(f"\r\033[K  [{stage} {_clock(el)}] {line[:100]}")
            sys.stderr.flush()


def _clock(s: float) -> str:
    return f"{int(s) // 60}:{int(s) % 60:02d}"


# ---- the stages --------------------------------------------------------------------------
def simulate(r: Run) -> dict[str, Any]:
    if r.args.data:
        files = [Path(f).resolve() for f in r.args.data]
        for f in files:
            if not f.is_file():
                raise StageError(f"{f}: not a readable file")
        return {"source": "files", "files": [str(f) for f in files]}
    for k, ph in enumerate(PHASES):
        r.cmd("simulate", [ENGINE_SIM, "generate", "--phase", ph, "--n", r.settings.rows[ph],
                           "--seed", r.args.seed + k, "--noise", "none"],
              r.work / f"{ph}.csv")  # fmt: skip
    return {"source": "simulator", "rows": r.settings.rows, "noise": "none"}


def _training_files(r: Run) -> list[str]:
    return list(r.args.data) if r.args.data else [str(r.work / f"{p}.csv") for p in PHASES]


def _has_fault_rows(files: list[str]) -> bool:
    sys.path.insert(0, str(ROOT / "host_tools" / "src"))
    from jetfdi.snapshots import read_csv

    t = read_csv(files)
    return bool((t.fault != "none").any())


def train(r: Run) -> dict[str, Any]:
    files = _training_files(r)
    argv = [BIN / "jetfdi", "train", "--data", *files, "--out", r.work / "bundle.json",
            "--seed", r.args.seed]  # fmt: skip
    if r.args.data:
        if _has_fault_rows(files):
            text = r.cmd("train", [*argv, "--isolation", "data"])
        else:
            try:
                text = r.cmd("train", [*argv, "--isolation", "simulator"])
                r.notes.append(
                    "the files have no fault-labelled rows: the isolation signatures come from "
                    "the built-in simulator's responses, which fit these files only as far as "
                    "their engine is libengine's reference engine"
                )
            except StageError as exc:
                text = r.cmd("train", [*argv, "--isolation", "none"])
                r.notes.append(
                    "the files have no fault-labelled rows and the simulator's fault responses "
                    f"do not fit them ({exc}): the bundle detects only; label fault rows in the "
                    "`fault` column to isolate"
                )
    else:
        argv += ["--calibration", "simulator", "--sensor-noise", "none", "--isolation", "simulator"]
        text = r.cmd("train", argv)
    (r.work / "train.txt").write_text(text, encoding="utf-8")
    return {"printout": "train.txt"}


def retune(r: Run) -> dict[str, Any]:
    if r.args.data:
        shutil.copyfile(r.work / "bundle.json", r.work / "bundle_shipped.json")
        r.notes.append(
            "not retuned: the thresholds come from the files' own rows, with their own noise"
        )
        return {"retuned": False}
    text = r.cmd("retune", [BIN / "jetfdi", "retune", "--bundle", r.work / "bundle.json",
                            "--keep-constants", "--calibration", "simulator", "--sensor-noise",
                            "default", "--seed", r.args.seed, "--out",
                            r.work / "bundle_shipped.json"])  # fmt: skip
    (r.work / "retune.txt").write_text(text, encoding="utf-8")
    return {"retuned": True, "noise": "default", "printout": "retune.txt"}


def codegen(r: Run) -> dict[str, Any]:
    r.cmd("codegen", [BIN / "jetfdi", "codegen", "--bundle", r.work / "bundle_shipped.json",
                      "--out-dir", r.work / "gen"])  # fmt: skip
    return {"files": sorted(p.name for p in (r.work / "gen").iterdir())}


def scenarios(r: Run) -> dict[str, Any]:
    d = r.work / "scenarios"
    d.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    if r.args.data:
        files = _file_scenarios(r, d)
    else:
        for p, ph in enumerate(PHASES):
            for j, (fault, sev) in enumerate(SCENARIOS[ph]):
                name = ph + ("_healthy" if fault == "none" else f"_{fault}_{sev:g}pct")
                extra = [] if fault == "none" else ["--fault", fault, "--severity", sev,
                                                    "--onset", ONSET]  # fmt: skip
                f = d / f"{name}.csv"
                r.cmd("scenarios", [ENGINE_SIM, "generate", "--phase", ph, "--n",
                                    r.settings.flight_rows, "--seed", 700 + 10 * p + j,
                                    "--noise", "default", *extra], f)  # fmt: skip
                files.append(f)
    r.cmd("scenarios", [BIN / "python", ROOT / "tests" / "fdi" / "flight_vectors.py", "--bundle",
                        r.work / "bundle_shipped.json", "--out", d / "fdi_flights.h",
                        "--reference", "float32", *files])  # fmt: skip
    return {"flights": [f.stem for f in files], "onset": None if r.args.data else ONSET}


def _file_scenarios(r: Run, d: Path) -> list[Path]:
    """The user's rows as flights: per file and phase, its first rows."""
    sys.path.insert(0, str(ROOT / "host_tools" / "src"))
    from jetfdi.snapshots import read_csv

    out = []
    for src in r.args.data:
        t = read_csv([src])
        for ph in PHASES:
            idx = [i for i, p in enumerate(t.phase) if p == ph][: 2 * r.settings.flight_rows]
            if not idx:
                continue
            lines = Path(src).read_text(encoding="utf-8").splitlines()
            header = lines[0]
            rows = [lines[int(t.source[i].rsplit(":", 1)[1]) - 1] for i in idx]
            f = d / f"{Path(src).stem}_{ph}.csv"
            f.write_text("\n".join([header, *rows]) + "\n", encoding="utf-8")
            out.append(f)
    if not out:
        raise StageError("the files have no take-off or cruise rows to fly")
    return out


def firmware(r: Run) -> dict[str, Any]:
    args = [f"GEN={r.work / 'gen'}", f"FLIGHTS={r.work / 'scenarios'}", f"OUT={r.work / 'fw'}"]
    r.cmd("firmware", ["make", "--no-print-directory", "-C", ROOT / "demo" / "firmware", *args,
                       "host", "m4", "sizes"])  # fmt: skip
    return {"sizes": _sizes(r.work / "fw" / "sizes.txt")}


def _sizes(path: Path) -> dict[str, Any]:
    """Berkeley sizes per object: flash (text) and RAM (data + bss)."""
    out: dict[str, Any] = {"objects": {}}
    for line in path.read_text(encoding="utf-8").splitlines()[1:]:
        text, data, bss, *_, name = line.split()
        out["objects"][Path(name).stem] = {"text": int(text), "data": int(data), "bss": int(bss)}
    objs = out["objects"].values()
    out["flash_bytes"] = sum(o["text"] + o["data"] for o in objs)
    out["ram_bytes"] = sum(o["data"] + o["bss"] for o in objs)
    out["model_bytes"] = out["objects"].get("fdi_model", {}).get("text", 0)
    return out


def fly_host(r: Run) -> dict[str, Any]:
    text = r.cmd("fly-host", [r.work / "fw" / "demo_host"])
    (r.work / "fly_host.txt").write_text(text, encoding="utf-8")
    return {"output": "fly_host.txt", "scenarios": _flown(text)}


def fly_m4(r: Run) -> dict[str, Any]:
    qemu = ["timeout", "300", "qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor",
            "none", "-semihosting-config", "enable=on,target=native", "-icount", "shift=6",
            "-kernel", r.work / "fw" / "demo_m4.elf"]  # fmt: skip
    r.logs.mkdir(parents=True, exist_ok=True)
    p = subprocess.run(list(map(str, qemu)), stdin=subprocess.DEVNULL, capture_output=True,
                       text=True, cwd=ROOT)  # fmt: skip
    text = p.stdout + p.stderr  # semihosting writes to stderr
    (r.work / "fly_m4.txt").write_text(text, encoding="utf-8")
    (r.logs / "fly-m4.log").write_text(" ".join(map(str, qemu)) + "\n" + text, encoding="utf-8")
    if p.returncode != 0:
        raise StageError(f"the M4 firmware exited {p.returncode} (fly_m4.txt)")
    return {"output": "fly_m4.txt", "scenarios": _flown(text)}


def _flown(text: str) -> dict[str, Any]:
    """The firmware's lines, parsed (demo_flight.c's format)."""
    import re

    out: dict[str, Any] = {}
    for line in text.splitlines():
        m = re.match(r"scenario (\S+?): (.*)$", line)
        if not m:
            if "scenarios as the specification says" in line:
                a, b = re.findall(r"(\d+) of (\d+)", line)[0]
                out["_agree"] = {"agree": int(a), "scenarios": int(b)}
            elif line.startswith("demo firmware: model"):
                out["_state_bytes"] = int(re.findall(r"state (\d+) bytes", line)[0])
            continue
        body = m.group(2)
        s: dict[str, Any] = {"line": line}
        d = re.search(r"detected at snapshot (\d+)", body)
        s["detected_at"] = int(d.group(1)) if d else None
        n = re.search(r"named (\S+)(?: \(([^)]*)\))? at snapshot (\d+)", body)
        s["named"] = n.group(1) if n else None
        s["unknown"] = n.group(2) if n and n.group(1) == "unknown" else None
        s["isolated_at"] = int(n.group(3)) if n else None
        sv = re.search(r"severity ([-\d.]+) %, margin ([-\d.]+)", body)
        s["severity_pct"] = float(sv.group(1)) if sv else None
        s["margin"] = float(sv.group(2)) if sv else None
        s["agrees"] = "specification agrees" in body
        c = re.search(r"instructions per step min (\d+) mean (\d+) max (\d+) \(healthy at most "
                      r"(\d+)(?:, the decision (\d+))?\)", body)  # fmt: skip
        if c:
            s["insns"] = {"min": int(c.group(1)), "mean": int(c.group(2)), "max": int(c.group(3)),
                          "healthy_max": int(c.group(4)),
                          "decision": int(c.group(5)) if c.group(5) else None}  # fmt: skip
        out[m.group(1)] = s
    return out


def evaluate(r: Run) -> dict[str, Any]:
    b = r.work / "bundle_shipped.json"
    out = r.work / "evaluation.json"
    argv = [BIN / "jetfdi", "evaluate", "--bundle", b, "--out", out, "--plots", r.work / "plots"]
    if r.args.data:
        argv += ["--data", *r.args.data]
        r.notes.append(
            "evaluated on the files it was trained on: judge it on other files with "
            "`jetfdi evaluate --bundle build/demo/bundle_shipped.json --data ...`"
        )
    else:
        argv += ["--simulate", "--sequences", r.settings.sequences, "--healthy-sequences",
                 r.settings.healthy_sequences, "--seed", 1000 + r.args.seed]  # fmt: skip
        argv += ["--isolation-sequences", r.settings.isolation_sequences]
        if not r.settings.baselines:
            argv.append("--no-baselines")
        if not r.settings.oracle:
            argv.append("--no-oracle")
    r.cmd("evaluate", argv, r.work / "evaluate.txt")
    return {"json": "evaluation.json", "text": "evaluate.txt"}


def unknown(r: Run) -> dict[str, Any]:
    if r.args.data:
        r.notes.append("two faults and sensor biases were not simulated: the data is the user's")
        return {"skipped": True}
    r.cmd("unknown", [BIN / "python", ROOT / "host_tools" / "bench" / "unknown_rates.py",
                      "--bundle", r.work / "bundle_shipped.json", "--noise", "default",
                      "--sequences", r.settings.unknown_sequences, "--out",
                      r.work / "unknown_rates.json"])  # fmt: skip
    return {"json": "unknown_rates.json"}


def fleet(r: Run) -> dict[str, Any]:
    """The ageing fleet (issue 29): the trained references retuned as a
    fleet's monitor (--tracker), judged over libengine's simulated fleet
    (scatter, deterioration, component and sensor faults) flight by flight."""
    if r.args.data:
        r.notes.append("no fleet was judged: the data is the user's (jetfdi evaluate --fleet)")
        return {"skipped": True}
    fb = r.work / "fleet_bundle.json"
    r.cmd("fleet", [BIN / "jetfdi", "retune", "--bundle", r.work / "bundle.json",
                    "--keep-constants", "--calibration", "simulator", "--sensor-noise",
                    "default", "--tracker", "--seed", r.args.seed, "--out", fb])  # fmt: skip
    engines, flights = r.settings.fleet
    argv = [BIN / "jetfdi", "evaluate", "--bundle", fb, "--out", r.work / "fleet.json",
            "--plots", r.work / "plots", "--seed", r.args.seed,
            "--fleet-simulate", engines, flights]  # fmt: skip
    r.cmd("fleet", argv, r.work / "fleet.txt")
    return {"json": "fleet.json", "engines": engines, "flights": flights}


def report(r: Run) -> dict[str, Any]:
    (r.work / "run.json").write_text(json.dumps(_run_record(r), indent=1) + "\n", "utf-8")
    r.cmd("report", [BIN / "python", ROOT / "demo" / "report.py", "--demo", r.work,
                     "--out", r.work / "report"])  # fmt: skip
    return {"html": "report/index.html", "markdown": "report/README.md"}


def browser(r: Run) -> dict[str, Any]:
    text = r.cmd("browser", [BIN / "python", ROOT / "demo" / "check_report.py",
                             "--report", r.work / "report" / "index.html",
                             "--demo", r.work])  # fmt: skip
    return {"check": text.strip()}


STAGES: list[tuple[str, Callable[[Run], dict[str, Any]]]] = [
    ("simulate", simulate), ("train", train), ("retune", retune), ("codegen", codegen),
    ("scenarios", scenarios), ("firmware", firmware), ("fly-host", fly_host),
    ("fly-m4", fly_m4), ("evaluate", evaluate), ("unknown", unknown), ("fleet", fleet),
    ("report", report),
    ("browser", browser),
]  # fmt: skip


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=ROOT, capture_output=True, text=True).stdout.strip()  # fmt: skip
        return out + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _run_record(r: Run) -> dict[str, Any]:
    return {
        "commit": _commit(),
        "machine": f"{platform.node()}: {platform.machine()}, {os.cpu_count()} cores, "
        f"{platform.system()} {platform.release()}, Python {platform.python_version()}",
        "seed": r.args.seed,
        "quick": r.args.quick,
        "data": list(r.args.data or []),
        "settings": r.settings.__dict__,
        "stages": r.stages,
        "notes": r.notes,
        "scenario_onset": None if r.args.data else ONSET,
        "scenarios": SCENARIOS if not r.args.data else None,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer rows and sequences (make test)")
    ap.add_argument("--data", nargs="+", help="snapshot CSV files instead of the simulator")
    ap.add_argument("--out", default=str(ROOT / "build" / "demo"))
    ap.add_argument("--report", default=str(ROOT / "build" / "report"))
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    if a.data:  # the stages run from the repository's root
        a.data = [str(Path(p).resolve()) for p in a.data]
    out = Path(a.out).resolve()
    work = out.with_name(out.name + ".partial")
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    r = Run(a, QUICK if a.quick else FULL, work)
    names = [n for n, _ in STAGES]
    total_expected = 0.0
    for i, (name, fn) in enumerate(STAGES):
        el = time.monotonic() - r.started
        print(f"[demo {i + 1}/{len(STAGES)}] {name} ({_clock(el)} so far, about "
              f"{_clock(r.left(names[i:]))} left)", file=sys.stderr, flush=True)  # fmt: skip
        t0 = time.monotonic()
        try:
            rec = fn(r)
        except (StageError, OSError, KeyboardInterrupt, Exception) as exc:
            if sys.stderr.isatty():
                sys.stderr.write("\r\033[K")
            log = r.logs / f"{name}.log"
            if not isinstance(exc, StageError | KeyboardInterrupt):  # a bug: its trace to the log
                r.logs.mkdir(parents=True, exist_ok=True)
                with log.open("a", encoding="utf-8") as lf:
                    traceback.print_exc(file=lf)
            what = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"failed: {exc}"
            print(f"make demo: stage {name} {what} (log: {log}; nothing was moved to {out})",
                  file=sys.stderr)  # fmt: skip
            return 130 if isinstance(exc, KeyboardInterrupt) else 1
        dt = time.monotonic() - t0
        if sys.stderr.isatty():
            sys.stderr.write("\r\033[K")
        r.stages.append({"stage": name, "seconds": round(dt, 1), **rec})
        total_expected += (EXPECTED_QUICK if a.quick else EXPECTED).get(name, 5)
        if total_expected >= 30:  # the first stages are too short to scale by
            r.ratio = max(0.2, (time.monotonic() - r.started) / total_expected)
        (work / "run.json").write_text(json.dumps(_run_record(r), indent=1) + "\n", "utf-8")
    for n in r.notes:
        print(f"make demo: note: {n}", file=sys.stderr)
    rep = Path(a.report).resolve()
    shutil.rmtree(rep, ignore_errors=True)
    rep.parent.mkdir(parents=True, exist_ok=True)
    (work / "report").rename(rep)
    shutil.rmtree(out, ignore_errors=True)
    work.rename(out)
    el = time.monotonic() - r.started
    print(
        f"make demo: done in {_clock(el)}: {out}/ (bundle_shipped.json, gen/, fw/, "
        f"fly_m4.txt, evaluation.json) and the report {rep}/index.html",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
