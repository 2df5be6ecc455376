"""The conformance check every task must pass: its description (:func:`contract.conformance`), then
its kernel functions on a small batch, in the four cases of the method, against its plain reference
when it has one. ``coevo tasks --check`` runs it; so does the test suite, for every task."""

from __future__ import annotations

import numpy as np

from coevo.tasks.contract import Task, conformance


def check_task(task: Task, trials: int = 3, episodes: int = 3, seed: int = 0) -> list[str]:
    """Everything wrong with ``task`` (an empty list when nothing)."""
    problems = conformance(task)
    if problems:
        return problems
    from coevo import reference
    from coevo.agent.behaviours import greedy_activity, percept_masks, stack_activity
    from coevo.agent.structure import alpha_schedule, permutations, structure_index
    from coevo.lifetime import draw_lifetimes, evaluate, replay
    from coevo.streams import generation_streams

    sim = task.params()
    rng = generation_streams(seed, 1)
    states = task.states(sim)
    sop = task.state_of_percept(sim)
    tables = [rng["init"].normal(size=(trials, n, 2)) for n in states]
    evolved = stack_activity([greedy_activity(q) for q in tables], max(states))
    hand = np.repeat(np.asarray(task.hand_activity(sim))[None], trials, axis=0)
    try:
        draws = draw_lifetimes(rng, task, sim, trials, episodes, 5)
    except Exception as exc:
        return [f"draw_world fails: {type(exc).__name__}: {exc}"]
    for a in draws.world:
        if a.shape[:2] != (trials, episodes):
            problems.append(
                f"draw_world arrays need leading shape (trials, episodes), got {a.shape}"
            )
    if problems:
        return problems
    fixed = structure_index(task.index(task.hand_order), permutations(task.n))
    alpha = alpha_schedule(0.1, 0.99, episodes)
    for label, activity in (("evolved", evolved), ("hand", hand)):
        for learn in (True, False):
            case = f"{label} behaviours, {'learned' if learn else 'fixed'} structure"
            kw = dict(learn=learn, fixed=fixed, credit_window=1)
            try:
                fast = evaluate(task, sim, percept_masks(activity, sop), draws, alpha, **kw)
            except Exception as exc:
                return [f"the kernel fails ({case}): {type(exc).__name__}: {exc}"]
            if not np.isfinite(fast.episode_reward).all():
                problems.append(f"rewards are not finite ({case})")
            if task.reference is not None:
                slow = reference.evaluate(task, sim, activity, draws, alpha, **kw)
                for name in ("episode_reward", "structures", "values", "credit_sum"):
                    if not np.array_equal(getattr(fast, name), getattr(slow, name)):
                        problems.append(f"kernel and reference differ in {name} ({case})")
    world = tuple(a[:1, :1] for a in draws.world)
    rec = replay(task, sim, percept_masks(hand, sop)[0], [fixed] * task.robots, world)
    if not np.isfinite(rec["trace"]).all():
        problems.append("record writes values that are not finite")
    return problems
