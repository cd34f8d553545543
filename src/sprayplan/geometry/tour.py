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
WHOLE_ORDERS_TASKS = 20
"""Up to this many tasks every candidate order is costed whole (fewer numpy calls); beyond,
each move only over its changed stretch (2.3 times faster on 45 tasks)."""


@dataclass(frozen=True)
class Variant:
    entry: int
    exit: int
    cost: float


class _Costs:
    """Transition costs between every pair of tasks' variants, computed once, each task's
    variants padded (with infinite cost) to the most any task has: ``first[t, v]`` from the
    start into variant ``v`` of task ``t`` and through it, ``step[a, b, v, w]`` from the
    exit of ``a``'s variant ``v`` into ``b``'s variant ``w`` and through it, ``last[t, v]``
    from its exit to the end."""

    def __init__(self, tasks: list[list[Variant]], distance: np.ndarray, start: int, end: int) -> None:
        n, width = len(tasks), max((len(t) for t in tasks), default=0)
        self.counts = np.array([len(t) for t in tasks], int)
        entry = np.zeros((n, width), int)
        exit_ = np.zeros((n, width), int)
        own = np.full((n, width), np.inf)
        for t, variants in enumerate(tasks):
            entry[t, : len(variants)] = [v.entry for v in variants]
            exit_[t, : len(variants)] = [v.exit for v in variants]
            own[t, : len(variants)] = [v.cost for v in variants]
        exit_cost = np.where(np.isfinite(own), 0.0, np.inf)  # nothing leaves a padded variant
        self.first = distance[start][entry] + own
        self.last = distance[exit_, end] + exit_cost
        self.step = (
            distance[exit_[:, None, :, None], entry[None, :, None, :]]
            + exit_cost[:, None, :, None]
            + own[None, :, None, :]
        )
        self.direct = float(distance[start, end])

    def extend(self, total: np.ndarray, previous: int, task: int) -> tuple[np.ndarray, np.ndarray]:
        """Cheapest cost of ending in each variant of ``task`` after ``previous`` (whose
        variants cost ``total``), and the predecessor variant of each."""
        options = total[:, None] + self.step[previous, task]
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


def _exact(costs: _Costs) -> list[int]:
    """Best order by dynamic programming over the sets of tasks flown (Held-Karp with each
    task's variants as its states), one layer of set sizes at a time.

    ``best[s, v]``: least cost of flying the tasks of set ``s`` from the start, ending with
    variant ``v`` (flattened over all tasks), its task last."""
    task_of, variant_of = np.nonzero(np.arange(costs.first.shape[1])[None, :] < costs.counts[:, None])
    bit = 1 << task_of
    step = costs.step[task_of[:, None], task_of[None, :], variant_of[:, None], variant_of[None, :]]
    step[task_of[:, None] == task_of[None, :]] = np.inf
    n, count = len(costs.counts), len(task_of)
    sets = np.arange(1 << n)
    size = np.array([bin(s).count("1") for s in sets])
    best = np.full((1 << n, count), np.inf)
    parent = np.full((1 << n, count), -1)
    best[bit, np.arange(count)] = costs.first[task_of, variant_of]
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
    here, left, chosen = int(np.argmin(best[full] + costs.last[task_of, variant_of])), full, []
    while here >= 0:
        chosen.append(int(task_of[here]))
        here, left = int(parent[left, here]), left & ~int(bit[here])
    return chosen[::-1]


def _greedy(costs: _Costs, n: int, first: int | None = None) -> list[int]:
    """Nearest neighbour from the start (beginning with task ``first`` if given)."""
    left = set(range(n))
    order = [min(left, key=lambda t: float(costs.first[t].min())) if first is None else first]
    left.remove(order[0])
    while left:
        here = order[-1]
        best = min(left, key=lambda t: float(costs.step[here, t].min()))
        order.append(best)
        left.remove(best)
    return order


def _moves(n: int) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """The moves of an order of ``n`` tasks, each changing only positions ``i..j``: the
    stretch reversed (2-opt), task ``i`` moved after ``j``, task ``j`` moved before ``i``
    (or-opt). Returns ``i``, ``j`` and, per move, the positions whose tasks fill ``i..j``
    afterwards."""
    firsts, lasts, spans = [], [], []
    for i in range(n - 1):
        for j in range(i + 1, n):
            stretch = list(range(i, j + 1))
            for span in (stretch[::-1], stretch[1:] + stretch[:1], stretch[-1:] + stretch[:-1]):
                firsts.append(i)
                lasts.append(j)
                spans.append(np.array(span))
    return np.array(firsts, int), np.array(lasts, int), spans


def _min_plus(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched min-plus products ``c[k, v, w] = min_u a[k, v, u] + b[k, u, w]``, one ``u``
    at a time (this and the two below): twice as fast as reducing a sum one dimension
    larger over its inner axis, and exactly the same numbers."""
    found = a[:, :, 0, None] + b[:, None, 0, :]
    for u in range(1, a.shape[2]):
        np.minimum(found, a[:, :, u, None] + b[:, None, u, :], out=found)
    return found


def _through(vector: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """Batched ``c[k, w] = min_u vector[k, u] + matrix[k, u, w]``."""
    found = vector[:, 0, None] + matrix[:, 0, :]
    for u in range(1, matrix.shape[1]):
        np.minimum(found, vector[:, u, None] + matrix[:, u, :], out=found)
    return found


def _onto(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """Batched ``c[k, v] = min_w matrix[k, v, w] + vector[k, w]``."""
    found = matrix[:, :, 0] + vector[:, 0, None]
    for w in range(1, matrix.shape[2]):
        np.minimum(found, matrix[:, :, w] + vector[:, w, None], out=found)
    return found


def _stretch_matrices(step: np.ndarray, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``forward[L, i]`` and ``backward[L, i]``: least costs (variant to variant, ``W x W``)
    of flying the ``L`` tasks at positions ``i .. i + L - 1`` of order ``o`` forwards, and
    backwards (from position ``i + L - 1`` down to ``i``), each from the one before; ``L = 1``
    is no transit (0 on the diagonal)."""
    n, width = len(o), step.shape[-1]
    none = np.full((width, width), np.inf)
    np.fill_diagonal(none, 0.0)
    forward = np.full((n + 1, n, width, width), np.inf)
    backward = np.full((n + 1, n, width, width), np.inf)
    forward[1] = backward[1] = none
    ahead, back = step[o[:-1], o[1:]], step[o[1:], o[:-1]]  # position p to p + 1, and p + 1 to p
    for length in range(2, n + 1):
        count = n - length + 1
        links = ahead[length - 2 : length - 2 + count]
        forward[length, :count] = _min_plus(forward[length - 1, :count], links)
        backward[length, :count] = _min_plus(backward[length - 1, 1 : 1 + count], back[:count])
    return forward, backward


def stretch_move_costs(
    costs: _Costs, o: np.ndarray, i_of: np.ndarray, j_of: np.ndarray
) -> tuple[float, np.ndarray]:
    """The cost of order ``o`` and of every move of :func:`_moves` (``i_of``, ``j_of``; three
    per stretch ``i..j``: reversed, task ``i`` moved after ``j``, task ``j`` moved before
    ``i``), each from the least costs of reaching every variant before the stretch and of
    finishing from every variant after it (Viterbi forwards and backwards) and the stretch's
    own cost, taken from matrices of every stretch's forward and backward costs built once
    per order (min-plus products, ``O(n^2 W^3)``)."""
    first, last, step = costs.first, costs.last, costs.step
    n, width = first.shape
    ahead = np.empty((n, width))  # least cost up to and including position p, per variant
    ahead[0] = first[o[0]]
    for p in range(1, n):
        ahead[p] = (ahead[p - 1][:, None] + step[o[p - 1], o[p]]).min(axis=0)
    behind = np.empty((n, width))  # least cost after position p to the end, per variant
    behind[-1] = last[o[-1]]
    for p in range(n - 2, -1, -1):
        behind[p] = (step[o[p], o[p + 1]] + behind[p + 1][None, :]).min(axis=1)
    forward, backward = _stretch_matrices(step, o)
    i, j = i_of[0::3], j_of[0::3]  # one per stretch; its three moves follow one another
    length = j - i + 1
    before, after = np.maximum(i - 1, 0), np.minimum(j + 1, n - 1)

    def entering(task: np.ndarray) -> np.ndarray:
        """Least cost of arriving in each variant of ``task`` at position ``i``."""
        return np.where((i == 0)[:, None], first[task], _through(ahead[before], step[o[before], task]))

    def leaving(task: np.ndarray) -> np.ndarray:
        """Least cost of finishing from each variant of ``task`` at position ``j``."""
        return np.where((j == n - 1)[:, None], last[task], _onto(step[task, o[after]], behind[after]))

    swapped = step[o[j], o[i]]
    reversed_ = _through(entering(o[j]), backward[length, i])
    moved_after = _through(_through(entering(o[i + 1]), forward[length - 1, i + 1]), swapped)
    moved_before = _through(_through(entering(o[j]), swapped), forward[length - 1, i])
    found = np.empty(len(i_of))
    found[0::3] = (reversed_ + leaving(o[i])).min(axis=1)
    found[1::3] = (moved_after + leaving(o[i])).min(axis=1)
    found[2::3] = (moved_before + leaving(o[j - 1])).min(axis=1)
    return float((ahead[-1] + last[o[-1]]).min()), found


def _local_search(costs: _Costs, order: list[int]) -> tuple[list[int], float]:
    """``order`` improved by the best 2-opt or or-opt move at a time until none helps.
    Every move is costed at once: up to :data:`WHOLE_ORDERS_TASKS` tasks as whole orders
    (Viterbi over a batch of orders); beyond, the cheapest ways to reach each variant before
    the changed stretch and to finish from each variant after it are kept for the current
    order (Viterbi forwards and backwards), so a move costs only its stretch."""
    first, last, step = costs.first, costs.last, costs.step
    n = first.shape[0]
    i_of, j_of, spans = _moves(n)
    whole = np.tile(np.arange(n), (len(spans), 1))  # each move as the positions of its order
    for m, span in enumerate(spans):
        whole[m, i_of[m] : j_of[m] + 1] = span

    def whole_costs(orders: np.ndarray) -> np.ndarray:
        total = first[orders[:, 0]]
        for k in range(1, n):
            total = _through(total, step[orders[:, k - 1], orders[:, k]])
        return (total + last[orders[:, -1]]).min(axis=1)

    def move_costs(o: np.ndarray) -> tuple[float, np.ndarray]:
        if n <= WHOLE_ORDERS_TASKS:  # fewer, larger numpy calls: every candidate order whole
            return float(whole_costs(o[None])[0]), whole_costs(o[whole])
        return stretch_move_costs(costs, o, i_of, j_of)

    current = np.array(order)
    while True:
        cost, found = move_costs(current)
        k = int(np.argmin(found))
        if found[k] >= cost - 1e-9:
            return [int(t) for t in current], cost
        changed = current.copy()
        changed[i_of[k] : j_of[k] + 1] = current[spans[k]]
        current = changed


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
        order = _exact(costs)
    else:
        nearest = np.argsort(costs.first.min(axis=1))[:LOCAL_STARTS]
        order = min(
            (_local_search(costs, _greedy(costs, n, int(t))) for t in nearest), key=lambda found: found[1]
        )[0]
    cost, choice = costs.solve(order)
    return list(zip(order, choice, strict=True)), cost
