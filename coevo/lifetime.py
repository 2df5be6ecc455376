"""The hot path's Python side: draw a batch's randomness, pick the task's compiled kernel, run it.

:func:`evaluate` runs every trial of a generation in one call of the task's kernel
(:mod:`coevo.kernel`), :func:`replay` one recorded episode of a finished agent. All randomness is
drawn beforehand (:func:`draw_lifetimes`), so a lifetime is a pure function of its inputs: the
same draws give the same numbers whatever the number of threads, and the same numbers as the plain
implementation in :mod:`coevo.reference`.

Array shapes: T trials, E episodes, R robots, K stochastic-search candidates, n behaviours.
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numba
import numpy as np

from coevo.agent.structure import permutations, value_offsets
from coevo.agent.subsumption import controller_codes
from coevo.tasks.contract import Task

MAX_BLOCK = 128  # most trials a kernel block steps together (below it, each task's Task.block)


@dataclass
class Draws:
    """All randomness of a batch of lifetimes, drawn before the kernel runs."""

    world: tuple[np.ndarray, ...]  # the task's draws, each (T, E, ...)
    candidates: np.ndarray  # (T, E, R, K) structure indices for the stochastic search
    tie_u: np.ndarray  # (T, E, R) U[0,1) tie-breaks of the exact search
    eps_u: np.ndarray  # (T, E, R) U[0,1) epsilon-greedy draws
    eps_pick: np.ndarray  # (T, E, R) the random structure taken when exploring

    def subset(self, trials) -> Draws:
        def pick(a):
            return np.ascontiguousarray(a[trials])

        return Draws(tuple(map(pick, self.world)), *(pick(a) for a in self._arrays()))

    def _arrays(self):
        return self.candidates, self.tie_u, self.eps_u, self.eps_pick


@dataclass
class Lifetimes:
    """What the kernel returns for T trials."""

    episode_reward: np.ndarray  # (T, E) mean team reward per step of each episode
    structures: np.ndarray  # (T, E, R) structure (row of permutations(n)) of each robot
    values: np.ndarray  # (T, R, n, n) each robot's final Zero-Order table V[layer, behaviour]
    credit_sum: np.ndarray  # (T, n) rewards received while each behaviour controlled (window)
    credit_steps: np.ndarray  # (T, n) robot-steps each behaviour controlled (window)


def draw_lifetimes(
    rngs: dict[str, np.random.Generator], task: Task, params, trials: int, episodes: int,
    candidates: int, *, learn: bool = True, exact: bool | None = None,
    epsilon: float | None = None,
) -> Draws:  # fmt: skip
    """Draw a batch's randomness, each kind from its own stream (common random numbers: the task's
    draws do not depend on the search settings, nor the candidates on the task).

    Draws a lifetime cannot use are skipped (zeros in their place): all but the task's with a
    fixed structure, the candidates with the exact search (``exact=True``), the tie-breaks with
    the stochastic one (``exact=False``), the exploration draws when ``epsilon=0``. Each kind
    comes from its own stream, so skipping one changes no other number. ``None``: draw it."""
    shape = (trials, episodes, task.robots)
    n_structures = math.factorial(task.n)
    world = task.draw_world(rngs["world"], trials, episodes, params)
    search = learn and exact is not True
    ties = learn and exact is not False
    explore = learn and epsilon != 0.0
    return Draws(
        world=tuple(np.ascontiguousarray(a) for a in world),
        candidates=rngs["search"].integers(0, n_structures, (*shape, candidates), dtype=np.int64)
        if search
        else np.zeros((*shape, 0), np.int64),
        tie_u=rngs["ties"].random(shape) if ties else np.zeros(shape),
        eps_u=rngs["explore"].random(shape) if explore else np.zeros(shape),
        eps_pick=rngs["explore"].integers(0, n_structures, shape, dtype=np.int64)
        if explore
        else np.zeros(shape, np.int64),
    )


def _block(trials: int, limit: int = MAX_BLOCK) -> int:
    """Trials per block: equal blocks, at least one per thread, at most ``limit`` and MAX_BLOCK
    trials."""
    blocks = max(numba.get_num_threads(), -(-trials // max(1, min(limit, MAX_BLOCK))))
    return max(1, -(-trials // blocks))


def evaluate(
    task: Task,
    params,
    masks: np.ndarray,
    draws: Draws,
    alpha: np.ndarray,
    *,
    learn: bool,
    fixed=0,
    epsilon: float = 0.0,
    exact: bool = False,
    prior: np.ndarray | None = None,
    credit_window: int | None = None,
    block: int | None = None,
) -> Lifetimes:
    """Run every trial's lifetime. ``masks`` (T, P): one behaviour set a trial; ``fixed``: the
    structure (a row index of ``permutations(n)``, or one per robot) used when ``learn`` is False;
    ``prior`` (T, R, n, n): the robots' initial V (zeros when None); with ``credit_window`` = w,
    each behaviour's rewards while controlling are summed over the last w episodes. ``block``:
    trials a kernel block steps together (default: :func:`_block` of the task's); the numbers do
    not depend on it, nor on the number of threads."""
    kernel = kernel_for(task)
    T, E, R = draws.tie_u.shape
    n = task.n
    values = np.zeros((T, R, n, n)) if prior is None else np.array(prior, np.float64, order="C")
    out = Lifetimes(
        episode_reward=np.zeros((T, E)),
        structures=np.zeros((T, E, R), dtype=np.int64),
        values=values,
        credit_sum=np.zeros((T, n)),
        credit_steps=np.zeros((T, n), dtype=np.int64),
    )
    window = E - (credit_window or 0)
    kernel.evaluate(
        block or _block(T, task.block), np.ascontiguousarray(masks, dtype=np.uint8), draws.world,
        draws.candidates,
        draws.tie_u, draws.eps_u, draws.eps_pick, bool(learn), _fixed(fixed, R), float(epsilon),
        bool(exact), np.ascontiguousarray(alpha, dtype=np.float64), permutations(n),
        value_offsets(n), controller_codes(n), task.kernel_params(params), int(params.steps),
        window, credit_window is not None, out.episode_reward, out.structures, out.values,
        out.credit_sum, out.credit_steps, np.zeros((0, R, 0)), np.zeros((0, R), np.int64),
        np.zeros((0, R)),
    )  # fmt: skip
    return out


def replay(task: Task, params, mask: np.ndarray, structures, world: tuple) -> dict:
    """One episode of a finished agent with frozen structures (no learning), recorded step by step.

    ``mask`` (P,), ``structures`` (R,) rows of ``permutations(n)``, ``world`` the task's draws of
    one trial and one episode (each array of leading shape (1, 1)). Returns arrays over steps
    0..S: ``trace`` (S+1, R, len(task.trace)), ``ctrl`` (S+1, R: at step k the layer that
    controlled, -1 for none; -1 at step 0) and ``reward`` (S+1, R; 0 at step 0); plus
    ``episode_reward``.
    """
    kernel = kernel_for(task)
    S, R, n = int(params.steps), task.robots, task.n
    trace = np.zeros((S + 1, R, len(task.trace)))
    ctrl, reward = np.zeros((S + 1, R), np.int64), np.zeros((S + 1, R))
    ep_reward = np.zeros((1, 1))
    shape = (1, 1, R)
    kernel.evaluate(
        1, np.ascontiguousarray(np.asarray(mask)[None], dtype=np.uint8),
        tuple(np.ascontiguousarray(a) for a in world), np.zeros((*shape, 1), np.int64),
        np.zeros(shape), np.ones(shape), np.zeros(shape, np.int64), False, _fixed(structures, R),
        0.0, False, np.zeros(1), permutations(n), value_offsets(n), controller_codes(n),
        task.kernel_params(params),
        S, 1, False,
        ep_reward, np.zeros(shape, np.int64), np.zeros((1, R, n, n)), np.zeros((1, n)),
        np.zeros((1, n), np.int64), trace, ctrl, reward,
    )  # fmt: skip
    return {
        "trace": trace,
        "ctrl": ctrl,
        "reward": reward,
        "episode_reward": float(ep_reward[0, 0]),
    }


def _fixed(fixed, robots: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(fixed, dtype=np.int64), (robots,)).copy()


def set_threads(n: int | None) -> int:
    """Use ``n`` numba threads (None or 0: all available); returns the number in use."""
    limit = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(max(1, min(limit, n or limit)))
    return numba.get_num_threads()


# --- one compiled kernel per task -------------------------------------------------------------

_TEMPLATE = Path(__file__).with_name("kernel.py")
_TASK_LINE = "from coevo.tasks.lifting import kernel as task  # coevo:task"
_kernels: dict[str, ModuleType] = {}


def kernel_for(task: Task) -> ModuleType:
    """The kernel module of ``task``: a copy of :mod:`coevo.kernel` naming the task's kernel
    module, written once into coevo's cache folder under a name that hashes every source it
    compiles (so an edited source never loads a stale compiled kernel) and imported from there."""
    if task.kernel in _kernels:
        return _kernels[task.kernel]
    template = _TEMPLATE.read_text()
    if _TASK_LINE not in template:
        raise RuntimeError(f"{_TEMPLATE} lost its task line '{_TASK_LINE}'")
    source = template.replace(
        _TASK_LINE, f"import {task.kernel} as task  # generated from coevo/kernel.py"
    )
    digest = hashlib.sha256(source.encode())
    for path in _kernel_sources(task.kernel):
        digest.update(path.name.encode() + path.read_bytes())
    name = f"coevo_kernel_{task.name}_{digest.hexdigest()[:16]}"
    path = _write_once(_kernels_dir() / f"{name}.py", source)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _kernels[task.kernel] = module
    return module


def _kernel_sources(module: str) -> list[Path]:
    """The files a task's kernel compiles: coevo's agent modules and every module beside the
    task's kernel module."""
    found = importlib.util.find_spec(module)
    if found is None or not found.origin:
        raise ModuleNotFoundError(f"the task's kernel module {module} cannot be found")
    here = Path(__file__).resolve().parent
    folders = [here / "agent", Path(found.origin).resolve().parent]
    return [p for folder in folders for p in sorted(folder.glob("*.py"))]


def _kernels_dir() -> Path:
    from coevo import cache

    return cache.folder("kernels")


def _write_once(path: Path, text: str) -> Path:
    """Create ``path`` with ``text`` unless it exists; never rewrite it (numba keys its cache on
    the file's time stamp), and never leave a half-written file under that name."""
    if path.exists():
        return path
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    try:
        os.link(tmp, path)
    except FileExistsError:
        pass
    finally:
        tmp.unlink(missing_ok=True)
    return path
