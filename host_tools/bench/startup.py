"""Start-up time of the command line (issue 25): ``jetfdi --help``,
``jetfdi codegen`` of the residual_vector fixture and ``jetfdi evaluate`` of
it on a small file, each as a whole process, beside ``python -c "import
numpy"`` on the same machine; medians of ``--runs`` runs each, and the
ratios. The target: ``jetfdi --help`` at most 4x numpy's import.

    .venv/bin/python host_tools/bench/startup.py [--runs 7] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "data" / "bundle_rv_small.json"
ENGINE_SIM = ROOT / "build" / "bin" / "engine_sim"


def _median_s(cmd: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    py = sys.executable
    jetfdi = [py, "-m", "jetfdi.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        rows = Path(tmp) / "rows.csv"
        with rows.open("w") as f:
            gen = [str(ENGINE_SIM), "generate", "--phase", "takeoff", "--n", "40", "--seed", "3"]
            subprocess.run(gen, stdout=f, check=True)
        cases = {
            "python -c 'import numpy'": [py, "-c", "import numpy"],
            "jetfdi --help": [*jetfdi, "--help"],
            "jetfdi codegen (rv fixture)": [
                *jetfdi,
                "codegen",
                "--bundle",
                str(FIXTURE),
                "--out-dir",
                str(Path(tmp) / "gen"),
            ],
            "jetfdi evaluate (rv fixture, 40 rows)": [
                *jetfdi,
                "evaluate",
                "--bundle",
                str(FIXTURE),
                "--data",
                str(rows),
            ],
        }
        out = {}
        for name, cmd in cases.items():
            print(f"timing {name} ({args.runs} runs)...", file=sys.stderr)
            out[name] = _median_s(cmd, args.runs)
    base = out["python -c 'import numpy'"]
    print(f"{'command':40s} {'median s':>9s} {'x numpy':>8s}")
    for name, t in out.items():
        print(f"{name:40s} {t:9.3f} {t / base:8.2f}")
    if args.json:
        args.json.write_text(json.dumps({"median_s": out, "runs": args.runs}, indent=1) + "\n")
    return 0 if out["jetfdi --help"] <= 4 * base else 1


if __name__ == "__main__":
    sys.exit(main())
