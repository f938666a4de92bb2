"""Detection method ``residual_vector``, steps 4-6 of the specification
(issue 15); libfdi's ``fdi_residual_vector_*`` block is the same.

4. **Residuals.** With correction ``standard-day`` (``jetfdi.corrected``)
   the operating conditions are first made (Mach, corrected fuel flow,
   theta) and each reading y_s is divided by its correction (sqrt(theta),
   theta or delta); otherwise both are as measured. Normalise the
   operating conditions of the snapshot's regime, x_n = (x - min) / span;
   evaluate each term (a product of the x_n, by repeated multiplication);
   each sensor's reference y_hat_s =
   sum_k w[s][k] term_k; its relative residual e_s = (y_s - y_hat_s) /
   level_s; whiten with the regime's factor (lower triangular, packed by
   rows), u_i = sum_{j<=i} f[i][j] e_j. A component beyond ``VALUE_LIMIT``
   (or NaN) gives ``MODEL_NONFINITE``.
5. **Statistic.** Once the window would be full with this snapshot, per
   component the sum of u over the window (oldest first, the new u last),
   read from the ring without changing it; the statistic is the sum of the
   squared sums divided by ``window`` (W |mean u|^2: chi-square with one
   degree per sensor for a healthy engine whose whitening is exact, whatever
   the window). Each component's squared sum / window is its contribution:
   the contributions add up to the statistic; component i is sensor i's
   innovation, what of it the sensors before it in order do not explain.
6. **Decision.** Alarm when the statistic > threshold (strict).

Step 8 (commit) writes u into the ring, only for a snapshot that passed
every check.

**A sensor declared failed** (a tracked phase, ``fdi_sensor_out``, issue 29):
its reading is not read (nor validated), its component of e - b is 0 (its
baseline stays), and u, whitened as ever, is projected off the regime's
column a of the whitening for that sensor, u - (a.u / a.a) a: the least
|u|^2 over whatever the failed sensor might read, which is exactly the
whitened residual of the sensors left (their innovations without it). The
statistic is then chi-square with a degree less, judged against the
tracker's threshold for that sensor out (``Tracker.out_thresholds``).

**The matched test** (a tracked phase with ``tracker.matched``, issue 29;
``jetfdi.methods.residual_vector.matched``): once the ring holds its window
less one, unless the scan alarms or the phase is busy (its isolation window
open from before: it collects the snapshot whatever it decides), the scan's
S(window) projected on each of the regime's directions, each sum from 0 in
index order; its statistic the largest projection (0 when none is
positive) squared, alarming above its own threshold; the phase alarms when
either does. Off with a sensor declared failed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import corrected
from jetfdi.calibration import chi2_quantile
from jetfdi.methods.residual_vector.matched import statistic
from jetfdi.methods.residual_vector.part import RegimeReference, ResidualVectorDetection
from jetfdi.normalisation import normalise, span
from jetfdi.status import VALUE_LIMIT
from jetfdi.window import Ring

Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
VARIANT = "residual_vector"  # its one statistic, named as a variant in reports


@dataclass(frozen=True)
class Decision:
    """Steps 4-6 on one snapshot."""

    residual_K: tuple[float, ...]  # per variant (one): not in K here, () reported
    whitened: tuple[float, ...]  # u, to commit
    statistic: tuple[float | None, ...]  # (one): None until ready
    variant_alarm: tuple[bool, ...]
    alarm: bool
    contributions: tuple[float, ...]  # per component; () until ready
    # a tracked phase (part.Tracker): e and the basis inputs, and whether learning
    relative: tuple[Any, ...] = ()
    basis: tuple[Any, ...] = ()
    learning: bool = False
    matched: float | None = None  # a tracked phase's matched statistic (``matched``): None off


@dataclass
class TrackedState:
    """A tracked phase's detection state: the ring of judged vectors, the
    baseline b of the relative residuals and the mean of the references'
    inputs (both learnt, then followed), the baseline as its first learning
    ended (what deterioration is measured from) and the snapshots learnt."""

    ring: Ring
    base: list[Any]
    inputs: list[Any]
    start: list[Any] | None = None
    learnt: int = 0

    def copy(self) -> TrackedState:
        return TrackedState(
            self.ring.copy(), list(self.base), list(self.inputs),
            None if self.start is None else list(self.start), self.learnt,
        )  # fmt: skip

    def relearn(self) -> None:
        """A new baseline from the next snapshots (after a wash, a sensor
        change): the ring emptied; ``start`` kept."""
        self.ring = Ring.empty(self.ring.window, len(self.base))
        self.learnt = 0


FAULT_SHIFT = 0.05  # the self-test's gross fault: every watched sensor off by this share


class ResidualVectorSpec:
    """The ``residual_vector`` detector of one phase, in precision ``real``."""

    def __init__(
        self, phase: ResidualVectorDetection, real: type = np.float64, out: str | None = None
    ) -> None:
        self.phase = phase
        self.real = real
        self.variants: tuple[str, ...] = (VARIANT,)
        self.windows: tuple[int, ...] = (phase.window,)
        # the sensor declared failed (its index in ``sensors``), -1 none
        self.out = -1 if out is None else phase.sensors.index(out)
        threshold = phase.threshold
        if out is not None:
            t = phase.tracker
            if t is None or not t.out_thresholds:
                raise ValueError(
                    f"{phase.phase}: no sensor can be declared failed (an untracked phase, or "
                    "no out_thresholds: jetfdi retune --tracker)"
                )
            threshold = t.out_thresholds[self.out]
        self.thresholds: tuple[float, ...] = (threshold,)
        self.models: Any = []  # no EGT formulas
        self.tracker = phase.tracker
        # the matched test beside the scan (``matched``): off with a sensor declared failed
        self.matched = phase.tracker.matched if phase.tracker is not None and out is None else None
        self.directions = (
            [[real(v) for v in r] for r in self.matched.directions] if self.matched else []
        )
        self.inputs = phase.inputs
        self.sensors = phase.sensors
        self.n = len(phase.sensors)
        self.corrected = phase.correction == "standard-day"
        self.factor = [corrected.sensor_factor(c) if self.corrected else 0 for c in self.sensors]
        # per regime the whitening in ``real`` (a failed sensor's projection reads it)
        self.whitening = [[real(v) for v in r.whitening] for r in phase.regimes]
        # per regime the normalisation as the C holds it: min and span in ``real``
        self.norm = [
            (
                [real(v) for v in r.lo],
                [real(v) for v in span(np.asarray(r.lo), np.asarray(r.hi))],
            )
            for r in phase.regimes
        ]

    def columns(self) -> list[str]:
        """What a snapshot must carry (finite): not a sensor declared failed."""
        return [*self.inputs, *(c for i, c in enumerate(self.sensors) if i != self.out)]

    def new_state(self) -> Ring | TrackedState:
        ring = Ring.empty(self.phase.window, self.n)  # the last whitened residual vectors
        if self.tracker is None:
            return ring
        R = self.real
        nb = len(self.phase.basis_inputs)
        return TrackedState(ring, [R(0.0)] * self.n, [R(0.0)] * nb)

    # ---- step 4 on one row, in the detector's precision --------------------------------
    def whitened(self, x: Mapping[str, float], k: int) -> list[float] | None:
        e, _ = self.relative_one(x, k)
        return self.whiten(e, k)

    def relative_one(self, x: Mapping[str, float], k: int) -> tuple[list[Any], list[Any]]:
        """Step 4 before the whitening on one row: e (sensors) and the
        references' inputs (corrected, if the phase corrects), unnormalised."""
        R = self.real
        reg = self.phase.regimes[k]
        lo, sp = self.norm[k]
        raw = [R(x[c]) for c in self.inputs]
        div = [R(1.0)] * 4
        if self.corrected:
            theta, delta, wfc = corrected.standard_day(raw[0], raw[1], raw[2], raw[3], R)
            raw = [raw[1], R(wfc), R(theta)]
            div = [R(d) for d in corrected.factors(theta, delta, R)]
        z = [(v - lo[i]) / sp[i] for i, v in enumerate(raw)]
        phi = []
        for t in reg.terms:
            v = R(1.0)
            for i, e in enumerate(t):
                for _ in range(e):
                    v = v * z[i]
            phi.append(v)
        e_rel = []
        for s, c in enumerate(self.sensors):
            if s == self.out:  # not read: whiten() sets its component
                e_rel.append(R(0.0))
                continue
            yhat = R(0.0)
            for w, p in zip(reg.weights[s], phi, strict=True):
                yhat += R(w) * p
            y = R(x[c]) / div[self.factor[s]] if self.corrected else R(x[c])
            e_rel.append((y - yhat) / R(reg.level[s]))
        return e_rel, raw

    def whiten(self, e_rel: Sequence[Any], k: int) -> list[Any] | None:
        """u = F_k e, packed by rows; None when a component is beyond
        VALUE_LIMIT or NaN (MODEL_NONFINITE)."""
        R = self.real
        reg = self.phase.regimes[k]
        u = []
        at = 0
        for i in range(self.n):
            acc = R(0.0)
            for j in range(i + 1):
                acc += R(reg.whitening[at]) * e_rel[j]
                at += 1
            if not abs(acc) <= R(VALUE_LIMIT):  # also NaN
                return None
            u.append(acc)
        if self.out < 0:
            return u
        u = self.projected(u, k)  # bounded again, as libfdi tests it
        return u if all(abs(v) <= R(VALUE_LIMIT) for v in u[self.out :]) else None

    def projected(self, u: list[Any], k: int) -> list[Any]:
        """u off regime k's whitening column of the sensor declared failed
        (``off_column``); u as it is when none is."""
        if self.out < 0:
            return u
        return off_column(u, self.whitening[k], self.out, self.real)

    def decide(
        self, state: Ring | TrackedState, x: Mapping[str, float], k: int, busy: bool = False
    ) -> Decision | None:
        """Steps 4-6 for a snapshot in regime ``k``; None: MODEL_NONFINITE.
        A tracked phase judges u = F_k (e - b); while it learns, nothing."""
        if isinstance(state, TrackedState):
            return self._tracked(state, x, k, busy)
        u = self.whitened(x, k)
        if u is None:
            return None
        return self._judge(state, u)

    def _tracked(
        self, st: TrackedState, x: Mapping[str, float], k: int, busy: bool = False
    ) -> Decision | None:
        e, z = self.relative_one(x, k)
        if self.out >= 0:  # a failed sensor's e is its baseline: e - b is 0, b stays
            e[self.out] = st.base[self.out]
        u = self.whiten([a - b for a, b in zip(e, st.base, strict=True)], k)
        if u is None:
            return None
        assert self.tracker is not None
        if st.learnt < self.tracker.learn:
            return Decision((), tuple(u), (None,), (False,), False, (), tuple(e), tuple(z), True)
        d = self._judge(st.ring, u, k, busy)
        return replace(d, relative=tuple(e), basis=tuple(z))

    def _judge(self, ring: Ring, u: list[Any], regime: int = 0, busy: bool = False) -> Decision:
        R = self.real
        w = self.phase.window
        if self.phase.statistic == "scan":
            return self._scan(ring, u, regime, busy)
        if not ring.full_with_one_more():
            return Decision((), tuple(u), (None,), (False,), False, ())
        contrib = []
        total = R(0.0)
        for i in range(self.n):
            acc = ring.sum_with(i, u[i], R)
            c = acc * acc / R(w)
            contrib.append(float(c))
            total += c
        alarm = bool(total > R(self.thresholds[0]))
        return Decision((), tuple(u), (float(total),), (alarm,), alarm, tuple(contrib))

    def _scan(self, ring: Ring, u: list[Any], regime: int = 0, busy: bool = False) -> Decision:
        """Steps 5-6 of statistic "scan": S(k) the sum of the last k whitened
        vectors (the new one first, then the held ones, newest first), for k
        = 1 .. min(held + 1, window); the statistic is the largest
        |S(k)|^2 / k (the first k of equal ones), each component's share of
        it S_i(k)^2 / k. A held value that is not finite makes it NaN.
        A tracked phase's matched test (``matched``), once the ring holds
        its window less one, unless the scan alarms (an alarm needs no
        second test) or the phase is ``busy`` (its isolation window open
        from before: it collects the snapshot whatever it decides): S(its
        window) along the regime's directions; the phase alarms when either
        statistic is above its threshold."""
        R = self.real
        S = list(u)
        best, best_k, best_S = R(0.0), 1, list(S)
        mw = self.matched.window if self.matched is not None else 0
        S_m = S if mw == 1 else None
        for k in range(1, min(ring.count + 1, ring.window) + 1):
            if k > 1:
                held = ring.slots[(ring.head - (k - 1)) % ring.window]
                S = [S[i] + held[i] for i in range(self.n)]
                if k == mw:
                    S_m = S
            total = R(0.0)
            for i in range(self.n):
                total += S[i] * S[i]
            stat = total / R(k)
            if k == 1 or stat > best:
                best, best_k, best_S = stat, k, list(S)
        contrib = tuple(float(best_S[i] * best_S[i] / R(best_k)) for i in range(self.n))
        for i in range(self.n):  # + 0, or NaN when a held value is not finite (libfdi's check)
            best = best + (S[i] - S[i])
        alarm = bool(best > R(self.thresholds[0]))
        matched = None
        if self.matched is not None and S_m is not None and not (alarm or busy):
            m = statistic(self.directions[regime], S_m, R)
            matched = float(m)
            alarm = bool(m > R(self.matched.threshold))
        return Decision((), tuple(u), (float(best),), (alarm,), alarm, contrib, matched=matched)

    def commit(self, state: Ring | TrackedState, d: Decision) -> None:
        if not isinstance(state, TrackedState):
            state.push(d.whitened)
            return
        assert self.tracker is not None
        R = self.real
        if d.learning:  # the running mean of the engine's first snapshots
            state.learnt += 1
            g = R(1.0) / R(state.learnt)
        else:
            state.ring.push(d.whitened)
            if d.alarm:
                return  # an alarming snapshot never moves the baseline
            g = R(self.tracker.gain)
        state.base = [b + g * (e - b) for b, e in zip(state.base, d.relative, strict=True)]
        state.inputs = [b + g * (z - b) for b, z in zip(state.inputs, d.basis, strict=True)]
        if d.learning and state.learnt == self.tracker.learn and state.start is None:
            state.start = list(state.base)

    # ---- a whole sequence (double) -----------------------------------------------------
    def basis_inputs(self, cols: Mapping[str, Array]) -> Array:
        """(rows, inputs): the references' inputs of every row (corrected, if
        the phase corrects), not normalised."""
        X = np.column_stack([cols[c] for c in self.inputs])
        Z, _ = corrected.basis_rows(self.phase.correction, (), X, np.zeros((len(X), 0)))
        out: Array = np.asarray(Z)
        return out

    def relative(self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp]) -> Array:
        """Step 4 before the whitening: e (sensors, rows), NaN where no regime."""
        return self._step4(cols, regime, whiten=False)

    def residuals(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp]
    ) -> tuple[Array, Array]:
        """Step 4 on every row whose regime is set: (r, u) with r empty (no
        residual in K) and u (sensors, rows), NaN elsewhere."""
        return np.full((1, len(regime)), np.nan), self._step4(cols, regime, whiten=True)

    def _step4(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp], whiten: bool
    ) -> Array:
        n = len(regime)
        u = np.full((self.n, n), np.nan)
        for k, reg in enumerate(self.phase.regimes):
            m = regime == k
            if not m.any():
                continue
            X = np.column_stack([cols[c][m] for c in self.inputs])
            Y = np.column_stack(
                [cols[c][m] if i != self.out else X[:, 0] for i, c in enumerate(self.sensors)]
            )  # a failed sensor's column is not read (its e is 0 below)
            X, Y = corrected.basis_rows(self.phase.correction, self.sensors, X, Y)
            e_rel = (Y - _references(reg, X)) / np.asarray(reg.level)
            if self.out >= 0:
                e_rel[:, self.out] = 0.0
            Lk = unpack(reg.whitening, self.n)
            u[:, m] = self.project_rows(Lk @ e_rel.T, Lk) if whiten else e_rel.T
        return u

    def project_rows(self, U: Array, L: Array) -> Array:
        """``projected`` on every column of U (components, rows), in double,
        by the whitening L of their regime."""
        if self.out < 0:
            return U
        a = L[:, self.out]
        out: Array = U - np.outer(a, a @ U) / float(a @ a)
        return out

    # ---- the self-test's probes (jetfdi.detector.selftest) --------------------------
    sees_every_fault = True  # every sensor watched: any fault at 3 % must alarm

    def beyond_noise(self) -> float:
        """A statistic no sensor noise explains: 1000 times the chi-square
        quantile at 1 - 1e-6 with a degree per sensor (the statistic of
        unit whitened noise, which a whitening from noisy rows makes of it).
        A fault beyond it must alarm; below, noise may hide it."""
        return 1000.0 * chi2_quantile(1.0 - 1e-6, self.n)

    def fitted_models(self) -> list[Any]:
        return []  # no formulas: the envelope bounds the self-test's points

    def tested_variants(self) -> range:
        return range(1)

    def faulty(self, cols: Mapping[str, Array]) -> dict[str, Array]:
        """A gross fault any working detector sees: every watched sensor off."""
        return {c: cols[c] * (1.0 + FAULT_SHIFT) for c in self.sensors}

    def fault_text(self, j: int) -> str:
        return f"every watched sensor {FAULT_SHIFT:.0%} off"

    def healthy(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp], variant: int = 0
    ) -> dict[str, Array]:
        """Per watched sensor what the references say a healthy engine reads
        at these rows (in double; the self-test's nominal values)."""
        n = len(regime)
        out = {c: np.full(n, np.nan) for c in self.sensors}
        for k, reg in enumerate(self.phase.regimes):
            m = regime == k
            if not m.any():
                continue
            X = np.column_stack([cols[c][m] for c in self.inputs])
            ones = np.ones((int(m.sum()), len(self.sensors)))
            Xb, inv = corrected.basis_rows(self.phase.correction, self.sensors, X, ones)
            y = _references(reg, Xb) / np.asarray(inv)  # corrected back to measured
            for i, c in enumerate(self.sensors):
                out[c][m] = y[:, i]
        return out

    @staticmethod
    def refused(u: Array) -> BoolArray:
        return np.asarray(~np.all(np.abs(u) <= VALUE_LIMIT, axis=0))

    def decisions(self, u: Array, ok: BoolArray) -> tuple[Array, BoolArray, BoolArray]:
        """Steps 5-6 over a sequence: the statistic and the alarm per row."""
        statistic = scan_statistic if self.phase.statistic == "scan" else window_statistic
        stat, alarms = statistic(u, ok, self.phase.window, self.thresholds[0])
        return stat[None, :], alarms[None, :], alarms.copy()


def window_statistic(
    u: Array, ok: BoolArray, window: int, threshold: float
) -> tuple[Array, BoolArray]:
    """Steps 5-6 over a sequence of whitened vectors u (components, rows):
    the rows where ``ok`` enter the window in order; from the window-th such
    row on, statistic = |sum over the window|^2 / window and alarm when it
    is above ``threshold``. NaN and False elsewhere."""
    n = u.shape[1]
    stat = np.full(n, np.nan)
    alarms = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(ok)
    if len(rows) >= window:
        sums = np.lib.stride_tricks.sliding_window_view(u[:, rows], window, axis=1).sum(axis=2)
        s = np.sum(sums * sums, axis=0) / window
        stat[rows[window - 1 :]] = s
        alarms[rows[window - 1 :]] = s > threshold
    return stat, alarms


def scan_statistic(
    u: Array, ok: BoolArray, window: int, threshold: float
) -> tuple[Array, BoolArray]:
    """Steps 5-6 of statistic "scan" over a sequence (``ResidualVectorSpec._scan``,
    in double): at each row where ``ok``, the largest |S(k)|^2 / k over the
    sums S(k) of its last k such rows, k = 1 .. window (fewer at the start)."""
    n = u.shape[1]
    stat = np.full(n, np.nan)
    alarms = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(ok)
    if len(rows) == 0:
        return stat, alarms
    best = scan_best(u[:, rows].T[None, :, :], window)[0]
    stat[rows] = best
    alarms[rows] = best > threshold
    return stat, alarms


def scan_best(V: Array, window: int) -> Array:
    """The scan statistic at every row of each of a batch of sequences V
    (sequences, rows, components): the largest |S(k)|^2 / k over the sums
    S(k) of the row's last k = 1 .. window rows (fewer at the start)."""
    n_seq, n, p = V.shape
    C = np.concatenate([np.zeros((n_seq, 1, p)), np.cumsum(V, axis=1)], axis=1)
    best = np.full((n_seq, n), -np.inf)
    for k in range(1, min(window, n) + 1):
        S = C[:, k:, :] - C[:, :-k, :]  # the sums of k rows ending at each row from the k-th
        best[:, k - 1 :] = np.maximum(best[:, k - 1 :], np.sum(S * S, axis=2) / k)
    return best


def _references(reg: RegimeReference, X: Array) -> Array:
    """Every sensor's reference at the rows X of the references' inputs
    (corrected, if the phase corrects): the regime's terms of its
    normalised inputs, weighted (rows x sensors)."""
    Z = normalise(X, np.asarray(reg.lo), np.asarray(reg.hi))
    phi = np.ones((len(Z), len(reg.terms)))
    for j, t in enumerate(reg.terms):
        for i, e in enumerate(t):
            for _ in range(e):
                phi[:, j] *= Z[:, i]
    out: Array = phi @ np.asarray(reg.weights).T
    return out


def off_column(v: Sequence[Any], packed: Sequence[Any], j: int, real: type) -> list[Any]:
    """v off column j of the packed lower triangle (libfdi's
    ``fdi_off_column``, its sums in its order): v - (a.v / a.a) a, a the
    column from row j down (above it 0: the components before j stay)."""
    R = real
    col = [packed[(i * (i + 1)) // 2 + j] for i in range(j, len(v))]
    aa = R(0.0)
    av = R(0.0)
    for i, a in enumerate(col):
        aa += a * a
        av += a * v[j + i]
    s = av / aa
    return [*v[:j], *(v[j + i] - s * a for i, a in enumerate(col))]


def unpack(p: Sequence[float], n: int) -> Array:
    """A packed lower triangle (row by row) as an (n, n) matrix."""
    L = np.zeros((n, n))
    L[np.tril_indices(n)] = p
    return L
