"""``coevo tasks --check``: a task's description, its modules against the contract, then its kernel
on a small batch in four cases against its reference; each problem one line: where, how much."""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable

import numpy as np

from coevo.tasks.contract import KernelModule, ReferenceModule, Task, conformance

COMPARED = ("episode_reward", "structures", "values", "credit_sum")


def protocol_problems(module, protocol: type, role: str) -> list[str]:
    """Every function of ``protocol`` that ``module`` lacks, or whose arguments differ."""
    problems = []
    for name, spec in inspect.getmembers(protocol, inspect.isfunction):
        if name.startswith("_"):
            continue
        want = len(inspect.signature(spec).parameters) - 1  # without self
        found = getattr(module, name, None)
        if found is None:
            problems.append(f"its {role} module {module.__name__} has no {name}()")
            continue
        function = getattr(found, "py_func", found)  # a numba dispatcher: the Python function
        try:
            got = len(inspect.signature(function).parameters)
        except (TypeError, ValueError):
            continue
        if got != want:
            problems.append(
                f"{module.__name__}.{name} takes {got} arguments, the contract {want}: "
                f"{name}{str(inspect.signature(spec)).replace('self, ', '')}"
            )
    return problems


def difference(name: str, fast: np.ndarray, slow: np.ndarray, case: str) -> str:
    """Where and by how much two results differ, in one line."""
    fast, slow = np.asarray(fast), np.asarray(slow)
    if fast.shape != slow.shape:
        return f"kernel and reference differ in {name} ({case}): shapes {fast.shape}, {slow.shape}"
    off = np.argwhere(fast != slow)
    first = tuple(int(i) for i in off[0])
    gap = np.abs(fast.astype(float) - slow.astype(float)).max()
    return (
        f"kernel and reference differ in {name} ({case}): {len(off)} of {fast.size} values, "
        f"first at index {first}: kernel {fast[first]!r}, reference {slow[first]!r}; largest "
        f"difference {gap:.3g}"
    )


def check_task(
    task: Task,
    trials: int = 3,
    episodes: int = 3,
    seed: int = 0,
    announce: Callable[[str], None] | None = None,
) -> list[str]:
    """Everything wrong with ``task`` (an empty list when nothing); ``announce(line)`` when its
    kernel is compiled ([`coevo.lifetime.prepare`][], as a run does)."""
    problems = conformance(task)
    if problems:
        return problems
    try:
        kernel = importlib.import_module(task.kernel)
        reference_module = importlib.import_module(task.reference) if task.reference else None
    except Exception as exc:
        return [f"its modules cannot be imported: {type(exc).__name__}: {exc}"]
    problems += protocol_problems(kernel, KernelModule, "kernel")
    if reference_module is not None:
        problems += protocol_problems(reference_module, ReferenceModule, "reference")
    if task.reward_terms:  # the optional pieces of behaviours.rule=q_learning
        for module, name in ((kernel, "step_terms"), (reference_module, "advance_terms")):
            if module is not None and not hasattr(module, name):
                problems.append(f"{module.__name__} has no {name}(), which reward_terms needs")
    return problems or _run_checks(task, trials, episodes, seed, announce)


def _run_checks(task: Task, trials: int, episodes: int, seed: int, announce=None):
    from coevo import reference
    from coevo.agent.behaviours import greedy_activity, percept_masks, stack_activity
    from coevo.agent.structure import alpha_schedule, permutations, structure_index
    from coevo.lifetime import draw_lifetimes, evaluate, prepare, replay
    from coevo.streams import generation_streams

    try:  # compiled (or loaded) once, as a run does, and said so
        prepare(task, announce)
    except Exception as exc:
        return [f"the kernel fails to compile: {type(exc).__name__}: {exc}"]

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
    wrong = [a.shape for a in draws.world if a.shape[:2] != (trials, episodes)]
    if wrong:
        return [f"draw_world arrays need leading shape (trials, episodes), got {s}" for s in wrong]
    problems: list[str] = []
    fixed = structure_index(task.index(task.hand_order), permutations(task.n))
    alpha = alpha_schedule(0.1, 0.99, episodes)
    for label, activity in (("evolved", evolved), ("hand", hand)):
        for learn in (True, False):
            case = f"{label} behaviours, {'learned' if learn else 'fixed'} structure"
            kw: dict = dict(learn=learn, fixed=fixed, credit_window=1)
            try:
                fast = evaluate(task, sim, percept_masks(activity, sop), draws, alpha, **kw)
            except Exception as exc:
                return [f"the kernel fails ({case}): {type(exc).__name__}: {exc}"]
            if not np.isfinite(fast.episode_reward).all():
                problems.append(f"rewards are not finite ({case})")
            if task.reference:
                slow = reference.evaluate(task, sim, activity, draws, alpha, **kw)
                for name in COMPARED:
                    a, b = getattr(fast, name), getattr(slow, name)
                    if not np.array_equal(a, b):
                        problems.append(difference(name, a, b, case))
    if task.reference:
        problems += _learned_check(task, sim, draws, fixed, alpha)
    world = tuple(a[:1, :1] for a in draws.world)
    rec = replay(task, sim, percept_masks(hand, sop)[0], [fixed] * task.robots, world)
    if not np.isfinite(rec["trace"]).all():
        problems.append("record writes values that are not finite")
    return problems


def _learned_check(task: Task, sim, draws, fixed, alpha) -> list[str]:
    """Learned behaviours by Q-learning (docs/method.md §10), one table a robot: the kernel against
    the reference, the task's own rewards and applicability included."""
    from coevo import reference
    from coevo.lifetime import evaluate, q_learning

    trials = draws.tie_u.shape[0]
    shape = (trials, task.robots, task.n, max(task.states(sim)), 2)
    q = np.random.default_rng(0).normal(size=shape)
    dummy = np.zeros((trials, np.asarray(task.state_of_percept(sim)).shape[1]), np.int64)
    kw = dict(learn=True, fixed=fixed, q=q, beta=0.2, rule=q_learning(task, sim, 0.9))
    case = "learned behaviours, behaviours.rule=q_learning"
    try:
        fast = evaluate(task, sim, dummy, draws, alpha, **kw)
    except Exception as exc:
        return [f"the kernel fails ({case}): {type(exc).__name__}: {exc}"]
    slow = reference.evaluate(task, sim, None, draws, alpha, **kw)
    return [
        difference(name, getattr(fast, name), getattr(slow, name), case)
        for name in (*COMPARED, "q")
        if not np.array_equal(getattr(fast, name), getattr(slow, name))
    ]
