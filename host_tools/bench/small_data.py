"""Small data sets from either engine model, trained with no options, then
judged on fresh healthy and faulty simulated flights of the same engine as
they ship: the false-alarm rate each bundle states (expected and its 90 %
bound) beside the one measured, how many flights fall outside its envelope,
and the smallest HT_eff / LT_eff loss its combined detector finds.

    python small_data.py [--rows 40 100] [--engines reference regional] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from jetfdi.studies import min_detectable_pct

ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "build" / "bin" / "engine_sim"
JETFDI = ROOT / ".venv" / "bin" / "jetfdi"


def run(*args: str, out: Path | None = None) -> str:
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, check=False)
    if p.returncode != 0:
        sys.exit(f"{' '.join(map(str, args))}: {p.stderr.strip().splitlines()[-1]}")
    if out is not None:
        out.write_text(p.stdout)
    return p.stdout + p.stderr


def per100(p: float) -> str:
    return f"{100 * (1 - (1 - p) ** 100):.2g} %"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, nargs="+", default=[40, 100])
    ap.add_argument("--engines", nargs="+", default=["reference", "regional"])
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    d = Path(args.out or tempfile.mkdtemp(prefix="small_data."))
    d.mkdir(parents=True, exist_ok=True)
    print(
        "| engine | rows per phase | phase | detector | expected / 100 flights | 90 % bound "
        "| measured (2,000 sequences) | flights not judged | HT_eff / LT_eff at 70 % |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for engine in args.engines:
        for n in args.rows:
            files = []
            for k, phase in enumerate(("takeoff", "cruise")):
                f = d / f"{engine}_{n}_{phase}.csv"
                run(SIM, "generate", "--engine", engine, "--phase", phase, "--n", n,
                    "--seed", 100 + k, "--noise", "none", out=f)  # fmt: skip
                files.append(f)
            b = d / f"{engine}_{n}.json"
            run(JETFDI, "train", "--data", *files, "--out", b)
            rep = d / f"{engine}_{n}_eval.json"
            run(JETFDI, "evaluate", "--bundle", b, "--simulate", "--engine", engine,
                "--fault", "HT_eff", "--fault", "LT_eff", "--sequences", 100,
                "--healthy-sequences", 2000,
                "--no-oracle", "--out", rep)  # fmt: skip
            bundle = json.loads(b.read_text())
            sim = json.loads(rep.read_text())["simulated"]
            for ph in bundle["phases"]:
                res = sim["phases"][ph["phase"]]
                st = res["statuses"]
                total = sum(st.values())
                lost = (total - st.get("ok", 0)) / total if total else 0.0
                for v in ph["variants"]:
                    fits = [rm["scale_fit"] for rm in v["regimes"]]
                    exp = max(f["expected_per_flight"] for f in fits)
                    up = max(f["upper_per_flight"] for f in fits)
                    m = res["detectors"][v["variant"]]
                    print(
                        f"| {engine} | {n} | {ph['phase']} | {v['variant']} "
                        f"| {per100(exp)} | {per100(up)} "
                        f"| {m['false_alarm_rate']:.1%} | {lost:.1%} | |"
                    )
                c = res["detectors"]["combined"]
                sev = [
                    min_detectable_pct(res["faults"][f], "combined") for f in ("HT_eff", "LT_eff")
                ]
                txt = " / ".join("\u2013" if s is None else f"{s:g} %" for s in sev)
                budget = bundle["calibration"]["false_alarm_rate"]
                print(
                    f"| {engine} | {n} | {ph['phase']} | combined | {budget:.0%} | "
                    f"| {c['false_alarm_rate']:.1%} | {lost:.1%} | {txt} |"
                )


if __name__ == "__main__":
    main()
