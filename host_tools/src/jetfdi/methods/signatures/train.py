"""Training isolation method ``signatures`` (issue 16): per phase and fault
the change of the phase's ``residual_vector`` residuals per % of severity,
linear in the operating point, fitted where the decision judges it (in the
whitened residual space), with the "unknown" bound and the ambiguity groups
(``jetfdi.methods.signatures.spec`` is the decision).

The fault rows are the simulator's responses (each fault at 0.5-10 %, at
random operating points: ``isolation_sets.simulated_responses``) or the
fault-labelled rows of the user's files, with the severity each row
carries. A row's relative residual e comes from the detector's own step 4;
the signature A_f minimises sum over rows of |L_k (e - s A_f [1, x_n])|^2
(L_k the whitening of the row's regime, s its severity): one linear solve
per fault.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import seeds
from jetfdi.bundle import DetectionPart, FaultSignature, PhaseSignatures, ResidualVectorDetection
from jetfdi.calibration import chi2_quantile
from jetfdi.detector import PhaseDetector
from jetfdi.isolation_sets import (
    IsolationError,
    TrainingSets,
    missing_faults,
    simulated_responses,
    table_sets,
)
from jetfdi.methods.residual_vector.spec import ResidualVectorSpec, unpack
from jetfdi.methods.signatures.part import FIELD_NAMES as BIAS_FIELDS
from jetfdi.methods.signatures.spec import SignaturesSpec
from jetfdi.normalisation import span
from jetfdi.regimes import regime_index
from jetfdi.snapshots import OPERATING_CONDITIONS, PHASES, SnapshotTable
from jetfdi.train_config import IsolationConfig, RetuneConfig

Array = npt.NDArray[np.float64]
RIDGE = 1e-12  # relative to the normal matrix's mean diagonal: a solve, never a prior
# A fault whose whitened signature is this parallel to another's (|cos|) is
# named with it: at the data's noise no window tells them apart.
PARALLEL = 0.995
# "unknown" (signatures/spec.py): the best fault's unexplained energy
# W r beyond a floor, the chi-square quantile of the noise a window mean
# keeps (sensors - 1 degrees, 1 - FLOOR_ALPHA), plus a share of W |u_bar|^2:
# UNKNOWN_FACTOR times the largest that the true fault leaves above the
# floor in a window at operating points its signature did not see
# (severities from MIN_CAL_PCT on; FOLDS).
FLOOR_ALPHA = 1e-2
UNKNOWN_FACTOR = 1.2
MIN_CAL_PCT = 1.0
MIN_SHARE = 0.02
# The alternatives (a sensor bias, two faults): beyond the noise one more
# degree explains (the confirm floor, chi-square 1 degree at 1 - FLOOR_ALPHA
# over the faults), UNKNOWN_FACTOR times the largest share an alternative
# gains on a held-out window of one fault, at least MIN_ALT_SHARE.
MIN_ALT_SHARE = 1e-3
# A fault's rows whose signature explains no more whitened energy than
# healthy rows would by chance (the 1 - NOT_A_FAULT_ALPHA quantile of
# chi-square with as many degrees as coefficients) are not a fault's.
NOT_A_FAULT_ALPHA = 1e-3
# ... nor one that explains under this share of their whitened energy (a
# detector whitened for less noise than the rows carry: the chi-square
# then says nothing). Faults at 2-6 % in the default noise fit 0.7-0.96.
MIN_FIT_R2 = 0.1
# Signatures linear in the operating point only if they estimate the
# severity better than constant ones by this much (% points, training
# windows' median), or name more held-out windows.
SEVERITY_GAIN = 0.02
# An input bias's signature: from the healthy rows with that input reading
# off by each of these (%).
INPUT_BIASES_PCT = (-2.0, -1.0, -0.5, 0.5, 1.0, 2.0)


# The unknown and alternative shares, the terms and the figures are judged
# on operating points the signatures did not see: the points fall in FOLDS
# folds, and a row is predicted by signatures fitted without its fold.
FOLDS = 5


FaultRows = tuple[Array, npt.NDArray[np.intp], Array, Array, Array]


def _fault_rows(
    det_part: ResidualVectorDetection, sets: TrainingSets, faults: Sequence[str]
) -> dict[str, FaultRows]:
    """Per fault, its rows inside the detector's regimes: relative residuals
    e (rows x sensors, the detector's step 4), the regime, the references'
    inputs, the severity and the operating point (OPERATING_CONDITIONS)."""
    det = PhaseDetector(det_part)
    rv = det.detection
    assert isinstance(rv, ResidualVectorSpec)
    out = {}
    for f in faults:
        cols = sets.faulty[f]
        k = regime_index(det.boxes, cols)
        keep = k >= 0
        sub = {c: v[keep] for c, v in cols.items()}
        sev = np.asarray(sets.severity_pct[f])[keep]
        point = np.column_stack([sub[c] for c in OPERATING_CONDITIONS])
        out[f] = (rv.relative(sub, k[keep]).T, k[keep], rv.basis_inputs(sub), sev, point)
    return out


def _fit(
    e: Array, s: Array, d: Array, k: npt.NDArray[np.intp], L: Sequence[Array]
) -> tuple[Array, float, float]:
    """A (sensors x m) minimising sum |L_k (e - s A d)|^2, the fit's R^2 in
    whitened space and the whitened energy it explains (chi-square with
    sensors x m degrees when the rows are healthy ones)."""
    n, m = e.shape[1], d.shape[1]
    D = s[:, None] * d
    M = np.zeros((n * m, n * m))
    rhs = np.zeros((n, m))
    for r, Lr in enumerate(L):
        q = k == r
        if not q.any():
            continue
        W = Lr.T @ Lr
        G = D[q].T @ D[q]
        M += np.kron(W, G)
        rhs += W @ (e[q].T @ D[q])
    M += RIDGE * float(np.mean(np.diag(M))) * np.eye(n * m)
    A: Array = np.asarray(np.linalg.solve(M, rhs.reshape(-1)), dtype=np.float64).reshape(n, m)
    res = tot = 0.0
    for r, Lr in enumerate(L):
        q = k == r
        if q.any():
            u = e[q] @ Lr.T
            res += float(np.sum((u - (D[q] @ A.T) @ Lr.T) ** 2))
            tot += float(np.sum(u**2))
    return A, (1.0 - res / tot) if tot > 0 else 0.0, tot - res


def _sets(
    table: SnapshotTable | None, phase: str, cfg: IsolationConfig, source: str, engine: str,
    noise: bool, where: str,
) -> TrainingSets:  # fmt: skip
    if source == "simulator":
        return simulated_responses(
            phase, engine, seed=cfg.seed + seeds.SIGNATURE_SETS + PHASES.index(phase), noise=noise
        )
    assert table is not None
    return table_sets(table, phase, where)


def train_phase(
    det_part: ResidualVectorDetection, sets: TrainingSets, cfg: IsolationConfig
) -> tuple[PhaseSignatures, list[str]]:
    """The phase's signatures, constant or linear in the operating point:
    linear only where the data shows it pays (its held-out windows named
    more often, or the severity estimated better by SEVERITY_GAIN % points);
    a constant one is a quarter of the tables onboard."""
    L = [unpack(r.whitening, len(det_part.sensors)) for r in det_part.regimes]
    per = _fault_rows(det_part, sets, sets.faults)
    said = list(sets.notes)
    for f, (e, _, x, _, _) in per.items():
        given = len(next(iter(sets.faulty[f].values())))
        if len(e) < 2 * (1 + x.shape[1]):
            raise IsolationError(
                f"{sets.phase}: fault {f}: {len(e)} of its {given} rows inside the detector's "
                "regimes; its signature needs more"
            )
        if len(e) < given:
            said.append(
                f"{sets.phase}/signatures: {given - len(e)} of {given} {f} rows lie outside the "
                "detector's regimes (not judged onboard either) and were left out"
            )
    if cfg.signature_terms == "auto":
        pc, nc, fc = _train_terms(det_part, sets, cfg, per, L, linear=False)
        pl, nl, fl = _train_terms(det_part, sets, cfg, per, L, linear=True)
        pick_linear = fl[0] > fc[0] or (fl[1] < fc[1] - SEVERITY_GAIN)
        part, notes = (pl, nl) if pick_linear else (pc, nc)
        how = (
            f"{'linear in the operating point' if pick_linear else 'constant'} (auto: of "
            f"{fc[2]} held-out windows named: constant {fc[0]}, linear {fl[0]}; severity error "
            f"median: constant {fc[1]:.3g}, linear {fl[1]:.3g} % points)"
        )
    else:
        part, notes, _ = _train_terms(
            det_part, sets, cfg, per, L, linear=cfg.signature_terms == "linear"
        )
        how = f"{cfg.signature_terms} (as asked)"
    notes = [*said, *notes, f"{sets.phase}/signatures: {how}"]
    sources = {**part.sources, "terms": how}
    left = [f for f in sets.faults if f not in part.faults]
    if left:  # named in the printout (the notes above) and recorded in the bundle
        sources["left_out"] = (
            f"{', '.join(left)}: rows no different from healthy ones beyond the noise"
        )
    missing = missing_faults(sets)
    if missing:
        sources["missing"] = f"{', '.join(missing)}: no fault-labelled rows"
    gone = [*left, *missing]
    if gone:
        notes.append(
            f"warning: {sets.phase}: signatures of {len(part.faults)} faults only "
            f"({', '.join(part.faults)}); {', '.join(gone)} cannot be named: such a fault is "
            "isolated as one of these or as unknown (recorded in the bundle's sources)"
        )
    part = replace(part, sources=sources)
    for s in (*part.signatures, *part.input_biases):
        what = s.fault if s in part.signatures else f"bias of {s.fault}"
        print(
            f"[signatures {sets.phase}] {what}: fit R^2 {s.figures['fit_r2']:.4f}",
            file=sys.stderr,
        )
    return part, notes


def _train_terms(
    det_part: ResidualVectorDetection, sets: TrainingSets, cfg: IsolationConfig,
    per_all: dict[str, FaultRows], L: Sequence[Array], linear: bool,
) -> tuple[PhaseSignatures, list[str], tuple[int, float, int]]:  # fmt: skip
    """Signatures with terms [1] (constant) or [1, x_n] (linear), fitted and
    calibrated; with the held-out windows' figures (named, median
    severity error)."""
    per = (
        dict(per_all)
        if linear
        else {f: (e, k, x[:, :0], s, p) for f, (e, k, x, s, p) in per_all.items()}
    )
    allx = np.vstack([p[2] for p in per.values()])
    lo, hi = allx.min(axis=0), allx.max(axis=0)
    sp = span(lo, hi)
    sigs, notes = [], []
    for f, (e, k, x, sev, _) in list(per.items()):
        d = _terms(x, lo, sp)
        A, r2, explained = _fit(e, sev, d, k, L)
        chance = chi2_quantile(1.0 - NOT_A_FAULT_ALPHA, A.size)
        if not (explained > chance and r2 > MIN_FIT_R2):  # healthy rows, as far as one tells
            notes.append(
                f"{sets.phase}/signatures: {f}'s rows do not differ from healthy ones beyond "
                f"the noise (its signature explains {explained:.3g} of whitened energy, chance "
                f"alone {chance:.3g}; R^2 {r2:.3g}): not isolable from these rows, left out"
            )
            del per[f]
            continue
        sigs.append(FaultSignature(f, tuple(tuple(map(float, row)) for row in A), {"fit_r2": r2}))
    if not sigs:
        raise IsolationError(f"{sets.phase}: no fault's rows differ from healthy ones")
    biases = _input_biases(det_part, sets, lo, sp, L, linear)
    ones = (1.0,) * len(sigs)
    part = PhaseSignatures(
        sets.phase, cfg.window, tuple(map(float, lo)), tuple(map(float, hi)), tuple(sigs), ones,
        _floor(len(det_part.sensors)), (), {"training": sets.source}, biases,
        _confirm_floor(len(sigs)), ones,
    )  # fmt: skip
    amb = _ambiguity(part, det_part, per)
    part = replace(part, ambiguity=amb)
    held_out = _held_out(per, lo, sp, L, _folds(per, cfg.seed, sets.phase), part)
    share, alt_share, per_fault = _calibrate(part, det_part, per, held_out)
    for g in amb:
        notes.append(
            f"{sets.phase}/signatures: {' and '.join(g)} move the sensors alike (whitened "
            f"signatures within |cos| {PARALLEL}): isolated as one group"
        )
    figs = tuple(replace_fig(s, per_fault.get(s.fault, {})) for s in sigs)
    out = replace(part, signatures=figs, unknown_share=share, alternative_share=alt_share)
    named = sum(int(v["held_out_windows_right"]) for v in per_fault.values())
    windows = sum(int(v["held_out_windows"]) for v in per_fault.values())
    errs = [v["severity_error_median_pct"] for v in per_fault.values()]
    med = float(np.median([e for e in errs if e is not None])) if any(errs) else float("inf")
    return out, notes, (named, med, windows)


def _floor(n_sensors: int) -> float:
    return chi2_quantile(1.0 - FLOOR_ALPHA, max(1, n_sensors - 1))


def _confirm_floor(n_faults: int) -> float:
    """Chi-square with 1 degree at 1 - FLOOR_ALPHA / faults (exact: z^2)."""
    from statistics import NormalDist

    z = NormalDist().inv_cdf(1.0 - FLOOR_ALPHA / (2.0 * max(1, n_faults)))
    return float(z * z)


def _input_biases(
    det_part: ResidualVectorDetection, sets: TrainingSets, lo: Array, sp: Array,
    L: Sequence[Array], linear: bool,
) -> tuple[FaultSignature, ...]:  # fmt: skip
    """Per reference input that is an engine sensor, its bias's signature:
    the healthy rows' relative residuals with the input off by each of
    INPUT_BIASES_PCT, minus their own, fitted as a fault's (either sign)."""
    det = PhaseDetector(det_part)
    rv = det.detection
    assert isinstance(rv, ResidualVectorSpec)
    cols = sets.healthy
    k = regime_index(det.boxes, cols)
    keep = k >= 0
    if keep.sum() < 2 * (1 + len(lo)):
        return ()
    sub = {c: v[keep] for c, v in cols.items()}
    kk = k[keep]
    e0 = rv.relative(sub, kk).T
    x = rv.basis_inputs(sub) if linear else np.zeros((len(kk), 0))
    d1 = np.column_stack([np.ones(len(x)), (x - lo) / sp])
    out = []
    for name in det_part.inputs:
        if name not in BIAS_FIELDS:
            continue
        es, ss, ks, ds = [], [], [], []
        for b in INPUT_BIASES_PCT:
            pert = dict(sub)
            pert[name] = sub[name] * (1.0 + b / 100.0)
            es.append(rv.relative(pert, kk).T - e0)
            ss.append(np.full(len(kk), b))
            ks.append(kk)
            ds.append(d1)
        e, sv, kq, d = np.vstack(es), np.concatenate(ss), np.concatenate(ks), np.vstack(ds)
        ok = np.isfinite(e).all(axis=1)
        A, r2, _ = _fit(e[ok], sv[ok], d[ok], kq[ok], L)
        out.append(FaultSignature(name, tuple(tuple(map(float, row)) for row in A), {"fit_r2": r2}))
    return tuple(out)


def replace_fig(s: FaultSignature, extra: dict[str, Any]) -> FaultSignature:
    return FaultSignature(s.fault, s.coef, {**s.figures, **extra})


def _terms(x: Array, lo: Array, sp: Array) -> Array:
    """A signature's terms per row: [1, x_n] (x has no columns: [1])."""
    return np.column_stack([np.ones(len(x)), (x - lo) / sp])


def _folds(per: dict[str, FaultRows], seed: int, phase: str) -> dict[str, npt.NDArray[np.intp]]:
    """Each row's fold, that of its operating point: every row at one point,
    whatever its fault or severity, falls in one fold (the points are
    dealt out at random, the same for the same seed)."""
    pts = np.vstack([p[4] for p in per.values()])
    uniq, inv = np.unique(pts, axis=0, return_inverse=True)
    ss = np.random.SeedSequence([seed, seeds.SIGNATURE_FOLDS, PHASES.index(phase)])
    fold_of = np.random.default_rng(ss).permutation(len(uniq)) % FOLDS
    inv = np.asarray(inv).reshape(-1)
    out, at = {}, 0
    for f, p in per.items():
        out[f] = fold_of[inv[at : at + len(p[0])]]
        at += len(p[0])
    return out


def _held_out(
    per: dict[str, FaultRows], lo: Array, sp: Array, L: Sequence[Array],
    folds: dict[str, npt.NDArray[np.intp]], part: PhaseSignatures,
) -> dict[str, Array]:  # fmt: skip
    """Per fault, each of its rows' predicted change per % of every
    signature (rows x signatures x sensors, unwhitened), by signatures
    fitted without the row's fold; a fault with too few rows outside a fold
    keeps its signature from every row there."""
    faults = [sig.fault for sig in part.signatures]
    D = {f: _terms(per[f][2], lo, sp) for f in faults}
    out = {f: np.zeros((len(per[f][0]), len(faults), len(L[0]))) for f in faults}
    for j in range(FOLDS):
        for gi, g in enumerate(faults):
            e, k, _, sev, _ = per[g]
            fit = folds[g] != j
            if fit.sum() >= 2 * D[g].shape[1] and fit.sum() < len(e):
                A = _fit(e[fit], sev[fit], D[g][fit], k[fit], L)[0]
            else:
                A = np.asarray(part.signatures[gi].coef)
            for f in faults:
                q = folds[f] == j
                out[f][q, gi] = D[f][q] @ A.T
    return out


def _window_rows(sev: Array, window: int) -> list[tuple[npt.NDArray[np.intp], float]]:
    """The windows a decision sees, from rows of one severity: ``window``
    consecutive rows at a time, or all of them when there are fewer (13
    rows per severity still judge a 15-snapshot window's shares)."""
    out = []
    for s_pct in np.unique(sev):
        idx = np.flatnonzero(sev == s_pct)
        if len(idx) < window:
            out.append((idx, float(s_pct)))
        for a in range(0, len(idx) - window + 1, window):
            out.append((idx[a : a + window], float(s_pct)))
    return out


def _window_means(
    spec: SignaturesSpec, part: PhaseSignatures, rows: npt.NDArray[np.intp], e: Array,
    k: npt.NDArray[np.intp], x: Array,
) -> list[float]:  # fmt: skip
    """The window means step 7 hands on: u, per regime [1, x_n], |u|^2."""
    sums = np.zeros(spec.width)
    for q in rows:
        u = spec.L[int(k[q])] @ e[q]
        sums[: spec.n] += u
        sums[spec.width - 1] += float(u @ u)
        at = spec.n + int(k[q]) * spec.block
        sums[at] += 1.0
        sums[at + 1 : at + spec.block] += (x[q] - np.asarray(part.lo)) / np.asarray(
            spec.sp, dtype=np.float64
        )
    return list(sums / len(rows))


def _calibrate(
    part: PhaseSignatures,
    det_part: ResidualVectorDetection,
    per: dict[str, FaultRows],
    held_out: dict[str, Array],
) -> tuple[tuple[float, ...], tuple[float, ...], dict[str, dict[str, Any]]]:
    """Per signature the unknown bound's share and the alternatives' share,
    each from that fault's own windows judged by signatures that did not see
    their operating points (``held_out``; UNKNOWN_FACTOR times the worst,
    at least MIN_SHARE and MIN_ALT_SHARE): one fault whose signature fits its
    rows less well (the LPC's capacity at cruise leaves up to 23 % of its
    windows' energy) must not blunt the tests for the others; and per fault
    how those windows decide."""
    spec = SignaturesSpec(part, np.float64, det_part)
    n = len(part.signatures)
    worst, alt_worst = [0.0] * n, [0.0] * n
    figs: dict[str, dict[str, Any]] = {}
    for f, (e, k, x, sev, _) in per.items():
        right = total = 0
        errs = []
        i = part.faults.index(f)
        T = held_out[f]
        for rows, s_pct in _window_rows(sev, part.window):
            if s_pct < MIN_CAL_PCT:
                continue
            means = _window_means(spec, part, rows, e, k, x)
            G = [
                list(np.mean([spec.L[int(k[q])] @ T[q, g] for q in rows], axis=0)) for g in range(n)
            ]
            fits = spec.fits_of(means[: spec.n], G)
            u, energy, rs, _, Gf, ggs, gus = fits
            iso = spec.decide(means, fits, rows=len(rows))
            alt_r = spec.alternative(means, u, Gf, ggs, gus)[0]
            w = float(len(rows))
            if energy > 0:
                above = max(0.0, w * rs[i] - part.unknown_floor)
                worst[i] = max(worst[i], above / (w * energy))
                gain = max(0.0, w * (rs[i] - alt_r) - part.confirm_floor)
                alt_worst[i] = max(alt_worst[i], gain / (w * energy))
            total += 1
            right += iso.fault == f
            if iso.severity_pct is not None and iso.fault == f:
                errs.append(abs(iso.severity_pct - s_pct))
        figs[f] = {
            "held_out_windows": total,
            "held_out_windows_right": right,
            "severity_error_median_pct": float(np.median(errs)) if errs else None,
        }
    share = tuple(float(min(1.0, max(MIN_SHARE, UNKNOWN_FACTOR * v))) for v in worst)
    alt = tuple(float(min(1.0, max(MIN_ALT_SHARE, UNKNOWN_FACTOR * v))) for v in alt_worst)
    return share, alt, figs


def _ambiguity(
    part: PhaseSignatures,
    det_part: ResidualVectorDetection,
    per: dict[str, FaultRows],
) -> tuple[tuple[str, ...], ...]:
    """Groups of faults whose whitened signatures at the mean operating point
    of the training rows are within PARALLEL of each other."""
    spec = SignaturesSpec(part, np.float64, det_part)
    allx = np.vstack([p[2] for p in per.values()])
    allk = np.concatenate([p[1] for p in per.values()])
    z = (allx.mean(axis=0) - np.asarray(part.lo)) / np.asarray(spec.sp, dtype=np.float64)
    k = int(np.bincount(allk).argmax())
    G = np.array([spec.L[k] @ (A @ np.concatenate([[1.0], z])) for A in spec.A])
    G /= np.linalg.norm(G, axis=1, keepdims=True)
    cos = np.abs(G @ G.T)
    groups: list[set[int]] = []
    for i in range(len(G)):
        for j in range(i + 1, len(G)):
            if cos[i, j] > PARALLEL:
                g = next((g for g in groups if i in g or j in g), None)
                if g is None:
                    groups.append({i, j})
                else:
                    g.update((i, j))
    return tuple(tuple(part.faults[i] for i in sorted(g)) for g in groups)


def recalibrated(
    part: PhaseSignatures,
    det_part: ResidualVectorDetection,
    engine: str,
    noise: bool,
    seed: int,
) -> tuple[PhaseSignatures, list[str]]:
    """The same signatures (they live in the unwhitened residual space, which
    a new noise does not move) with the "unknown" bound and the ambiguity
    groups made again through the retuned detector's whitening, on
    simulated responses with that noise."""
    sets = simulated_responses(
        part.phase,
        engine,
        seed=seed + seeds.SIGNATURE_RECALIBRATION + PHASES.index(part.phase),
        noise=noise,
    )
    n_in = len(part.lo)  # 0: constant signatures
    per = {
        f: (e, k, x[:, :n_in], sv, p)
        for f, (e, k, x, sv, p) in _fault_rows(det_part, sets, part.faults).items()
    }
    part = replace(part, ambiguity=_ambiguity(part, det_part, per))
    lo = np.asarray(part.lo)
    sp = span(lo, np.asarray(part.hi))
    held_out = {  # fresh rows: every signature is already held out
        f: np.stack([_terms(per[f][2], lo, sp) @ np.asarray(s.coef).T for s in part.signatures], 1)
        for f in part.faults
    }
    share, alt, per_fault = _calibrate(part, det_part, per, held_out)
    sigs = tuple(replace_fig(s, per_fault.get(s.fault, {})) for s in part.signatures)
    src = {**part.sources, "recalibrated": sets.source}
    out = replace(part, signatures=sigs, unknown_share=share, alternative_share=alt, sources=src)
    notes = [
        f"{part.phase}/signatures: unknown beyond {min(share):.3g}-{max(share):.3g} of the "
        f"residual energy per fault (was {min(part.unknown_share):.3g}-"
        f"{max(part.unknown_share):.3g}), from {sets.source}"
    ]
    return out, notes


def train(
    table: SnapshotTable | None,
    phases: Sequence[str],
    cfg: IsolationConfig,
    source: str,
    engine: str = "reference",
    noise: bool = False,
    where: str = "data",
    detection: Sequence[DetectionPart] = (),
) -> tuple[tuple[PhaseSignatures, ...], list[str]]:
    """Signature isolation for each phase whose detector is residual_vector."""
    out, notes = [], []
    by_phase = {p.phase: p for p in detection}
    for phase in phases:
        det_part = by_phase.get(phase)
        if not isinstance(det_part, ResidualVectorDetection):
            raise IsolationError(
                f"{phase}: signatures isolate from the residual_vector detector's residuals "
                "(--detection-method residual_vector)"
            )
        sets = _sets(table, phase, cfg, source, engine, noise, where)
        part, n = train_phase(det_part, sets, cfg)
        out.append(part)
        notes.extend(n)
    return tuple(out), notes


# ---- retune (``jetfdi.retune``) ---------------------------------------------------------
def retune(
    pi: PhaseSignatures, det: ResidualVectorDetection, cfg: RetuneConfig
) -> tuple[PhaseSignatures, list[str]]:
    """``recalibrated`` through the retuned detector, with the retune's
    engine and noise."""
    return recalibrated(pi, det, cfg.engine, cfg.sensor_noise == "default", cfg.seed)
