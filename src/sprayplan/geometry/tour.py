"""Ordering tasks that each may be flown several ways (a generalised travelling salesman
path with fixed ends).

A task is a list of variants ``(entry, exit, cost)``: indices into a table of points and
the cost of flying the task that way. Given an order, the best variant of every task
follows from a shortest path through the layers of variants (Viterbi, exact). The order
itself is found exactly when there are at most ``EXACT_TASKS`` tasks (depth-first over
orders with pruning); beyond, by nearest neighbour from the start improved with 2-opt
(reversing a stretch of the order) and or-opt (moving one task) until no move helps.
Costs are whatever the caller measures (metres of transit here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EXACT_TASKS = 7
"""Up to 7! = 5040 orders, searched with shared prefixes and pruning: well under a second."""


@dataclass(frozen=True)
class Variant:
    entry: int
    exit: int
    cost: float


class _Costs:
    """Transition costs between every pair of tasks' variants, computed once."""

    def __init__(self, tasks: list[list[Variant]], distance: np.ndarray, start: int, end: int) -> None:
        entries = [np.array([v.entry for v in t]) for t in tasks]
        exits = [np.array([v.exit for v in t]) for t in tasks]
        self.own = [np.array([v.cost for v in t]) for t in tasks]
        self.first = [distance[start, e] + c for e, c in zip(entries, self.own, strict=True)]
        self.last = [distance[x, end] for x in exits]
        self.step = [
            [distance[np.ix_(x, e)] + c for e, c in zip(entries, self.own, strict=True)] for x in exits
        ]
        self.direct = float(distance[start, end])

    def extend(self, total: np.ndarray, previous: int, task: int) -> tuple[np.ndarray, np.ndarray]:
        """Cheapest cost of ending in each variant of ``task`` after ``previous`` (whose
        variants cost ``total``), and the predecessor variant of each."""
        options = total[:, None] + self.step[previous][task]
        best = np.argmin(options, axis=0)
        return options[best, np.arange(options.shape[1])], best

    def solve(self, order: list[int]) -> tuple[float, list[int]]:
        """Cheapest total cost of ``order`` and the variant chosen for each task (Viterbi)."""
        if not order:
            return self.direct, []
        total = self.first[order[0]]
        choices = []
        for previous, task in zip(order[:-1], order[1:], strict=True):
            total, best = self.extend(total, previous, task)
            choices.append(best)
        total = total + self.last[order[-1]]
        chosen = [int(np.argmin(total))]
        for best in reversed(choices):
            chosen.append(int(best[chosen[-1]]))
        return float(total.min()), chosen[::-1]


def _exact(costs: _Costs, n: int) -> list[int]:
    """Best order by depth-first search over orders, sharing prefixes and pruning any prefix
    that already costs more than the best complete order."""
    best = [np.inf, list(range(n))]

    def search(order: list[int], total: np.ndarray, left: set[int]) -> None:
        if not left:
            cost = float((total + costs.last[order[-1]]).min())
            if cost < best[0]:
                best[0], best[1] = cost, list(order)
            return
        for task in sorted(left):
            extended = costs.first[task] if not order else costs.extend(total, order[-1], task)[0]
            if float(extended.min()) >= best[0]:
                continue
            order.append(task)
            search(order, extended, left - {task})
            order.pop()

    search([], np.empty(0), set(range(n)))
    return best[1]


def _greedy(costs: _Costs, n: int) -> list[int]:
    left = set(range(n))
    order = [min(left, key=lambda t: float(costs.first[t].min()))]
    left.remove(order[0])
    while left:
        here = order[-1]
        best = min(left, key=lambda t: float(costs.step[here][t].min()))
        order.append(best)
        left.remove(best)
    return order


def order_tasks(
    tasks: list[list[Variant]], distance: np.ndarray, start: int, end: int
) -> tuple[list[tuple[int, int]], float]:
    """Order and variants ``[(task, variant), ...]`` minimising the total cost (transit
    ``distance[a, b]`` between points plus each variant's own cost) from point ``start``
    to point ``end``, and that cost."""
    n = len(tasks)
    costs = _Costs(tasks, distance, start, end)
    if n <= EXACT_TASKS:
        order = _exact(costs, n)
        cost, choice = costs.solve(order)
        return list(zip(order, choice, strict=True)), cost
    order = _greedy(costs, n)
    cost, choice = costs.solve(order)
    improved = True
    while improved:
        improved = False
        for i in range(n - 1):
            for j in range(i + 1, n):
                candidates = [order[:i] + order[i : j + 1][::-1] + order[j + 1 :]]  # 2-opt
                moved = order[:i] + order[i + 1 : j + 1] + [order[i]] + order[j + 1 :]
                candidates.append(moved)  # or-opt: task i moved after j
                candidates.append(order[:i] + [order[j]] + order[i:j] + order[j + 1 :])  # j before i
                for candidate in candidates:
                    c, ch = costs.solve(candidate)
                    if c < cost - 1e-9:
                        order, cost, choice, improved = candidate, c, ch, True
    return list(zip(order, choice, strict=True)), cost
