"""Ordering tasks that each may be flown several ways (a generalised travelling salesman
path with fixed ends).

A task is a list of variants ``(entry, exit, cost)``: indices into a table of points and
the cost of flying the task that way. Given an order, the best variant of every task
follows from a shortest path through the layers of variants (Viterbi, exact). The order
itself is found exactly when there are at most ``EXACT_TASKS`` tasks (Held-Karp dynamic
programming over the sets of tasks flown); beyond, by nearest neighbour from the start
improved with 2-opt (reversing a stretch of the order) and or-opt (moving one task), the
best move at a time, until no move helps.
Costs are whatever the caller measures (metres of transit here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EXACT_TASKS = 9
"""Up to 9 tasks (of up to four variants each) the dynamic programme takes about 5 ms;
each task more doubles it."""
LOCAL_STARTS = 2
"""Beyond, the local search starts from the nearest-neighbour orders that begin with each
of the tasks this many nearest the start, and the best result is kept."""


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


def _exact(
    tasks: list[list[Variant]], distance: np.ndarray, start: int, end: int
) -> tuple[list[int], list[int]]:
    """Best order and variants by dynamic programming over the sets of tasks flown
    (Held-Karp with each task's variants as its states), one layer of set sizes at a time.

    ``best[s, v]``: least cost of flying the tasks of set ``s`` from ``start``, ending with
    variant ``v`` (flattened over all tasks), its task last."""
    task_of = np.array([t for t, variants in enumerate(tasks) for _ in variants])
    entry = np.array([v.entry for variants in tasks for v in variants])
    exit_ = np.array([v.exit for variants in tasks for v in variants])
    own = np.array([v.cost for variants in tasks for v in variants])
    bit = 1 << task_of
    step = distance[np.ix_(exit_, entry)] + own[None, :]
    step[task_of[:, None] == task_of[None, :]] = np.inf
    n, count = len(tasks), len(own)
    sets = np.arange(1 << n)
    size = np.array([bin(s).count("1") for s in sets])
    best = np.full((1 << n, count), np.inf)
    parent = np.full((1 << n, count), -1)
    best[bit, np.arange(count)] = distance[start, entry] + own
    for k in range(1, n):
        layer = sets[size == k]
        options = best[layer][:, :, None] + step[None, :, :]  # (sets, from, to)
        via = np.argmin(options, axis=1)
        cost = np.take_along_axis(options, via[:, None, :], axis=1)[:, 0]
        fresh = (layer[:, None] & bit[None, :]) == 0
        rows, to = np.nonzero(fresh)
        target = layer[rows] | bit[to]
        best[target, to] = cost[rows, to]
        parent[target, to] = via[rows, to]
    full = (1 << n) - 1
    last = int(np.argmin(best[full] + distance[exit_, end]))
    chosen, here, left = [], last, full
    while here >= 0:
        chosen.append(here)
        here, left = int(parent[left, here]), left & ~int(bit[here])
    chosen.reverse()
    first_of = np.concatenate([[0], np.cumsum([len(v) for v in tasks])])
    return [int(task_of[v]) for v in chosen], [int(v - first_of[task_of[v]]) for v in chosen]


def _greedy(costs: _Costs, n: int, first: int | None = None) -> list[int]:
    """Nearest neighbour from the start (beginning with task ``first`` if given)."""
    left = set(range(n))
    order = [min(left, key=lambda t: float(costs.first[t].min())) if first is None else first]
    left.remove(order[0])
    while left:
        here = order[-1]
        best = min(left, key=lambda t: float(costs.step[here][t].min()))
        order.append(best)
        left.remove(best)
    return order


def _moves(n: int) -> np.ndarray:
    """``(M, n)``: every order one move away from ``range(n)``: a stretch ``i..j`` reversed
    (2-opt), task ``i`` moved after ``j`` or task ``j`` moved before ``i`` (or-opt)."""
    rows = []
    base = list(range(n))
    for i in range(n - 1):
        for j in range(i + 1, n):
            rows.append(base[:i] + base[i : j + 1][::-1] + base[j + 1 :])
            rows.append(base[:i] + base[i + 1 : j + 1] + [base[i]] + base[j + 1 :])
            rows.append(base[:i] + [base[j]] + base[i:j] + base[j + 1 :])
    return np.array(rows)


def _local_search(
    tasks: list[list[Variant]], distance: np.ndarray, start: int, end: int, order: list[int]
) -> tuple[list[int], float]:
    """``order`` improved by the best of all 2-opt and or-opt moves at a time until none
    helps; every move's cost is found at once (Viterbi over a batch of orders, each task's
    variants padded to the most any task has)."""
    n, width = len(tasks), max(len(t) for t in tasks)
    entry = np.zeros((n, width), int)
    exit_ = np.zeros((n, width), int)
    own = np.full((n, width), np.inf)
    for t, variants in enumerate(tasks):
        entry[t, : len(variants)] = [v.entry for v in variants]
        exit_[t, : len(variants)] = [v.exit for v in variants]
        own[t, : len(variants)] = [v.cost for v in variants]
    first = distance[start][entry] + own  # (task, variant)
    last = distance[exit_, end]
    step = distance[exit_[:, None, :, None], entry[None, :, None, :]] + own[None, :, None, :]

    def costs(orders: np.ndarray) -> np.ndarray:
        total = first[orders[:, 0]]
        for k in range(1, n):
            total = (total[:, :, None] + step[orders[:, k - 1], orders[:, k]]).min(axis=1)
        return (total + last[orders[:, -1]]).min(axis=1)

    moves = _moves(n)
    order_array = np.array(order)
    cost = float(costs(order_array[None])[0])
    while True:
        candidates = order_array[moves]
        found = costs(candidates)
        k = int(np.argmin(found))
        if found[k] >= cost - 1e-9:
            return [int(t) for t in order_array], cost
        order_array, cost = candidates[k], float(found[k])


def order_tasks(
    tasks: list[list[Variant]], distance: np.ndarray, start: int, end: int
) -> tuple[list[tuple[int, int]], float]:
    """Order and variants ``[(task, variant), ...]`` minimising the total cost (transit
    ``distance[a, b]`` between points plus each variant's own cost) from point ``start``
    to point ``end``, and that cost."""
    n = len(tasks)
    costs = _Costs(tasks, distance, start, end)
    if n == 0:
        return [], costs.direct
    if n <= EXACT_TASKS:
        order, _ = _exact(tasks, distance, start, end)
    else:
        nearest = np.argsort([float(f.min()) for f in costs.first])[:LOCAL_STARTS]
        order = min(
            (_local_search(tasks, distance, start, end, _greedy(costs, n, int(t))) for t in nearest),
            key=lambda found: found[1],
        )[0]
    cost, choice = costs.solve(order)
    return list(zip(order, choice, strict=True)), cost
