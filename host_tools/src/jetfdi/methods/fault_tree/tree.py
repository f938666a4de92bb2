"""The fault tree from signature correlation (thesis 4.1.2, 4.2.1): the
first part of isolation (issue 8). The fault indices, their thresholds and
the tree walk join it next.

1. Signatures (eq. 4.2.1): for each fault and each engine variable, the
   change against the healthy engine at the same operating points, one
   vector of changes per (fault, variable).
2. Per variable, the correlation matrix of those vectors across the faults
   (Table 4.1); rounded to 1 where a correlation exceeds ``threshold``
   (0.8, as the thesis), else 0 (Table 4.2); summed over the variables into
   the count matrix of highly correlated variables per fault pair (Table 4.3).
3. The binary tree, built top down: each node splits its faults into two
   classes of equal size (or sizes differing by one) so that the count of
   highly correlated variables *within* the classes is largest, which keeps
   look-alike faults together near the root, as the thesis asks, where its
   own tree was drawn by hand. All balanced splits are tried (35 for eight
   faults); ties go to the first in fault order, so the tree is a function
   of the data alone.

Step 1 is ``jetfdi.fault_effects`` (the baselines and the isolation data
check read it too). Healthy twins: the simulator gives them exactly (the same operating points
with and without the fault). Rows from elsewhere (flight records) have no
twin; each variable's healthy value at a faulty row's operating point is
then predicted by a least-squares quadratic in the operating conditions
fitted to the healthy rows (``healthy_reference``), and the change is the
reading minus that prediction. A test checks the two agree on simulated
data.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from jetfdi.fault_effects import Signatures
from jetfdi.snapshots import MEASURED_SENSORS

Array = npt.NDArray[np.float64]
# The thesis's 10 engine variables are MEASURED_SENSORS: every sensor but
# fuel flow, an input (OPERATING_CONDITIONS).
THRESHOLD = 0.8


# ---- correlation ---------------------------------------------------------------------
def correlation(sig: Signatures, variable: str) -> Array:
    """Table 4.1: correlation of the change of ``variable`` across faults."""
    M = np.array([sig.changes[f][variable] for f in sig.faults])
    sd = M.std(axis=1)
    M = (M - M.mean(axis=1, keepdims=True)) / np.where(sd > 0, sd, 1.0)[:, None]
    C: Array = (M @ M.T) / M.shape[1]
    C[sd == 0, :] = 0.0
    C[:, sd == 0] = 0.0
    np.fill_diagonal(C, 1.0)
    return C


def counts(sig: Signatures, threshold: float = THRESHOLD) -> Array:
    """Table 4.3: for each fault pair, the number of variables whose change
    correlates above ``threshold`` (Table 4.2 rounded, summed)."""
    total = np.zeros((len(sig.faults), len(sig.faults)), dtype=np.int64)
    for v in MEASURED_SENSORS:
        total += (correlation(sig, v) > threshold).astype(np.int64)
    out: Array = total.astype(np.float64)
    return out


# ---- the tree -------------------------------------------------------------------------
@dataclass(frozen=True)
class Node:
    """A split of ``faults`` into class A and class B; children by index
    into the tree's node list (None where the class is a single fault)."""

    faults: tuple[str, ...]
    a: tuple[str, ...]
    b: tuple[str, ...]
    child_a: int | None
    child_b: int | None


def _best_split(members: Sequence[int], C: Array) -> tuple[tuple[int, ...], tuple[int, ...]]:
    n = len(members)
    best: tuple[float, tuple[int, ...], tuple[int, ...]] | None = None
    for a in itertools.combinations(members, n // 2):
        if n % 2 == 0 and members[0] not in a:
            continue  # each split once
        b = tuple(m for m in members if m not in a)
        within = sum(C[i, j] for g in (a, b) for i, j in itertools.combinations(g, 2))
        if best is None or within > best[0]:
            best = (within, a, b)
    assert best is not None
    return best[1], best[2]


def build_tree(faults: Sequence[str], C: Array) -> list[Node]:
    """Balanced binary tree, top down, breadth first; node 0 is the root."""
    nodes: list[Node] = []
    queue: list[tuple[tuple[int, ...], int | None, str]] = [(tuple(range(len(faults))), None, "")]
    while queue:  # bounded: each split makes two strictly smaller sets
        members, parent, side = queue.pop(0)
        a, b = _best_split(members, C)
        idx = len(nodes)
        nodes.append(
            Node(
                tuple(faults[i] for i in members),
                tuple(faults[i] for i in a),
                tuple(faults[i] for i in b),
                None,
                None,
            )
        )
        if parent is not None:
            p = nodes[parent]
            nodes[parent] = Node(
                p.faults,
                p.a,
                p.b,
                idx if side == "a" else p.child_a,
                idx if side == "b" else p.child_b,
            )
        for part, s in ((a, "a"), (b, "b")):
            if len(part) > 1:
                queue.append((part, idx, s))
    return nodes


def describe(nodes: Sequence[Node]) -> str:
    """The tree as text, one line per node: R<i>: {A} vs {B}."""
    lines = []
    for i, nd in enumerate(nodes):
        lines.append(f"R{i + 1}: {{{', '.join(nd.a)}}} vs {{{', '.join(nd.b)}}}")
    return "\n".join(lines)
