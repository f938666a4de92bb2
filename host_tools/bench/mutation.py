"""Would the tests notice? (issue 17) Small plausible bugs, one at a time,
each with the tests that should catch it: a mutation is killed when any of
them fails. Prints each outcome and the kill rate.

    python host_tools/bench/mutation.py [--only ID ...] [--out FILE.json]

Each mutation edits one file of the working tree in place and restores it
after its tests, also when interrupted (the original bytes are kept in
memory and written back in a ``finally``); run it on a clean tree. The C
mutations rebuild what ``make test-c`` builds.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PY = str(ROOT / ".venv" / "bin" / "python")
T = "tests/python/"


@dataclass(frozen=True)
class Mutation:
    id: str
    file: str
    old: str
    new: str
    tests: tuple[tuple[str, ...], ...]  # commands; killed when one exits non-zero


def pytest(*nodes: str) -> tuple[str, ...]:
    return (PY, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *nodes)


MAKE_C = ("make", "--no-print-directory", "test-c")


def golden(*tests: str) -> tuple[tuple[str, ...], ...]:
    """Build these golden tests (make: regenerating what the mutated source
    shapes) and run each: a C mutation's tests without all of test-c."""
    return (("make", "-s", "--no-print-directory", *tests), *((t,) for t in tests))


GOLDEN_EGT = golden("build/tests/test_fdi_golden_float", "build/tests/test_fdi_golden_double")
GOLDEN_RV = golden("build/tests/test_fdi_golden_rv_float", "build/tests/test_fdi_golden_rv_double")
GOLDEN_SCAN = golden("build/golden/bundle_rv_scan/test_float",
                     "build/golden/bundle_rv_scan/test_double",
                     "build/golden/bundle_rv_detect/test_float")  # fmt: skip
GOLDEN_TRACKED = golden(
    "build/golden/bundle_rv_tracked/test_float", "build/golden/bundle_rv_tracked/test_double"
)
RV_SPEC = "host_tools/src/jetfdi/methods/residual_vector/spec.py"
EMIT_RV = "codegen/src/jetfdi_codegen/emit_residual_vector.py"
MAP_SLOPES = (("make", "-s", "--no-print-directory", "build/tests/test_map_slopes"),
              ("build/tests/test_map_slopes",))  # fmt: skip
RULES = pytest(T + "test_acceptance_rules.py", T + "test_calibration.py")
SIG_C = "libfdi/src/fdi_signatures.c"
SIG_SPEC = "host_tools/src/jetfdi/methods/signatures/spec.py"
EMIT_SIG = "codegen/src/jetfdi_codegen/emit_signatures.py"
CAL = "host_tools/src/jetfdi/calibration.py"
RV_TRAIN = "host_tools/src/jetfdi/methods/residual_vector/train.py"
RV_C = "libfdi/src/fdi_residual_vector.c"
RV_MATCHED = "host_tools/src/jetfdi/methods/residual_vector/matched.py"

MUTATIONS = (
    Mutation("egt alarm at equality", "host_tools/src/jetfdi/methods/egt_models/spec.py",
             "alarms.append(bool(abs(s) > R(self.thresholds[j])))",
             "alarms.append(bool(abs(s) >= R(self.thresholds[j])))",
             (pytest(T + "test_pinned.py"),)),
    Mutation("egt window alarm at equality", "host_tools/src/jetfdi/methods/egt_models/spec.py",
             "alarms[rows[window - 1 :]] = np.abs(s) > threshold",
             "alarms[rows[window - 1 :]] = np.abs(s) >= threshold",
             (pytest(T + "test_pinned.py"),)),
    Mutation("rv alarm at equality", "host_tools/src/jetfdi/methods/residual_vector/spec.py",
             "alarm = bool(total > R(self.thresholds[0]))",
             "alarm = bool(total >= R(self.thresholds[0]))",
             (pytest(T + "test_pinned.py", T + "test_residual_vector.py"),)),
    Mutation("VALUE_LIMIT changed", "host_tools/src/jetfdi/status.py",
             "VALUE_LIMIT = 1e6", "VALUE_LIMIT = 1e7", (pytest(T + "test_pinned.py"),)),
    Mutation("span's zero guard", "host_tools/src/jetfdi/normalisation.py",
             "np.where(hi > lo, hi - lo, 1.0)", "(hi - lo)",
             (pytest(T + "test_pinned.py", T + "test_signatures.py"),)),
    Mutation("EGT plausible from 0 K", "host_tools/src/jetfdi/snapshots.py",
             '"T_lpt_K"), (100.0, 3000.0)', '"T_lpt_K"), (0.0, 3000.0)',
             (pytest(T + "test_one_source.py"),)),
    Mutation("sort_keys off", "host_tools/src/jetfdi/bundle/__init__.py",
             "return json.dumps(obj, indent=1, sort_keys=True, allow_nan=False)",
             "return json.dumps(obj, indent=1, sort_keys=False, allow_nan=False)",
             (pytest(T + "test_pinned.py"),)),
    Mutation("regime names free text", "host_tools/src/jetfdi/bundle_fields.py",
             'need(d["name"] == name, f"{at}.name"', 'need(True, f"{at}.name"',
             (pytest(T + "test_bundle.py"),)),
    Mutation("expression text unchecked", "host_tools/src/jetfdi/model.py",
             "if text is not None and text != m.expression():", "if False:",
             (pytest(T + "test_bundle.py"),)),
    Mutation("unconfirmed dropped", "host_tools/src/jetfdi/methods/signatures/spec.py",
             "            reason = 2\n", "            reason = 0\n",
             (pytest(T + "test_signatures.py"),)),
    Mutation("pairs with one severity negative", "host_tools/src/jetfdi/methods/signatures/spec.py",
             "if not (sa > R(0.0) and sc > R(0.0)):", "if not (sa > R(0.0) or sc > R(0.0)):",
             (pytest(T + "test_signatures.py"), *GOLDEN_RV)),
    Mutation("a fault's severity may be negative",
             "host_tools/src/jetfdi/methods/signatures/spec.py",
             "        if losses_only and not s > R(0.0):\n            s = R(0.0)\n",
             "        if False:\n            s = R(0.0)\n",
             (pytest(T + "test_signatures.py"),)),
    Mutation("not-a-fault rows kept", "host_tools/src/jetfdi/methods/signatures/train.py",
             "if not (explained > chance and r2 > MIN_FIT_R2):", "if False:",
             (pytest(T + "test_signatures.py"),)),
    Mutation("duplicate rows in isolation sets", "host_tools/src/jetfdi/isolation_sets.py",
             "rows, dups = without_duplicates(table.of_phase(phase))",
             "rows, dups = table.of_phase(phase), 0", (pytest(T + "test_signatures.py"),)),
    Mutation("fault rows outside the healthy range", "host_tools/src/jetfdi/isolation_sets.py",
             '        _inside_healthy(fr, healthy, f"{where}: {phase}: fault {f}")\n', "",
             (pytest(T + "test_signatures.py"),)),
    Mutation("unfitted GP candidates", "host_tools/src/jetfdi/gp/regressor.py",
             "i.structure != best.structure and math.isfinite(i.score)",
             "i.structure != best.structure", (pytest(T + "test_gp.py"),)),
    Mutation("blind bundles accepted", "host_tools/src/jetfdi/methods/egt_models/spec.py",
             "FAULT_EGT_K = 50.0", "FAULT_EGT_K = 1e40", (pytest(T + "test_selftest.py"),)),
    Mutation("ignored options", "host_tools/src/jetfdi/cli/train.py",
             "    _check_method_options(args)\n", "", (pytest(T + "test_cli_input.py"),)),
    Mutation("9-digit float literals", "codegen/src/jetfdi_codegen/c_expr.py",
             'return f"FDI_K({_c_float(np.float32(v))}f, {_c_float(v)})"',
             'return f"FDI_K({float(v):.9g}f, {float(v):.9g})"', (pytest(T + "test_pinned.py"),)),
    Mutation("C: state key unchecked", "libfdi/src/fdi.c",
             "(state->model != (uint32_t)FDI_MODEL_HASH32)", "(false)", GOLDEN_EGT),
    Mutation("C: implausible values accepted", "libfdi/src/fdi.c",
             "bool plausible = (x >= fdi_plausible[k][0]) && (x <= fdi_plausible[k][1]);",
             "bool plausible = (x == x);", GOLDEN_EGT),
    Mutation("C: unknown latched", "libfdi/src/fdi_signatures.c",
             "return ps->signatures.unknown == 0u;",
             "return ps->signatures.unknown != (uint8_t)FDI_SENSOR_BIAS;", GOLDEN_RV),
    Mutation("C: pairs with one severity negative", "libfdi/src/fdi_signatures.c",
             "if ((sa > (fdi_real)0) && (sc > (fdi_real)0)) {",
             "if ((sa > (fdi_real)0) || (sc > (fdi_real)0)) {", GOLDEN_RV),
    Mutation("C: egt alarm at equality", "libfdi/src/fdi_egt_models.c",
             "(FDI_ABS(result->statistic[v]) > dm->threshold[v]) ? 1u : 0u;",
             "(FDI_ABS(result->statistic[v]) >= dm->threshold[v]) ? 1u : 0u;", GOLDEN_EGT),
    Mutation("C: ring written at the wrong slot", "libfdi/src/fdi_egt_models.c",
             "ds->ring[v][ds->head[v]] = p->z[v];",
             "ds->ring[v][(ds->head[v] + 1u) % w] = p->z[v];", GOLDEN_EGT),
    # ---- issue 27: the signatures walk's alternatives and floors (C), the spec's
    # "unconfirmed" and re-arm, the emitted constants the golden rows exercise
    Mutation("C: sensor-bias fits never compared", SIG_C,
             "if (!any || (r < best)) {", "if (!any) {", GOLDEN_RV),
    Mutation("C: the worse bias kept", SIG_C,
             "if (!any || (r < best)) {", "if (!any || (r > best)) {", GOLDEN_RV),
    Mutation("C: an alternative's gain without the confirm floor", SIG_C,
             "(sg->confirm_floor + (sg->alternative_share[best] * (w * energy)))",
             "(sg->alternative_share[best] * (w * energy))", GOLDEN_RV),
    Mutation("C: unexplained without its floor", SIG_C,
             "(sg->unknown_floor + (sg->unknown_share[best] * (w * energy)))",
             "(sg->unknown_share[best] * (w * energy))", GOLDEN_RV),
    Mutation("C: unconfirmed on the window's energy alone", SIG_C,
             "if ((w * (energy - best_r)) < sg->confirm_floor) {",
             "if ((w * energy) < sg->confirm_floor) {", GOLDEN_RV),
    Mutation("C: two faults reported as a bias", SIG_C,
             "*kind = (uint8_t)FDI_TWO_FAULTS;", "*kind = (uint8_t)FDI_SENSOR_BIAS;", GOLDEN_RV),
    Mutation("C: a bias's severity held to losses", SIG_C,
             "if (losses_only && !(sf > (fdi_real)0)) {", "if (!(sf > (fdi_real)0)) {",
             GOLDEN_RV),
    Mutation("C: an unknown's sums kept for the next window", SIG_C,
             "if (ss->unknown != 0u) { /* re-armed",
             "if (ss->unknown == (uint8_t)FDI_UNCONFIRMED) { /* re-armed", GOLDEN_RV),
    Mutation("C: a re-armed window opens without an alarm", "libfdi/src/fdi.c",
             "collecting = alarm || (ps->collected != 0u);", "collecting = true;", GOLDEN_RV),
    Mutation("spec: unconfirmed against the unknown floor", SIG_SPEC,
             "if w * (energy - rs[best]) < self.confirm:",
             "if w * (energy - rs[best]) < self.floor:",
             (pytest(T + "test_signatures.py"), *GOLDEN_RV)),
    Mutation("spec: an unknown latched", "host_tools/src/jetfdi/status.py",
             "return self.unknown is None", 'return self.unknown != "unconfirmed"',
             (pytest(T + "test_rearm.py"),)),
    Mutation("spec: a re-armed window opens without an alarm",
             "host_tools/src/jetfdi/detector/__init__.py",
             "and (d.alarm or (iso.collected > 0 if rearmed else state.detected))",
             "and (d.alarm or iso.collected > 0 or state.detected)",
             (pytest(T + "test_rearm.py"),)),
    Mutation("emitted confirm floor is the unknown floor", EMIT_SIG,
             'f"    .confirm_floor = {literal(p.confirm_floor)},",',
             'f"    .confirm_floor = {literal(p.unknown_floor)},",', GOLDEN_RV),
    Mutation("emitted unknown floor is the confirm floor", EMIT_SIG,
             'f"    .unknown_floor = {literal(p.unknown_floor)},",',
             'f"    .unknown_floor = {literal(p.confirm_floor)},",', GOLDEN_RV),
    Mutation("emitted alternative shares are the unknown ones", EMIT_SIG,
             'f"{at}_alternative_share", _shares(p, p.alternative_share),',
             'f"{at}_alternative_share", _shares(p, p.unknown_share),', GOLDEN_RV),
    Mutation("emitted unknown shares all 1", EMIT_SIG,
             'f"{at}_unknown_share", _shares(p, p.unknown_share),',
             'f"{at}_unknown_share", _shares(p, ()),', GOLDEN_RV),
    Mutation("emitted input biases dropped", EMIT_SIG,
             "    bias = [c for s in p.input_biases for row in s.coef for c in row]\n    if bias:",
             "    bias: list[float] = []\n    if bias:", GOLDEN_RV),
    # ---- issue 29: the tracker (spec, codegen, C) and a persistent bias named
    Mutation("C: an alarming snapshot moves the baseline", RV_C,
             "if (learning || (p->alarm == 0u)) {", "if (learning || (p->alarm <= 1u)) {",
             GOLDEN_TRACKED),
    Mutation("C: the running mean over the whole learning", RV_C,
             "g = (fdi_real)1 / (fdi_real)t->learnt;", "g = (fdi_real)1 / (fdi_real)rm->learn;",
             GOLDEN_TRACKED),
    Mutation("C: a relearn forgets the first baseline", RV_C,
             "    ps->residual_vector.tracked.learnt = 0u;\n",
             "    ps->residual_vector.tracked.learnt = 0u;\n"
             "    ps->residual_vector.tracked.started = 0u;\n",
             GOLDEN_TRACKED),
    Mutation("C: a glitch named as a sensor", SIG_C,
             "(energy >= (FDI_SIG_PERSISTENCE * m[sums - 1u]))",
             "(energy >= ((fdi_real)0 * m[sums - 1u]))", GOLDEN_TRACKED),
    Mutation("C: the named bias's size not in %", SIG_C,
             "ss->severity = alt_s * (fdi_real)100;", "ss->severity = alt_s;", GOLDEN_TRACKED),
    Mutation("spec: an alarming snapshot moves the baseline", RV_SPEC,
             "            if d.alarm:\n                return",
             "            if False:\n                return",
             GOLDEN_TRACKED),
    Mutation("spec: any bias named", SIG_SPEC,
             "SENSOR_PERSISTENCE = 0.25", "SENSOR_PERSISTENCE = 0.0",
             (pytest(T + "test_signatures.py"),)),
    # ---- issue 29: the fleet's flights (either phase) and its calibration
    Mutation("either phase: a flight alarms when both snapshots do",
             "host_tools/src/jetfdi/fleet_evaluation.py",
             "alarm = np.logical_or.reduce([v.alarm for _, v, _ in seen])",
             "alarm = np.logical_and.reduce([v.alarm for _, v, _ in seen])",
             (pytest(T + "test_fleet.py", "-k", "either_phase"),)),
    Mutation("fleet calibration: a fault's flights taken as healthy",
             "host_tools/src/jetfdi/fleet_calibration.py",
             "healthy = v.judged & ((onset_at[:, None] < 0) | (fl < onset_at[:, None]))",
             "healthy = v.judged", (pytest(T + "test_fleet.py", "-k", "retune_fleet"),)),
    # ---- issue 29: a sensor declared failed (spec, codegen, C)
    Mutation("C: a failed sensor's column not taken off", RV_C,
             "        fdi_off_column(rg->whitening, ns, out - 1u, u);\n",
             "", GOLDEN_TRACKED),
    Mutation("C: a failed sensor judged at the full threshold", RV_C,
             "(out != 0u) ? rm->out_threshold[out - 1u] : rm->threshold",
             "rm->threshold", GOLDEN_TRACKED),
    Mutation("C: the signatures keep a failed sensor's column", SIG_C,
             "                fdi_off_column(rm->regimes[k].whitening, ns, out - 1u, v);\n",
             "", GOLDEN_TRACKED),
    Mutation("spec: a failed sensor's column not taken off", RV_SPEC,
             "        u = self.projected(u, k)  # bounded again, as libfdi tests it\n",
             "", (pytest(T + "test_fleet.py"),)),
    Mutation("emitted out thresholds dropped", EMIT_RV,
             "    outs = p.tracker.out_thresholds if p.tracker is not None else ()\n    if outs:",
             "    outs = ()\n    if outs:", GOLDEN_TRACKED),
    Mutation("emitted tracker gain is 1 / learn", EMIT_RV,
             'f"    .gain = {literal(p.tracker.gain)},",',
             'f"    .gain = {literal(1.0 / p.tracker.learn)},",', GOLDEN_TRACKED),
    # ---- issue 29: the matched test beside the scan (spec, fleet judge, calibration, C)
    Mutation("spec: the matched test judged while the phase is busy", RV_SPEC,
             "if self.matched is not None and S_m is not None and not (alarm or busy):",
             "if self.matched is not None and S_m is not None and not alarm:",
             (pytest(T + "test_matched.py"),)),
    Mutation("spec: a gain counted as a loss", RV_MATCHED,
             "        if acc > best:\n            best = acc\n",
             "        if abs(acc) > best:\n            best = abs(acc)\n",
             (pytest(T + "test_matched.py"),)),
    Mutation("fleet judge: the matched test judged while busy",
             "host_tools/src/jetfdi/fleet_evaluation.py",
             "m_judged = judged & (count >= mw - 1) & ~alarm & ~(busy & (sigs is not None))",
             "m_judged = judged & (count >= mw - 1) & ~alarm", (pytest(T + "test_fleet.py"),)),
    Mutation("retune: the scan keeps the whole budget beside the matched test", RV_TRAIN,
             "scan_budget = matched.budget_share(budget, 1.0 - matched.SHARE) if shared else b"
             "udget",
             "scan_budget = budget", (pytest(T + "test_matched.py", "-k", "budget"),)),
    Mutation("C: the matched test judged while busy", RV_C,
             "(tracked && (out == 0u) && (rm->n_matched != 0u) && (d->busy == 0u))",
             "(tracked && (out == 0u) && (rm->n_matched != 0u))", GOLDEN_TRACKED),
    Mutation("C: the matched test at the scan's threshold", RV_C,
             "if (matched > rm->matched_threshold) {", "if (matched > rm->threshold) {",
             GOLDEN_TRACKED),
    Mutation("C: the matched test's sum one snapshot short", RV_C,
             "(mw > 1u) ? sm : p->u);", "(mw > 1u) ? p->u : sm);", GOLDEN_TRACKED),
    Mutation("emitted matched directions of the first regime only", EMIT_RV,
             'f"{at}_matched", list(m.directions[k]),', 'f"{at}_matched", list(m.directions[0]),',
             GOLDEN_TRACKED),
    # ---- the calibration's tail and its window-1 cap
    Mutation("tail extrapolated from the whole sample", CAL,
             "t_fit = u + beta * math.log(frac / per_flight)",
             "t_fit = u + beta * math.log(1.0 / per_flight)", (RULES,)),
    Mutation("tail's scale not an excess", CAL,
             "beta = max(float(np.mean(a[:k] - u)), THRESHOLD_FLOOR_K)",
             "beta = max(float(np.mean(a[:k])), THRESHOLD_FLOOR_K)", (RULES,)),
    Mutation("window threshold capped at 2", CAL,
             'or win.method != "order-statistic" or win.value > 1):',
             'or win.method != "order-statistic" or win.value > 2):', (RULES,)),
    Mutation("a tail-fitted window threshold trusted", CAL,
             'or win.method != "order-statistic" or win.value > 1):',
             "or win.value > 1):", (RULES,)),
    # ---- the signature fit's metrics (signatures/train.py)
    Mutation("signature fit's explained energy is the total",
             "host_tools/src/jetfdi/methods/signatures/train.py",
             "return A, (1.0 - res / tot) if tot > 0 else 0.0, tot - res",
             "return A, (1.0 - res / tot) if tot > 0 else 0.0, tot", (RULES,)),
    Mutation("signature fit's residual unwhitened",
             "host_tools/src/jetfdi/methods/signatures/train.py",
             "res += float(np.sum((u - (D[q] @ A.T) @ Lr.T) ** 2))",
             "res += float(np.sum((e[q] - D[q] @ A.T) ** 2))", (RULES,)),
    # ---- residual_vector's reference selection and regime split
    Mutation("a split taken for a fifth less error", RV_TRAIN,
             "SPLIT_GAIN = 0.25", "SPLIT_GAIN = 0.2", (RULES,)),
    Mutation("a split taken for more error", RV_TRAIN,
             "if r.score < best.score * (1.0 - SPLIT_GAIN):",
             "if r.score < best.score * (1.0 + SPLIT_GAIN):", (RULES,)),
    Mutation("the low end cut for 40 % less error", RV_TRAIN,
             "LOW_END_GAIN = 0.5", "LOW_END_GAIN = 0.4", (RULES,)),
    Mutation("a worse low-end cut replaces a better", RV_TRAIN,
             "and r.score < best.score:", "or r.score < best.score:", (RULES,)),
    # ---- libengine's map tables on non-uniform grids
    Mutation("map slope weights by own spacing", "libengine/src/map_table.cpp",
             "return (s0 * h1 + s1 * h0) / (h0 + h1);", "return (s0 * h0 + s1 * h1) / (h0 + h1);",
             MAP_SLOPES),
    Mutation("map end slope over the first cell", "libengine/src/map_table.cpp",
             "if (k == n - 1) return (f[n - 1] - f[n - 2]) / (x[n - 1] - x[n - 2]);",
             "if (k == n - 1) return (f[n - 1] - f[n - 2]) / (x[1] - x[0]);", MAP_SLOPES),
    # ---- libfdi's residual_vector and the state and input checks
    Mutation("C: scan divides by k + 1", RV_C,
             "stat = total / (fdi_real)k;", "stat = total / (fdi_real)(k + 1u);", GOLDEN_SCAN),
    Mutation("C: window sum takes the slot being replaced", RV_C,
             "for (i = head + 1u; i < w; ++i) {", "for (i = head; i < w; ++i) {", GOLDEN_RV),
    Mutation("C: whitened residual not bounded", RV_C,
             "ok = fdi_bounded(acc, FDI_VALUE_LIMIT);", "ok = fdi_finite(acc);", GOLDEN_RV),
    Mutation("C: unreachable scan ring values accepted", RV_C,
             "ok = ok && fdi_bounded(rs->ring[r][c], FDI_VALUE_LIMIT);",
             "ok = ok && fdi_finite(rs->ring[r][c]);", GOLDEN_SCAN),
    Mutation("C: the scan's first ring test passes near-limit rings", RV_C,
             "if (!(held_sq <= (FDI_VALUE_LIMIT * FDI_VALUE_LIMIT)) &&",
             "if (!(held_sq <= FDI_K(1e30f, 1e30)) &&", GOLDEN_SCAN),
    Mutation("C: the scan's ring squares not summed", RV_C,
             "            held_sq += h * h;\n", "", GOLDEN_SCAN),
    Mutation("C: a due window takes another snapshot", "libfdi/src/fdi.c",
             "(window != 0u) && (ps->collected < window)) {", "(window != 0u)) {", GOLDEN_RV),
    Mutation("C: fdi_isolate walks unreachable sums", "libfdi/src/fdi.c",
             "if (due && !iso->finite(pm, ps)) {", "if (false) {", GOLDEN_RV),
    Mutation("C: a settled window due again, a re-armed one never", "libfdi/src/fdi.c",
             "((ps->isolated == 0u) || !iso->settled(pm, ps));",
             "((ps->isolated == 0u) || iso->settled(pm, ps));", GOLDEN_RV),
    Mutation("C: a full settled window's count refused", "libfdi/src/fdi.c",
             "fdi_flag(ps->collected > window) |", "fdi_flag(ps->collected >= window) |",
             GOLDEN_EGT),
    Mutation("C: EGT plausible from 0 K", "libfdi/src/fdi.c",
             "{FDI_K(100.0f, 100.0), FDI_K(3000.0f, 3000.0)},             /* T_lpt_K */",
             "{FDI_K(0.0f, 0.0), FDI_K(3000.0f, 3000.0)},             /* T_lpt_K */", GOLDEN_EGT),
    Mutation("C: tree window sums only finite", "libfdi/src/fdi_fault_tree.c",
             "bad |= fdi_flag(!fdi_bounded(ps->fault_tree.sums[k], limit));",
             "bad |= fdi_flag(!fdi_bounded(ps->fault_tree.sums[k], limit * FDI_K(1e30f, 1e30)));",
             GOLDEN_EGT),
)  # fmt: skip


def run(m: Mutation) -> tuple[str, float]:
    """'killed', 'survived' or 'not applied', and the seconds it took."""
    path = ROOT / m.file
    original = path.read_bytes()
    text = original.decode()
    if text.count(m.old) != 1:
        return "not applied", 0.0
    t0 = time.monotonic()
    try:
        path.write_text(text.replace(m.old, m.new))
        for cmd in m.tests:
            r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False)
            if r.returncode != 0:
                return "killed", time.monotonic() - t0
        return "survived", time.monotonic() - t0
    finally:
        path.write_bytes(original)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="mutation ids to run")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    todo = [m for m in MUTATIONS if args.only is None or m.id in args.only]
    results = {}
    for k, m in enumerate(todo, 1):
        outcome, secs = run(m)
        results[m.id] = outcome
        print(f"[mutation {k}/{len(todo)}] {m.id}: {outcome} ({secs:.0f} s)", file=sys.stderr)
    applied = [o for o in results.values() if o != "not applied"]
    killed = sum(o == "killed" for o in applied)
    rate = killed / len(applied) if applied else 0.0
    print(f"killed {killed} of {len(applied)} mutations ({rate:.0%})")
    for mid, o in results.items():
        if o != "killed":
            print(f"  {o}: {mid}")
    if args.out:
        from jetfdi.outputs import atomic_write_text

        text = json.dumps({"killed": killed, "applied": len(applied), "results": results}, indent=1)
        atomic_write_text(args.out, text + "\n")
    if len(applied) < len(results):  # the source moved on: the check itself has rotted
        sys.exit("mutation: some mutations no longer apply; update their text in this file")


if __name__ == "__main__":
    main()
