"""The isolation baselines on a fleet (issue 29): libengine's fleet with a
component fault of 2-5 % on every engine (scatter, deterioration and the
default noise as ever), the tracked monitor's first isolation beside an
MLP's, a random forest's and WLS gas path analysis's on the same detected
windows (``jetfdi.fleet_baselines``).

    python host_tools/bench/fleet_baselines.py --bundle B --engines 600

Without --bundle the make demo bundle is retuned with the default tracker
into the output directory first (as fleet_scale.py does)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fleet_scale import engine_arg, tracked_bench  # the same tracked bundle


def main() -> None:
    a, out, b = tracked_bench(__doc__, 600, 200, engine_arg)
    from jetfdi.engine import Engine
    from jetfdi.fleet_baselines import compare, text

    rows = Engine(a.engine).fleet(0, a.engines, a.flights, a.seed, True, fault_share=1.0,
                                  sensor_fault_share=0.0, first_onset=80,
                                  severity_min_pct=2.0, severity_max_pct=5.0)  # fmt: skip
    r = compare(b, rows, a.flights)
    print(text(r))
    (out / "fleet_baselines.json").write_text(json.dumps(r, indent=1) + "\n")


if __name__ == "__main__":
    main()
