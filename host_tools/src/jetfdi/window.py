"""The moving window of the specification, once: a ring of the last
``window`` values (each a vector of components), its next slot and how many
it holds. libfdi's ``fdi_window.h`` is the same ring.

A window statistic is computed before the new value is committed (steps
5-6 read the state, step 8 changes it): ``sum_with`` adds the ring's last
``window - 1`` values, oldest first, and then the new one, in the
detector's precision and in the order the C adds them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass
class Ring:
    slots: list[list[Any]]  # window x components
    head: int = 0  # the next slot to write (the oldest value once full)
    count: int = 0  # values held, at most the window

    @classmethod
    def empty(cls, window: int, components: int) -> Ring:
        return cls([[0.0] * components for _ in range(window)])

    @property
    def window(self) -> int:
        return len(self.slots)

    def copy(self) -> Ring:
        return Ring([list(s) for s in self.slots], self.head, self.count)

    def full_with_one_more(self) -> bool:
        """Whether the window is full once the next value is in."""
        return self.count + 1 >= self.window

    def sum_with(self, component: int, new: Any, real: type) -> Any:
        """The window's sum of one component with ``new`` as its newest
        value: the last ``window - 1`` held, oldest first, then ``new``."""
        total = real(0.0)
        at = self.head
        for _ in range(1, self.window):
            at = (at + 1) % self.window
            total += self.slots[at][component]
        return total + new

    def push(self, values: Sequence[Any]) -> None:
        """Step 8: the new value enters; the oldest leaves once full."""
        self.slots[self.head] = list(values)
        self.head = (self.head + 1) % self.window
        self.count = min(self.count + 1, self.window)
