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
   unless W r_f > ``unknown_floor`` + ``unknown_share`` W |u_bar|^2 (the
   noise a window mean keeps, chi-square with sensors - 1 degrees, plus the
   signatures' own mismatch, which grows with the fault): then "unknown" (a
   fault outside the set, two at once, a sensor bias). The margin is the
   runner-up's share of |u_bar|^2 minus the best's. A fault in an ambiguity
   group is named as its group (its members joined by "|").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from jetfdi import corrected
from jetfdi.bundle.residual_vector import ResidualVectorDetection
from jetfdi.bundle.signatures import PhaseSignatures
from jetfdi.detector.fault_tree import Isolation
from jetfdi.detector.residual_vector import unpack
from jetfdi.normalisation import span

Array = npt.NDArray[np.float64]
UNKNOWN = "unknown"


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
        self, part: PhaseSignatures, real: type, detection: ResidualVectorDetection
    ) -> None:
        self.part = part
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
        self.group = {f: "|".join(g) for g in part.ambiguity for f in g}

    def columns(self) -> list[str]:
        return list(self.det.inputs)

    def new_state(self) -> SignatureState:
        return SignatureState(sums=[0.0] * (self.n + self.n_regimes * self.block))

    def _inputs(self, x: Mapping[str, float]) -> list[float]:
        R = self.real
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
        for i, z in enumerate(self._inputs(x)):
            out[at + 1 + i] = z
        return out

    def commit(self, st: SignatureState, r: Sequence[float]) -> None:
        assert st.sums is not None
        for i, v in enumerate(r):
            st.sums[i] += v
        st.collected += 1
        if st.collected == self.window:
            st.isolation = self.walk([t / self.real(self.window) for t in st.sums])

    def walk(self, means: Sequence[float]) -> Isolation:
        """Step 9 (in double: once per isolation, not per snapshot)."""
        m = np.asarray(means, dtype=np.float64)
        u = m[: self.n]
        energy = float(u @ u)
        shares, sev = [], []
        for A in self.A:
            g = np.zeros(self.n)
            for k in range(self.n_regimes):
                blk = m[self.n + k * self.block : self.n + (k + 1) * self.block]
                if blk[0] != 0.0:
                    g += self.L[k] @ (A @ blk)
            gg = float(g @ g)
            s = max(0.0, float(g @ u) / gg) if gg > 0 else 0.0
            r = u - s * g
            shares.append(float(r @ r) / energy if energy > 0 else 1.0)
            sev.append(s)
        order = np.argsort(shares, kind="stable")
        best = int(order[0])
        margin = float(shares[int(order[1])] - shares[best]) if len(order) > 1 else 1.0
        fault = self.part.faults[best]
        w = float(self.window)
        bound = self.part.unknown_floor + self.part.unknown_share * w * energy
        fault = UNKNOWN if shares[best] * w * energy > bound else self.group.get(fault, fault)
        return Isolation(fault, (), (float(shares[best]),), sev[best], margin)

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
        out = np.full((self.n + self.n_regimes * self.block, n), np.nan)
        out[:, rows] = 0.0
        out[: self.n, rows] = z[:, rows]
        X = np.column_stack([cols[c][rows] for c in self.det.inputs])
        if self.det.correction == "standard-day":
            X = corrected.inputs_of(X)[0]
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
        sums = [0.0] * r.shape[0]
        for i in range(r.shape[0]):
            for q in rows[: self.window]:
                sums[i] += float(r[i, q])
        return self.walk([t / self.window for t in sums])
