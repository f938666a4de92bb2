"""A fleet judged at scale (issue 29): a tracked bundle over a simulated
fleet (libengine's engine_fleet defaults, flown inside the Dask workers),
with 1 and then 2 local workers: engine-flights judged per second, the
speed-up, each worker's peak memory (flat in fleet size: a worker holds one
partition), and ProDiMES's figures of the largest run.

    python host_tools/bench/fleet_scale.py --bundle B --engines 10000 --flights 500

The bundle must be tracked (jetfdi retune --tracker); without --bundle the
make demo bundle is retuned with the default tracker into the output
directory first."""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]


def _tracked(out: Path) -> Path:
    src = ROOT / "build" / "demo" / "bundle.json"
    if not src.exists():
        sys.exit(f"{src}: run make demo first, or give --bundle (a tracked bundle)")
    dst = out / "fleet_bundle.json"
    subprocess.run([str(ROOT / ".venv" / "bin" / "jetfdi"), "retune", "--bundle", str(src),
                    "--keep-constants", "--calibration", "simulator", "--sensor-noise", "default",
                    "--tracker", "--out", str(dst)], check=True)  # fmt: skip
    return dst


def tracked_bench(
    doc: str, engines: int, flights: int | None, more: Callable[[argparse.ArgumentParser], None]
) -> tuple[argparse.Namespace, Path, Any]:
    """A fleet bench's command line (--bundle, --engines, --flights when it
    has them, --seed, --out, then its own ``more``), its output directory
    made, and the tracked bundle loaded (without --bundle: make demo's,
    retuned there by ``_tracked``): what every fleet bench starts with."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--bundle")
    ap.add_argument("--engines", type=int, default=engines)
    if flights is not None:
        ap.add_argument("--flights", type=int, default=flights)
    more(ap)
    ap.add_argument("--seed", type=int, default=29)
    ap.add_argument("--out", default=str(ROOT / "build" / "bench"))
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    from jetfdi.detector import selftest

    return a, out, selftest.load(a.bundle or _tracked(out))


def engine_arg(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--engine", default="reference", help="libengine's model the fleet flies")


def main() -> None:
    a, out, b = tracked_bench(
        __doc__, 10000, 500,
        lambda ap: ap.add_argument("--scaling-engines", type=int, default=200,
                                   help="the fleet timed with 1 and with 2 workers"),
    )  # fmt: skip
    from jetfdi.fleet_scale import evaluate_fleet, simulated_sources
    from jetfdi.report import fleet_text

    runs = []
    for engines, workers in ((a.scaling_engines, 1), (a.scaling_engines, 2), (a.engines, 2)):
        t0 = time.perf_counter()
        src = simulated_sources("reference", engines, a.flights, a.seed)
        fleet = evaluate_fleet(b, src, None, workers)
        dt = time.perf_counter() - t0
        rate = engines * a.flights / dt
        # the largest worker so far (a maximum over every run until now): flat in fleet
        # size when the largest fleet's run leaves it where the small ones did
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        runs.append({"engines": engines, "flights": a.flights, "workers": workers,
                     "seconds": dt, "engine_flights_per_s": rate,
                     "peak_worker_rss_kib_so_far": peak})  # fmt: skip
        print(f"[fleet bench] {engines} engines x {a.flights} flights, {workers} worker(s): "
              f"{dt:.1f} s, {rate:.0f} engine-flights/s, largest worker so far "
              f"{peak / 1024:.0f} MiB", file=sys.stderr)  # fmt: skip
    speedup = runs[1]["engine_flights_per_s"] / runs[0]["engine_flights_per_s"]
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    report = {"runs": runs, "speedup_1_to_2": speedup, "peak_worker_rss_kib": peak_kib,
              "fleet": fleet}  # fmt: skip
    (out / "fleet_scale.json").write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
    print(f"speed-up 1 -> 2 workers: {speedup:.2f}x; largest worker {peak_kib / 1024:.0f} MiB")
    for line in fleet_text(fleet):
        print(line)


if __name__ == "__main__":
    main()
