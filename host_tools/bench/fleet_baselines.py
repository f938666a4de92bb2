"""The isolation baselines on a fleet (issue 29): libengine's fleet with a
component fault of 2-5 % on every engine (scatter, deterioration and the
default noise as ever), the tracked monitor's first isolation beside an
MLP's, a random forest's and WLS gas path analysis's on the same detected
windows (``jetfdi.fleet_baselines``).

    python host_tools/bench/fleet_baselines.py --bundle B --engines 600

Without --bundle the make demo bundle is retuned with the default tracker
into the output directory first (as fleet_scale.py does)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fleet_scale import ROOT, _tracked  # the same tracked bundle


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bundle")
    ap.add_argument("--engine", default="reference", help="libengine's model the fleet flies")
    ap.add_argument("--engines", type=int, default=600)
    ap.add_argument("--flights", type=int, default=200)
    ap.add_argument("--seed", type=int, default=29)
    ap.add_argument("--out", default=str(ROOT / "build" / "bench"))
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    from jetfdi.detector import selftest
    from jetfdi.engine import Engine
    from jetfdi.fleet_baselines import compare, text

    b = selftest.load(a.bundle or _tracked(out))
    rows = Engine(a.engine).fleet(0, a.engines, a.flights, a.seed, True, fault_share=1.0,
                                  sensor_fault_share=0.0, first_onset=80,
                                  severity_min_pct=2.0, severity_max_pct=5.0)  # fmt: skip
    r = compare(b, rows, a.flights)
    print(text(r))
    (out / "fleet_baselines.json").write_text(json.dumps(r, indent=1) + "\n")


if __name__ == "__main__":
    main()
