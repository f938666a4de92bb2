"""Isolation method ``signatures``, steps 7 and 9 of the specification
(issue 16): weighted-least-squares single-fault gas path analysis on the
phase's ``residual_vector`` residuals, with a severity estimate, a margin
and "unknown".

7. **Isolation residuals.** From the first alarm until isolated, every
   snapshot hands on its whitened residual vector u (the detector's step
   4, so nothing is evaluated twice) and, in the block of its regime k, the
   vector [1, x_n] of its normalised reference inputs (``lo``/``hi`` of the
   part); the other regimes' blocks are 0. Their window means are what the
   walk needs: a fault's whitened signature over the window is linear in
   them, sum_k L_k A_f mean_k, so no per-fault work is done per snapshot.
9. **Decision.** When the isolation window is full: the window mean u_bar;
   per fault its whitened signature g_f = sum_k L_k A_f m_k; the severity
   s_f = max(0, g_f . u_bar / g_f . g_f) in % (faults are losses); the
   residual r_f = |u_bar - s_f g_f|^2. The fault of least r_f is the answer,
   unless W r_f > ``unknown_floor`` + its ``unknown_share`` W |u_bar|^2 (the
   noise a window mean keeps, chi-square with sensors - 1 degrees, plus that
   signature's own mismatch, which grows with the fault): then "unknown" (a
   fault outside the set, two at once, a sensor bias). The margin is the
   runner-up's share of |u_bar|^2 minus the best's. A fault in an ambiguity
   group is named as its group (its members joined by "|").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import corrected
from jetfdi.methods.residual_vector.part import ResidualVectorDetection
from jetfdi.methods.residual_vector.spec import off_column, unpack
from jetfdi.methods.signatures.part import PhaseSignatures
from jetfdi.normalisation import span
from jetfdi.status import UNCONFIRMED, Isolation

Array = npt.NDArray[np.float64]
UNKNOWN = "unknown"
# Why a decision is "unknown", by libfdi's fdi_result.unknown code (0: named).
UNKNOWN_REASONS = ("", "unexplained", UNCONFIRMED, "sensor bias", "two faults")
# A sensor bias is named (its sensor, its size) only when it persists over the
# window: W |u_bar|^2 at least this share of the window's sum of |u|^2. A bias
# of b per snapshot keeps about |b|^2 / (|b|^2 + sensors) of it (3 sigma on
# one of 10 sensors: 0.47); a one-snapshot glitch g keeps 1 / W of it (0.07 at
# W = 15): "unknown: sensor bias", re-armed, as before issue 29.
SENSOR_PERSISTENCE = 0.25


@dataclass
class SignatureState:
    """This method's part of a phase's state: the window's sums."""

    collected: int = 0
    sums: list[float] | None = None
    isolation: Isolation | None = None

    def copy(self) -> SignatureState:
        return SignatureState(
            self.collected, None if self.sums is None else list(self.sums), self.isolation
        )


class SignaturesSpec:
    """The ``signatures`` isolator of one phase, in precision ``real``."""

    def __init__(
        self, part: PhaseSignatures, real: type, detection: ResidualVectorDetection,
        out: str | None = None,
    ) -> None:  # fmt: skip
        self.part = part
        self.out = -1 if out is None else detection.sensors.index(out)
        self.real = real
        self.det = detection
        self.window = part.window
        self.n = len(detection.sensors)
        self.nb = len(part.lo)
        self.block = 1 + self.nb
        self.n_regimes = len(detection.regimes)
        self.lo = [real(v) for v in part.lo]
        self.sp = [real(v) for v in span(np.asarray(part.lo), np.asarray(part.hi))]
        self.L = [unpack(r.whitening, self.n) for r in detection.regimes]
        self.A = [np.asarray(s.coef) for s in part.signatures]
        # the walk's constants as the C holds them, in ``real``
        self.Lp = [[real(v) for v in r.whitening] for r in detection.regimes]
        self.Ar = [[[real(v) for v in row] for row in s.coef] for s in part.signatures]
        self.floor = real(part.unknown_floor)
        n_sig = len(part.signatures)
        self.share = [real(v) for v in (part.unknown_share or (1.0,) * n_sig)]  # per signature
        self.group = {f: "|".join(g) for g in part.ambiguity for f in g}
        self.group_no = [
            next((1 + i for i, g in enumerate(part.ambiguity) if f in g), 0) for f in part.faults
        ]
        self.Br = [[[real(v) for v in row] for row in s.coef] for s in part.input_biases]
        self.confirm = real(part.confirm_floor)
        self.alt_share = [real(v) for v in (part.alternative_share or (1.0,) * n_sig)]
        # a fleet's monitor (a tracked detection) names a persistent bias's sensor;
        # an untracked one answers "unknown: sensor bias", as libfdi does today
        self.names_sensors = getattr(detection, "tracker", None) is not None

    def columns(self) -> list[str]:
        return list(self.det.inputs)

    def fitted_models(self) -> list[Any]:
        return []  # no formulas of its own

    def synthetic_fault(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp], fault: str, severity: float
    ) -> dict[str, Array] | None:
        """The self-test's synthetic fault (``jetfdi.detector.selftest``):
        every watched sensor's reading of ``cols`` moved as ``fault``'s own
        signature says at ``severity`` %, e_s by s A_f [1, x_n] times the
        regime's level (and the correction, if the phase corrects)."""
        det = self.det
        X = np.column_stack([cols[c] for c in det.inputs])
        Xb, inv = corrected.basis_rows(det.correction, det.sensors, X, np.ones((len(X), self.n)))
        Z = (np.asarray(Xb)[:, : self.nb] - np.asarray(self.part.lo)) / np.asarray(
            self.sp, dtype=np.float64
        )
        D = np.column_stack([np.ones(len(X)), Z])
        de = severity * D @ self.A[self.part.faults.index(fault)].T  # rows x sensors
        level = np.array([det.regimes[int(k)].level for k in regime])
        moved = de * level / np.asarray(inv)
        return {c: np.asarray(cols[c]) + moved[:, s] for s, c in enumerate(det.sensors)}

    def new_state(self) -> SignatureState:
        return SignatureState(sums=[0.0] * self.width)

    @property
    def width(self) -> int:
        """Step 7's vector: u, a block per regime, |u|^2 (the persistence test)."""
        return self.n + self.n_regimes * self.block + 1

    @property
    def named_sensors(self) -> tuple[str, ...]:
        """What a persistent bias is named as, by the alternative's index:
        each watched sensor, then each input bias's input."""
        return (*self.det.sensors, *(b.fault for b in self.part.input_biases))

    def normalised_inputs(self, x: Mapping[str, float]) -> list[float]:
        """x_n: the references' inputs of snapshot x (corrected, if the
        phase corrects), normalised by lo and span."""
        R = self.real
        if self.nb == 0:  # constant signatures
            return []
        raw = [R(x[c]) for c in self.det.inputs]
        if self.det.correction == "standard-day":
            theta, _, wfc = corrected.standard_day(raw[0], raw[1], raw[2], raw[3], R)
            raw = [raw[1], R(wfc), R(theta)]
        return [(v - self.lo[i]) / self.sp[i] for i, v in enumerate(raw)]

    # ---- one snapshot ----------------------------------------------------------------
    def residuals(self, x: Mapping[str, float], k: int, u: Sequence[float]) -> list[float]:
        """Step 7: u, then [1, x_n] in regime k's block (0 elsewhere)."""
        R = self.real
        out = [R(v) for v in u] + [R(0.0)] * (self.n_regimes * self.block)
        at = self.n + k * self.block
        out[at] = R(1.0)
        for i, z in enumerate(self.normalised_inputs(x)):
            out[at + 1 + i] = z
        energy = R(0.0)
        for v in out[: self.n]:
            energy += v * v
        out.append(energy)
        return out

    def commit(self, st: SignatureState, r: Sequence[float]) -> None:
        assert st.sums is not None
        for i, v in enumerate(r):
            st.sums[i] += v
        st.collected += 1
        if st.collected == self.window:
            st.isolation = self.walk([t / self.real(self.window) for t in st.sums])
            if not st.isolation.settled:  # "unknown": re-armed, its sums cleared
                st.collected = 0
                st.sums = [0.0] * len(st.sums)

    def _window_signature(self, A: Sequence[Sequence[Any]], m: Sequence[Any]) -> list[Any]:
        """g = sum over the regimes seen (count not 0) of L_k (A m_k)."""
        R = self.real
        n, B = self.n, self.block
        g = [R(0.0)] * n
        for k in range(self.n_regimes):
            blk = m[n + k * B : n + (k + 1) * B]
            if blk[0] == R(0.0):
                continue
            t = []
            for srow in A:
                acc = R(0.0)
                for a_j, b_j in zip(srow, blk, strict=True):
                    acc += a_j * b_j
                t.append(acc)
            lk = self.Lp[k]
            at = 0
            v = []
            for i in range(n):
                acc = R(0.0)
                for j in range(i + 1):
                    acc += lk[at] * t[j]
                    at += 1
                v.append(acc)
            v = self._projected(v, k)
            for i in range(n):
                g[i] = g[i] + v[i]
        return g

    def _projected(self, v: list[Any], k: int) -> list[Any]:
        """v off regime k's whitening column of the sensor declared failed
        (``off_column``, as the detector's u)."""
        return v if self.out < 0 else off_column(v, self.Lp[k], self.out, self.real)

    def _sensor_bias(self, j: int, m: Sequence[Any]) -> list[Any]:
        """A unit bias of sensor j's relative residual, whitened over the
        window: sum_k count_k (column j of L_k)."""
        R = self.real
        n, B = self.n, self.block
        b = [R(0.0)] * n
        for k in range(self.n_regimes):
            c = m[n + k * B]
            if c == R(0.0):
                continue
            lk = self.Lp[k]
            v = [R(0.0)] * n
            for i in range(j, n):
                v[i] = c * lk[(i * (i + 1)) // 2 + j]
            v = self._projected(v, k)  # nonzero from j down, or from the failed sensor's row
            for i in range(j if self.out < 0 else min(j, self.out), n):
                b[i] = b[i] + v[i]
        return b

    def _fit(self, b: Sequence[Any], u: Sequence[Any], losses_only: bool) -> tuple[Any, ...]:
        """libfdi's ``fdi_signatures_fit``: |u - s b|^2 at s = b.u / b.b (0
        when b.b is 0), s >= 0 when ``losses_only`` (a fault), either sign
        otherwise (a bias); with s, b.b and b.u."""
        R = self.real
        bb = R(0.0)
        bu = R(0.0)
        for bi, ui in zip(b, u, strict=True):
            bb += bi * bi
            bu += bi * ui
        s = bu / bb if bb > R(0.0) else R(0.0)
        if losses_only and not s > R(0.0):
            s = R(0.0)
        r = R(0.0)
        for bi, ui in zip(b, u, strict=True):
            d = ui - s * bi
            r += d * d
        return r, s, bb, bu

    def fits(self, m: Sequence[Any]) -> tuple[Any, ...]:
        """Every signature's fit on the window means m: u, |u|^2, and per
        signature r, s, g, g.g and g.u."""
        return self.fits_of(list(m[: self.n]), [self._window_signature(A, m) for A in self.Ar])

    def fits_of(self, u: Sequence[Any], G_in: Sequence[Sequence[Any]]) -> tuple[Any, ...]:
        """``fits`` given the window's whitened signatures G_in (the held-out
        calibration forms them from signatures that never saw the rows)."""
        R = self.real
        u = list(u)
        energy = R(0.0)
        for v in u:
            energy += v * v
        rs: list[Any] = []
        sev: list[Any] = []
        G: list[list[Any]] = []
        ggs: list[Any] = []
        gus: list[Any] = []
        for g_in in G_in:
            g = list(g_in)
            r, sf, gg, gu = self._fit(g, u, losses_only=True)
            rs.append(r)
            sev.append(sf)
            G.append(g)
            ggs.append(gg)
            gus.append(gu)
        return u, energy, rs, sev, G, ggs, gus

    def alternative(
        self, m: Sequence[Any], u: Sequence[Any], G: Sequence[Sequence[Any]],
        ggs: Sequence[Any], gus: Sequence[Any],
    ) -> tuple[Any, int, int, Any]:  # fmt: skip
        """The least residual of the alternatives, its kind (3 a bias, 4
        two faults) and, for a bias, which (``named_sensors``) and its size:
        each watched sensor's bias, each input bias, each pair a < c of
        signatures not in one ambiguity group whose 2 x 2 least squares
        gives both severities > 0; the first of equals."""
        R = self.real
        alt_r: Any = None
        alt_kind = 0
        alt_at = 0
        alt_s: Any = R(0.0)
        for j in range(self.n):
            if j == self.out:  # no alternative: its reading is not read
                continue
            r, sj = self._fit(self._sensor_bias(j, m), u, losses_only=False)[:2]
            if alt_r is None or r < alt_r:
                alt_r, alt_kind, alt_at, alt_s = r, 3, j, sj
        for i, A in enumerate(self.Br):
            r, si = self._fit(self._window_signature(A, m), u, losses_only=False)[:2]
            if r < alt_r:
                alt_r, alt_kind, alt_at, alt_s = r, 3, self.n + i, si
        F = len(G)
        for a in range(F):
            for c in range(a + 1, F):
                if self.group_no[a] != 0 and self.group_no[a] == self.group_no[c]:
                    continue
                ac = R(0.0)
                for ga, gc in zip(G[a], G[c], strict=True):
                    ac += ga * gc
                det = ggs[a] * ggs[c] - ac * ac
                if not det > R(0.0):
                    continue
                sa = (ggs[c] * gus[a] - ac * gus[c]) / det
                sc = (ggs[a] * gus[c] - ac * gus[a]) / det
                if not (sa > R(0.0) and sc > R(0.0)):
                    continue
                r = R(0.0)
                for ga, gc, ui in zip(G[a], G[c], u, strict=True):
                    d = ui - sa * ga - sc * gc
                    r += d * d
                if r < alt_r:
                    alt_r, alt_kind = r, 4
        return alt_r, alt_kind, alt_at, alt_s

    def walk(self, means: Sequence[float]) -> Isolation:
        """Step 9 in precision ``real``, every sum from 0 in index order, as
        libfdi's ``fdi_signatures_walk`` does it: per signature the whitened
        window signature g (per regime block whose count is not 0: t = A m,
        then g += L t, L packed by rows), gg, gu, the severity s = gu / gg
        (0 when gg is 0 or s < 0), its residual r = sum (u - s g)^2; the
        first signature of least r; the margin (r_second - r_best) / |u|^2;
        the least residual r_alt of the alternatives. "unknown" (no
        division), in this order:
        unconfirmed when W (|u|^2 - r_best) < confirm_floor; a sensor bias or
        two faults when W (r_best - r_alt) > confirm_floor +
        the best's alternative_share W |u|^2; unexplained when W r_best >
        floor + the best's share W |u|^2."""
        m = [self.real(v) for v in means]
        return self.decide(m, self.fits(m))

    def decide(self, m: Sequence[Any], fits: tuple[Any, ...], rows: int = 0) -> Isolation:
        """``walk``'s decision from ``fits`` of the window means m, the window
        ``rows`` long (0: the isolation window)."""
        R = self.real
        u, energy, rs, sev, G, ggs, gus = fits
        best = 0
        for f in range(1, len(rs)):
            if rs[f] < rs[best]:
                best = f
        second = -1
        for f in range(len(rs)):
            if f != best and (second < 0 or rs[f] < rs[second]):
                second = f
        alt_r, alt_kind, alt_at, alt_s = self.alternative(m, u, G, ggs, gus)
        w = R(rows or self.window)
        margin = (rs[second] - rs[best]) / energy if second >= 0 and energy > R(0.0) else R(0.0)
        share = rs[best] / energy if energy > R(0.0) else R(1.0)
        reason = 0
        if w * (energy - rs[best]) < self.confirm:
            reason = 2
        elif w * (rs[best] - alt_r) > self.confirm + self.alt_share[best] * (w * energy):
            reason = alt_kind
        elif w * rs[best] > self.floor + self.share[best] * (w * energy):
            reason = 1
        if reason == 3 and self.names_sensors and energy >= R(SENSOR_PERSISTENCE) * m[-1]:
            # a bias that persists over the window: named, with its size (% of level)
            return Isolation(
                self.named_sensors[alt_at], (len(rs) + alt_at,), (float(share),),
                float(alt_s * R(100.0)), float(margin), None,
            )  # fmt: skip
        fault = self.part.faults[best]
        fault = UNKNOWN if reason else self.group.get(fault, fault)
        # path: the signature chosen; means: the share of |u|^2 it leaves
        return Isolation(
            fault, (best,), (float(share),), float(sev[best]), float(margin),
            UNKNOWN_REASONS[reason] if reason else None,
        )  # fmt: skip

    # ---- a whole sequence --------------------------------------------------------------
    def run_residuals(
        self,
        cols: Mapping[str, Array],
        rows: npt.NDArray[np.intp],
        n: int,
        regime: npt.NDArray[np.intp],
        z: Array,
    ) -> Array:
        """Step 7 on ``rows``: (n + regimes x block, n), NaN elsewhere."""
        out = np.full((self.width, n), np.nan)
        out[:, rows] = 0.0
        out[: self.n, rows] = z[:, rows]
        out[self.width - 1, rows] = np.sum(z[:, rows] ** 2, axis=0)
        X = np.column_stack([cols[c][rows] for c in self.det.inputs])
        if self.det.correction == "standard-day":
            X = corrected.inputs_of(X)[0]
        X = X[:, : self.nb]  # constant signatures: none of them
        Z = (X - np.asarray(self.part.lo)) / np.asarray(self.sp, dtype=np.float64)
        for j, q in enumerate(rows):
            at = self.n + int(regime[q]) * self.block
            out[at, q] = 1.0
            out[at + 1 : at + self.block, q] = Z[j]
        return out

    def refused(self, r: Array, rows: npt.NDArray[np.intp]) -> npt.NDArray[np.intp]:
        """Nothing beyond the detector's own refusals: u is already bounded."""
        return rows[:0]

    def isolate(self, r: Array, rows: npt.NDArray[np.intp]) -> Isolation:
        """Step 9 on the first ``window`` of ``rows``, summed in row order."""
        sums = [0.0] * r.shape[0]
        for i in range(r.shape[0]):
            for q in rows[: self.window]:
                sums[i] += float(r[i, q])
        return self.walk([t / self.window for t in sums])
