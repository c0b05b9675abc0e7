"""Planning on the learnt tabular model (thesis §2.1.2, eq. 2.5).

Both planners keep one Q table per reward term of eq. 2.8 (environment reward,
novelty, gaze), as the original planner did, so the chosen action's Q splits
into the three drives (Figure 2.5); their sum is the Q that chooses actions.
They share one interface: ``plan(models, rewards, states)`` takes each trial's
model, the rewards (``rewards.of(trial, pairs)`` gives (pairs, 3 terms),
``rewards.at(pairs)`` one pair per trial) and each trial's current state,
updates the trial's tables and returns the per-term Q of every action at the
current state.

- :class:`ValueIteration` solves the expected model (to a tolerance, within a
  budget of sweeps) on the states the model can reach from the current one,
  warm-started from the previous step's tables: what UCT converges to.
- :class:`UCT` runs a fixed number of rollouts per real step with λ-returns
  (eq. 2.5) and the UCB1 action choice of TEXPLORE's planner, for all trials
  at once (one rollout step of every trial is one array operation).
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from devrl.gaze.environment import N_ACTIONS
from devrl.runs.validation import check_float, check_int

TERMS = ("reward", "novelty", "gaze")
#: Predicted probabilities below this are rounding left by incremental updates.
SUPPORT = 1e-9
#: Next states kept per (state, action) in value iteration's expected model.
SUCCESSORS = 16


def transition_entries(marginals, strides, limit: int = SUCCESSORS):
    """(row, next state, probability) of the products of the per-feature next-value distributions.

    The distributions are ``marginals[f]`` (rows, values of f), the state index being
    Σ_f value_f · strides[f]. Rows whose features are all certain (most, once the
    trees have learnt) take a fast path with one successor. An uncertain early
    model can spread a pair over hundreds of next states: each row keeps its
    ``limit`` most likely ones, renormalised (exact up to ``limit``)."""
    support = [m > SUPPORT for m in marginals]
    certain = np.logical_and.reduce([s.sum(1) == 1 for s in support])
    rows = np.flatnonzero(certain)
    index = sum(m[rows].argmax(1) * stride for m, stride in zip(marginals, strides))
    prob = np.ones(len(rows))
    uncertain = np.flatnonzero(~certain)
    if len(uncertain):
        more = _expanded([m[uncertain] for m in marginals], [s[uncertain] for s in support], strides,
                         limit)
        rows = np.concatenate([rows, uncertain[more[0]]])
        index, prob = np.concatenate([index, more[1]]), np.concatenate([prob, more[2]])
    return rows, np.asarray(index, dtype=np.int64), prob


class Transitions:
    """One trial's (pairs, states) transition matrix, and its restriction to the reachable states.

    The matrix is rebuilt row by row: only the pairs whose predictions changed are expanded
    again. The restriction is to the states the model says can be reached from a given state."""

    def __init__(self, space):
        self.space = space
        self.entries = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
        self.matrix = None
        self.closure = None  # (reachable states, their pairs, the matrix among them)

    def update(self, model) -> sparse.csr_matrix:
        changed = model.take_changed()
        if self.matrix is None:
            changed = np.arange(self.space.n * N_ACTIONS)
        if len(changed):
            rows, index, prob = self.entries
            keep = ~np.isin(rows, changed)
            new = transition_entries([m[changed] for m in model.marginals], self.space.strides)
            self.entries = (np.concatenate([rows[keep], changed[new[0]]]),
                            np.concatenate([index[keep], new[1]]), np.concatenate([prob[keep], new[2]]))
            self.matrix = sparse.csr_matrix((self.entries[2], self.entries[:2]),
                                            shape=(self.space.n * N_ACTIONS, self.space.n))
            self.closure = None
        return self.matrix

    def reachable(self, state: int):
        """The states reachable from ``state`` under the model, their pairs, and the matrix among them.

        The states are found breadth first over the matrix's non-zero entries; the matrix
        restricted to them is a closed sub-MDP, so the value of ``state`` is exact on it."""
        if self.closure is None or not self.closure[3][state]:
            rows, index, _ = self.entries
            graph = sparse.csr_matrix((np.ones(len(rows)), (rows // N_ACTIONS, index)),
                                      shape=(self.space.n, self.space.n))
            states = np.sort(csgraph.breadth_first_order(graph, state, return_predecessors=False))
            pairs = (states[:, None] * N_ACTIONS + np.arange(N_ACTIONS)).ravel()
            inside = np.zeros(self.space.n, dtype=bool)
            inside[states] = True
            self.closure = (states, pairs, self.matrix[pairs][:, states], inside)
        return self.closure[:3]


def _expanded(marginals, support, strides, limit: int):
    """(row, next state, probability) of the non-zero products, row by row.

    Only the ``limit`` most likely per row are kept, renormalised."""
    pairs = len(marginals[0])
    rows, index, prob = np.arange(pairs), np.zeros(pairs, dtype=np.int64), np.ones(pairs)
    for marginal, nonzero, stride in zip(marginals, support, strides):
        nz_row, nz_value = np.nonzero(nonzero)
        per_row = np.bincount(nz_row, minlength=pairs)
        first = np.cumsum(per_row) - per_row
        repeat = per_row[rows]
        entry = np.repeat(np.arange(len(rows)), repeat)
        within = np.arange(len(entry)) - np.repeat(np.cumsum(repeat) - repeat, repeat)
        j = first[rows[entry]] + within
        rows, index = rows[entry], index[entry] + nz_value[j] * stride
        prob = prob[entry] * marginal[nz_row[j], nz_value[j]]
        rows, index, prob = _most_likely(rows, index, prob, limit)
    return rows, index, prob / np.bincount(rows, prob, minlength=pairs)[rows]


def _most_likely(rows, index, prob, limit: int):
    """The ``limit`` most probable entries of each row (rows stay grouped)."""
    counts = np.bincount(rows)
    if counts.max() <= limit:
        return rows, index, prob
    order = np.lexsort((-prob, rows))
    rows, index, prob = rows[order], index[order], prob[order]
    rank = np.arange(len(rows)) - (np.cumsum(counts) - counts)[rows]
    keep = rank < limit
    return rows[keep], index[keep], prob[keep]


def greedy(total: np.ndarray, rng: np.random.Generator) -> int:
    """argmax of ``total`` with ties (within 1e-9) broken at random."""
    best = np.flatnonzero(total >= total.max() - 1e-9)
    return int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])


class ValueIteration:
    """Warm-started value iteration on each trial's expected tabular model.

    A sweep is Q_k ← R_k + γ T Q_k(·, π) for the three terms k, π greedy in
    Q = Σ_k Q_k. Each real step runs sweeps until Q moves less than
    ``tolerance`` or ``sweeps`` were run: the budget of an anytime planner, as
    UCT's rollouts are; the tables carry over to the next step.
    """

    def __init__(self, trials: int, space, gamma: float = 0.9, tolerance: float = 1e-3,
                 sweeps: int = 200):
        self.space, self.gamma = space, check_float("gamma", gamma, low=0.0, high=0.999999)
        self.tolerance = check_float("tolerance", tolerance, low=0.0)
        self.budget = check_int("sweeps", sweeps, low=1)
        pairs = space.n * N_ACTIONS
        self.q = np.zeros((trials, pairs, len(TERMS)))
        self.total = np.zeros((trials, pairs))
        self.transitions = [Transitions(space) for _ in range(trials)]
        self.sweeps = np.zeros(trials, dtype=np.int64)  # sweeps of the last plan, per trial

    def plan(self, models, rewards, states) -> np.ndarray:
        out = np.empty((len(models), N_ACTIONS, len(TERMS)))
        ones = np.ones(len(TERMS))
        for t, (model, state) in enumerate(zip(models, states)):
            self.transitions[t].update(model)
            reach, pairs, matrix = self.transitions[t].reachable(state)
            q, total, reward = self.q[t, pairs], self.total[t, pairs], rewards.of(t, pairs)
            first_pair = np.arange(len(reach)) * N_ACTIONS
            for sweep in range(1, self.budget + 1):  # noqa: B007 — the count is kept after
                policy = total.reshape(len(reach), N_ACTIONS).argmax(1)
                q = reward + self.gamma * (matrix @ q[first_pair + policy])
                updated = q @ ones
                moved = np.abs(updated - total).max()
                total = updated
                if moved < self.tolerance:
                    break
            self.q[t, pairs], self.total[t, pairs], self.sweeps[t] = q, total, sweep
            out[t] = self.q[t, state * N_ACTIONS:(state + 1) * N_ACTIONS]
        return out


class UCT:
    """TEXPLORE's UCT planner with λ-returns (eq. 2.5), ``rollouts`` per real step.

    From the current state each rollout picks actions by UCB1,
    Q(s,a) + c √(log n(s) / n(s,a)) with c = 2·max(reward range, 1)/(1 − γ) and
    the counts starting at 1 (TEXPLORE's ``selectUCTAction``), samples each
    feature's next value from the model, and stops after ``depth`` steps.
    Backing up, a pair moves towards its λ-return
    G_i = R_i + γ((1 − λ) max_a Q(s_{i+1}, a) + λ G_{i+1}) with the step size
    10/(n(s,a) + 10), and its counts grow, only at the first occurrence of its
    state on the rollout's path (TEXPLORE's ``visited`` guard: a repeated state
    passes R_i + γ G_{i+1} on unchanged). When a trial's model changes, its counts
    are capped at 10 per action (TEXPLORE's ``resetUCTCounts``: less confidence in
    Q-values planned on the old model). Tables start near 0 and persist across steps.
    """

    #: TEXPLORE's ``MIN_VISITS``: the count per action kept when the model changes.
    RESET_VISITS = 10

    def __init__(self, trials: int, space, rng_list, rollouts: int = 20, depth: int = 100,
                 gamma: float = 0.9, lam: float = 0.1, reward_range: float = 1.0):
        self.space, self.rngs = space, rng_list
        self.rollouts = check_int("rollouts", rollouts, low=1)
        self.depth = check_int("depth", depth, low=1)
        self.gamma = check_float("gamma", gamma, low=0.0, high=0.999999)
        self.lam = check_float("lam", lam, low=0.0, high=1.0)
        self.c = 2 * max(check_float("reward_range", reward_range, low=0.0), 1.0) / (1 - gamma)
        pairs = space.n * N_ACTIONS
        self.q = np.stack([g.uniform(0, 1e-6, (pairs, len(TERMS))) for g in rng_list])
        self.n_pair = np.ones((trials, pairs))
        self.n_state = np.ones((trials, space.n))

    def _cumulative(self, models):
        """Per trial and feature, the cumulative next-value distributions (trials, pairs, values)."""
        return [np.stack([np.cumsum(m.marginals[f], 1) for m in models])
                for f in range(len(self.space.sizes))]

    def _reset_counts(self, models) -> None:
        """Cap the counts of every trial whose model changed since its last plan."""
        for t, model in enumerate(models):
            if len(model.take_changed()):
                np.minimum(self.n_pair[t], self.RESET_VISITS, out=self.n_pair[t])
                np.minimum(self.n_state[t], self.RESET_VISITS * N_ACTIONS, out=self.n_state[t])

    def plan(self, models, rewards, states) -> np.ndarray:
        trials = np.arange(len(models))
        self._reset_counts(models)
        cumulative = self._cumulative(models)
        states = np.asarray(states)
        for _ in range(self.rollouts):
            path_pairs, path_states, s = [], [states], states.copy()
            for _ in range(self.depth):
                u = np.stack([g.random(N_ACTIONS + len(cumulative)) for g in self.rngs])
                pair = self._choose(trials, s, u[:, :N_ACTIONS])
                u = u[:, N_ACTIONS:]
                s_next = np.zeros_like(s)
                for f, cum in enumerate(cumulative):
                    value = (cum[trials, pair] < u[:, f:f + 1] * cum[trials, pair, -1:]).sum(1)
                    s_next += np.minimum(value, cum.shape[-1] - 1) * self.space.strides[f]
                path_pairs.append(pair)
                path_states.append(s_next)
                s = s_next
            self._back_up(trials, rewards, path_pairs, path_states)
        return self.q.reshape(len(models), self.space.n, N_ACTIONS, len(TERMS))[trials, states]

    def _choose(self, trials, s, keys) -> np.ndarray:
        """UCB1 actions, ties broken by the uniform ``keys`` (trials, actions)."""
        pairs = s[:, None] * N_ACTIONS + np.arange(N_ACTIONS)
        n = self.n_pair[trials[:, None], pairs]
        total = self.q[trials[:, None], pairs].sum(-1)
        score = total + self.c * np.sqrt(np.log(self.n_state[trials, s])[:, None] / n)
        ties = score >= score.max(1, keepdims=True) - 1e-9
        return pairs[np.arange(len(trials)), np.where(ties, keys, -1.0).argmax(1)]

    def _best_next(self, trials, s) -> np.ndarray:
        """Per-term Q at s of the action greedy in their sum."""
        pairs = s[:, None] * N_ACTIONS + np.arange(N_ACTIONS)
        q = self.q[trials[:, None], pairs]
        return q[np.arange(len(trials)), q.sum(-1).argmax(1)]

    def _back_up(self, trials, rewards, path_pairs, path_states) -> None:
        visited = np.stack(path_states[:-1], 1)  # (trials, depth): the state each pair left
        first = first_occurrences(visited)
        g = self._best_next(trials, path_states[-1])
        for i in reversed(range(len(path_pairs))):
            pair, s, s_next = path_pairs[i], visited[:, i], path_states[i + 1]
            bootstrap = self._best_next(trials, s_next)
            blended = (1 - self.lam) * bootstrap + self.lam * g
            inner = ~first[:, i + 1] if i + 1 < len(path_pairs) else np.zeros(len(trials), bool)
            g = rewards.at(pair) + self.gamma * np.where(inner[:, None], g, blended)
            update = first[:, i]
            step = 10.0 / (self.n_pair[trials, pair] + 10.0) * update
            self.q[trials, pair] += step[:, None] * (g - self.q[trials, pair])
            self.n_pair[trials, pair] += update
            self.n_state[trials, s] += update


def first_occurrences(states: np.ndarray) -> np.ndarray:
    """(rows, depth) booleans: whether each entry is its row's first occurrence of that state.

    That occurrence is the rollout's outermost visit, the one TEXPLORE updates."""
    order = np.argsort(states, axis=1, kind="stable")
    ranked = np.take_along_axis(states, order, 1)
    new = np.ones_like(ranked, dtype=bool)
    new[:, 1:] = ranked[:, 1:] != ranked[:, :-1]
    first = np.empty_like(new)
    np.put_along_axis(first, order, new, 1)
    return first
