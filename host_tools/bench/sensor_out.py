"""With any one sensor declared failed (issue 29): per tracked phase, per
case (every sensor, then each watched sensor failed) and per component
fault, the least severity the monitor finds in 95 % of the engines within 5
flights, through the fleet judge on libengine's healthy fleet with the fault
from the simulator, against the oracle's (told the fault's direction and
onset, the sensors left, the same false positive rate): ``jetfdi.detectability``.

    python host_tools/bench/sensor_out.py --bundle B --engines 200

Without --bundle the make demo bundle is retuned with the default tracker
into the output directory first (as fleet_scale.py does)."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fleet_scale import engine_arg, tracked_bench  # the same tracked bundle


def main() -> None:
    a, out, b = tracked_bench(__doc__, 200, None, engine_arg)
    from jetfdi.detectability import study, text

    t0 = time.perf_counter()
    runs = [study(b, p.phase, a.engine, a.engines, a.seed) for p in b.phases]
    for r in runs:
        print(text(r))
    worst = max(r["worst_ratio"] for r in runs)
    failed = max(
        (c["ratio"] for r in runs for k, rows in r["cases"].items() if k != "none"
         for c in rows.values() if c["ratio"] is not None),
        default=0.0,
    )  # fmt: skip
    print(f"sensor out: worst ours / oracle {failed:.2f}x with one sensor failed "
          f"({worst:.2f}x over every case); {time.perf_counter() - t0:.0f} s")  # fmt: skip
    (out / "sensor_out.json").write_text(json.dumps(runs, indent=1) + "\n")


if __name__ == "__main__":
    main()
