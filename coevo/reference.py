"""The method in plain Python, one robot at a time, every equation as printed, over the task's
``Task.reference`` module (e.g. [`coevo.tasks.lifting.reference`][]): the kernel's oracle
([`coevo.kernel`][]: identical numbers on the same draws) and the benchmark's baseline."""

from __future__ import annotations

import importlib
from itertools import permutations

import numpy as np


def structure_value(V: list[list[float]], structure) -> float:
    """Eq (8): the sum over layers of ``V[layer][behaviour in that layer]``."""
    return sum(V[layer][b] for layer, b in enumerate(structure))


def choose(V, structures, candidates, tie_u, eps_u, eps_pick, epsilon, exact) -> int:
    """Index (into ``structures``) of the structure for the next episode (eq 4)."""
    if eps_u < epsilon:
        return int(eps_pick)
    if exact:
        values = [structure_value(V, s) for s in structures]
        best = max(values)
        ties = [p for p, value in enumerate(values) if value == best]
        return ties[min(int(tie_u * len(ties)), len(ties) - 1)]
    best_p = int(candidates[0])
    best_value = structure_value(V, structures[best_p])
    for p in candidates[1:]:
        value = structure_value(V, structures[int(p)])
        if value > best_value:
            best_p, best_value = int(p), value
    return best_p


def acts(activity, q, u, epsilon, i, b, s, applicable=None) -> bool:
    """Whether behaviour b acts in its state s: its activity table, or with learned behaviours
    (docs/method.md §10) robot i's table ``q[i][b][s]`` (eq 16; a team's shared table when ``q``
    has one row), explored with probability ``epsilon`` (``u`` its draw; acting or not at even
    odds), never where ``applicable[b][s]`` is 0 (behaviours.rule=q_learning)."""
    if q is None:
        return bool(activity[b][s])
    table = q[i if len(q) > 1 else 0]
    act = table[b][s][0] >= table[b][s][1]
    if u is not None and u < epsilon:
        act = u < 0.5 * epsilon
    return act and (applicable is None or bool(applicable[b][s]))


def q_learning_step(ref, sim, state, q, i, T, seen, ctrl, terms, beta, rule) -> None:
    """Q-learning of robot i's behaviours after a step, as printed in docs/method.md §10: each
    layer from the top down to the controller ``ctrl`` whose behaviour b applies at its state s
    moves Q_b[s, a] toward r_b + gamma max Q_b[s', .] (0 where b does not apply at s'), with
    r_b = sum of own[b][m] * terms[m] and s' b's state after the step (``state``)."""
    table = q[i if len(q) > 1 else 0]
    own, applicable = rule.own.tolist(), rule.applicable.tolist()
    for layer, s in enumerate(seen):
        b = T[layer]
        if not applicable[b][s]:
            continue
        r = 0.0
        for m, term in enumerate(terms):
            r += own[b][m] * term
        s_next = ref.behaviour_state(state, i, b, sim)
        after = table[b][s_next]
        best = (after[0] if after[0] >= after[1] else after[1]) if applicable[b][s_next] else 0.0
        cell = table[b][s]
        choice = 0 if layer == ctrl else 1
        cell[choice] += beta * (r + rule.discount * best - cell[choice])


def lifetime(ref, sim, activity, world, t, draws, *, learn, fixed, epsilon, exact, alpha, V,
             window, q=None, beta=0.0, behaviour_epsilon=0.0, rule=None):  # fmt: skip
    """Trial ``t`` (``activity[b][s]`` 1 where behaviour b acts; ``V`` and ``q`` changed in place):
    each episode's mean team reward and each robot's structures, each behaviour's summed reward and
    robot-steps while controlling from episode ``window`` on. With ``q`` (robot, behaviour, state,
    2; one row: the team's) the behaviours are learned (docs/method.md §10), by the bandit or,
    with ``rule`` ([`coevo.lifetime.QLearning`][]), by Q-learning; robot 0 updates first."""
    n = len(activity) if q is None else len(q[0])
    structures = list(permutations(range(n)))
    episodes, robots = draws.tie_u.shape[1], draws.tie_u.shape[2]
    credit_sum, credit_steps = [0.0] * n, [0] * n
    applicable = None if rule is None else rule.applicable.tolist()
    episode_rewards, chosen_all = [], []
    for e in range(episodes):
        if learn:
            chosen = [
                choose(V[i], structures, draws.candidates[t, e, i], draws.tie_u[t, e, i],
                       draws.eps_u[t, e, i], draws.eps_pick[t, e, i], epsilon, exact)
                for i in range(robots)
            ]  # fmt: skip
        else:
            chosen = [int(f) for f in fixed]
        chosen_all.append(chosen)
        T = [structures[p] for p in chosen]
        state = ref.reset(world, t, e, sim)
        total = 0.0
        for k in range(1, sim.steps + 1):
            controlling, seen = [], []
            for i in range(robots):  # the highest layer whose behaviour acts controls
                ctrl, own = -1, []
                for layer, b in enumerate(T[i]):
                    s = ref.behaviour_state(state, i, b, sim)
                    own.append(s)
                    u = draws.beh_u[t, e, k - 1, i, b] if draws.beh_u.shape[1] else None
                    if acts(activity, q, u, behaviour_epsilon, i, b, s, applicable):
                        ctrl = layer
                        break
                controlling.append(ctrl)
                seen.append(own)
            for i in range(robots):  # every robot acted on what it saw after step k-1
                if controlling[i] >= 0:
                    ref.act(state, i, T[i][controlling[i]], sim)
            if rule is None:
                rewards = ref.advance(state, k, sim)
            elif hasattr(ref, "advance_terms"):
                rewards, terms = ref.advance_terms(state, k, sim)
            else:  # one term: the robot's reward
                rewards = ref.advance(state, k, sim)
                terms = [[r] for r in rewards]
            team = 0.0
            for i, r in enumerate(rewards):
                team += r
                if learn:  # eq (12)
                    a = alpha[e]
                    for layer, b in enumerate(T[i]):
                        hit = 1.0 if layer == controlling[i] else 0.0
                        V[i][layer][b] = (1 - a) * V[i][layer][b] + a * r * hit
                if q is not None and beta > 0.0 and rule is not None:
                    q_learning_step(ref, sim, state, q, i, T[i], seen[i], controlling[i],
                                    terms[i], beta, rule)  # fmt: skip
                elif q is not None and beta > 0.0:  # every layer down to the controller (§10)
                    table = q[i if len(q) > 1 else 0]
                    for layer, s in enumerate(seen[i]):
                        choice = 0 if layer == controlling[i] else 1
                        cell = table[T[i][layer]][s]
                        cell[choice] += beta * (r - cell[choice])
                if e >= window and controlling[i] >= 0:
                    b = T[i][controlling[i]]
                    credit_sum[b] += r
                    credit_steps[b] += 1
            total += team / robots
        episode_rewards.append(total / sim.steps)
    return episode_rewards, chosen_all, credit_sum, credit_steps


def evaluate(task, sim, activity, draws, alpha, *, learn, fixed=0, epsilon=0.0, exact=False,
             prior=None, credit_window=None, q=None, beta=0.0, behaviour_epsilon=0.0,
             rule=None):  # fmt: skip
    """Every trial of a batch, one after the other: the contract of [`coevo.lifetime.evaluate`][]
    but taking per-behaviour activity tables ``(T, n, states)`` instead of percept masks."""
    from coevo.lifetime import Lifetimes

    ref = importlib.import_module(task.reference)
    T, E, R = draws.tie_u.shape
    n = task.n
    fixed = np.broadcast_to(np.asarray(fixed), (T, R))  # one, one a robot, or one a trial and robot
    values = np.zeros((T, R, n, n)) if prior is None else np.array(prior, dtype=np.float64)
    out = Lifetimes(
        np.zeros((T, E)), np.zeros((T, E, R), np.int64), values, np.zeros((T, n)),
        np.zeros((T, n), np.int64), None if q is None else np.array(q, dtype=np.float64),
    )  # fmt: skip
    world = tuple(a.tolist() for a in draws.world)
    for t in range(T):
        V = out.values[t].tolist()
        tables = None if out.q is None else out.q[t].tolist()
        out.episode_reward[t], out.structures[t], out.credit_sum[t], out.credit_steps[t] = lifetime(
            ref, sim, None if activity is None else np.asarray(activity[t]).tolist(), world, t,
            draws, learn=learn, fixed=fixed[t].tolist(), epsilon=epsilon, exact=exact,
            alpha=list(alpha), V=V, window=E - (credit_window or 0),
            q=tables, beta=beta, behaviour_epsilon=behaviour_epsilon, rule=rule,
        )  # fmt: skip
        out.values[t] = V
        if tables is not None:
            out.q[t] = tables
    return out
