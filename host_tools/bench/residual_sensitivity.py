"""How each detector of a bundle sees each fault: the residual's standard
deviation on healthy flights with sensor noise, and its mean shift for a
fault of given severity (noise-free, same operating points), at take-off.

    python residual_sensitivity.py [--bundle build/demo/bundle.json] [--severity 3]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from jetfdi.engine import Engine
from jetfdi.evaluation import GPDetector, _residuals
from jetfdi.snapshots import FAULTS


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bundle", default="build/demo/bundle.json")
    ap.add_argument("--phase", default="takeoff")
    ap.add_argument("--severity", type=float, default=3.0)
    ap.add_argument("--n", type=int, default=3000)
    args = ap.parse_args()
    with open(args.bundle) as fh:
        b = json.load(fh)
    eng = Engine()
    dets: list[GPDetector | str] = []
    for v in ("external", "internal"):
        d = GPDetector.from_bundle(b, args.phase, v)
        if d is not None:
            dets.append(d)
    dets.append("oracle")
    noisy = eng.generate(args.phase, args.n, seed=5, noise=True)
    clean = eng.generate(args.phase, args.n, seed=5, noise=False)
    print(
        f"| fault ({args.severity:g} %) | detector | healthy noisy residual sd (K) "
        "| fault shift of the residual (K) | shift / sd |"
    )
    print("| --- | --- | --- | --- | --- |")
    for f in FAULTS[1:]:
        faulty = eng.generate(
            args.phase, args.n, seed=5, noise=False, fault=f, severity_pct=args.severity, onset=0
        )
        for d in dets:
            sd = float(np.nanstd(_residuals(d, eng, noisy)))
            shift = float(np.nanmean(_residuals(d, eng, faulty) - _residuals(d, eng, clean)))
            name = d if isinstance(d, str) else d.name
            print(f"| {f} | {name} | {sd:.2f} | {shift:+.2f} | {shift / sd:+.2f} |")


if __name__ == "__main__":
    main()
