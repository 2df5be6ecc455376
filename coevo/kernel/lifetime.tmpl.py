"""The lifetime kernel (Table 1's inner loop) of every task, a template: [`coevo.kernel`][] writes
a copy per task. Inputs, outputs and shapes: [`coevo.lifetime`][]; why it is written so:
docs/performance.md; B: the trials of a block."""

from __future__ import annotations

import coevo_task_kernel as task  # coevo:task
import numpy as np
from numba import njit, prange

from coevo.agent.structure import exact_search, flat_value

DIRECT = 1024  # joint percepts up to which each robot's episode table maps percepts directly


@njit(cache=True, error_model="numpy")
def _shared_terms(state, world, t0, e, k, p, behaviour, reward, terms) -> None:
    """A task's step with one reward term, the robot's reward (a task without ``step_terms``)."""
    task.step(state, world, t0, e, k, p, behaviour, reward)
    terms[0, :, :] = reward


step_terms = getattr(task, "step_terms", _shared_terms)  # the reward's terms (docs/method.md §10)


@njit(cache=True, error_model="numpy")
def lifetimes(lo, hi, inp, world, p, out, trace, trace_ctrl, trace_reward):
    """The lifetimes of trials ``lo .. hi-1`` (``world``, ``p``: the task's draws and constants).
    A non-empty ``trace`` (S+1, R, .) records trial ``lo``'s first episode step by step, with
    every robot's controlling layer and reward (``trace_ctrl``, ``trace_reward``, (S+1, R))."""
    masks, cand, tie_u, eps_u, eps_pick = inp.masks, inp.cand, inp.tie_u, inp.eps_u, inp.eps_pick
    learn, fixed, epsilon, exact, alpha = inp.learn, inp.fixed, inp.epsilon, inp.exact, inp.alpha
    perms, offsets, codes, steps = inp.perms, inp.offsets, inp.codes, inp.steps
    window, tally = inp.window, inp.tally
    qlearn, sop, beh_u, beta, beh_eps = inp.qlearn, inp.sop, inp.beh_u, inp.beta, inp.beh_epsilon
    q_rule, applies = inp.q_rule, inp.applicable  # behaviours.rule=q_learning (§10)
    ep_reward, structures, V, Q = out.ep_reward, out.structures, out.V, out.Q
    credit_sum, credit_steps = out.credit_sum, out.credit_steps
    B = hi - lo
    E = ep_reward.shape[1]
    R = structures.shape[2]
    n = perms.shape[1]
    masks_n = 1 << n
    P = masks.shape[1]
    K = cand.shape[3]
    direct = P <= DIRECT and not qlearn  # learned behaviours: the activity changes every step
    explore = beh_u.shape[1] > 0  # behaviours.epsilon > 0: the exploration draws
    team_q = Q.shape[1] == 1  # behaviours.tables=team: the robots share one table a behaviour
    terms = np.empty((inp.own.shape[1], R, B))  # the reward's terms (q_learning)
    after = np.empty((R, B), np.int64)  # the percepts after a step (q_learning)
    state = task.new_state(B)
    layer_behaviour = np.empty((R, B, n), np.int64)  # T_i(l) of every robot in this episode
    # percept (direct) or activity mask -> layer * 16 + behaviour of the controller, or -1
    width = P if direct else masks_n
    code = np.empty((R, B, width), np.int8)
    scratch = np.empty(perms.shape[0])
    w = np.empty((n, R * B))  # V[l, T(l)] of every robot during an episode, [l, i * B + b]
    percept = np.empty((R, B), np.int64)
    ctrl = np.empty((R, B), np.int64)
    behaviour = np.empty((R, B), np.int64)
    reward = np.empty((R, B))
    total = np.empty(B)
    team = np.empty(B)
    code_flat = code.reshape(code.size)
    percept_flat, ctrl_flat = percept.reshape(R * B), ctrl.reshape(R * B)
    behaviour_flat, reward_flat = behaviour.reshape(R * B), reward.reshape(R * B)
    tracing = trace.shape[0] > 0
    # each structure's five offsets packed in one word, a byte each (they are < 25): a candidate
    # is then two loads and some shifts, not six loads, before its five values
    packed = np.zeros(perms.shape[0], np.uint64)
    if n == 5:
        for q in range(perms.shape[0]):
            for layer in range(n):
                packed[q] |= np.uint64(offsets[q, layer]) << np.uint64(8 * layer)
    for e in range(E):
        for b in range(B):
            t = lo + b
            for i in range(R):  # each robot picks its structure for the episode (eq 4, 8)
                if learn:
                    V_flat = V[t, i].reshape(n * n)
                    if eps_u[t, e, i] < epsilon:
                        q = eps_pick[t, e, i]
                    elif exact:
                        q = exact_search(V_flat, offsets, tie_u[t, e, i], scratch)
                    else:  # the first strict maximum among the candidates, branch-free
                        cands = cand[t, e, i]
                        q = cands[0]
                        if n == 5:  # the paper's five behaviours: the sum unrolled
                            best = _value5(V_flat, packed, q)
                            for c in range(1, K):
                                qc = cands[c]
                                value = _value5(V_flat, packed, qc)
                                better = value > best
                                q = qc if better else q
                                best = value if better else best
                        else:
                            best = flat_value(V_flat, offsets, q)
                            for c in range(1, K):
                                qc = cands[c]
                                value = flat_value(V_flat, offsets, qc)
                                better = value > best
                                q = qc if better else q
                                best = value if better else best
                else:
                    q = fixed[t, i]
                structures[t, e, i] = q
        # each robot's tables for the episode, in a second pass: the searches above follow one
        # another closely enough for the processor to overlap their chains of comparisons
        for b in range(B):
            t = lo + b
            mask_row = masks[t]
            for i in range(R):
                uq = np.uint64(structures[t, e, i])  # unsigned: no wrap-around of negative ones
                for layer in range(n):
                    beh = perms[uq, layer]
                    layer_behaviour[i, b, layer] = beh
                    w[layer, i * B + b] = V[t, i, layer, np.uint64(beh)]
                by_mask = codes[uq]  # subsumption of structure q, tabulated once per call
                if direct:
                    for x in range(P):
                        code[i, b, x] = by_mask[mask_row[x]]
                else:
                    code[i, b, :] = by_mask
            total[b] = 0.0
        task.reset(state, world, lo, e, p)
        if tracing:
            task.record(state, 0, trace[0])
            trace_ctrl[0, :] = -1
            trace_reward[0, :] = 0.0
        a = alpha[e]
        keep = 1.0 - a
        count = tally and e >= window
        for k in range(1, steps + 1):
            # every robot perceives the state after step k-1 (docs/method.md §1.4) ...
            task.perceive(state, world, lo, e, p, percept)
            # ... and the highest active layer controls (subsumption); none active: -1
            if direct:  # one pass over every robot of every trial: (R, B) arrays flat
                for j in range(R * B):  # the gather alone (scalar) ...
                    ctrl_flat[j] = code_flat[np.uint64(j * width + percept_flat[j])]
                for j in range(R * B):  # ... and the decoding, in a loop that vectorises
                    cd = ctrl_flat[j]
                    ctrl_flat[j] = cd >> 4
                    behaviour_flat[j] = (cd & 15) | (cd >> 63)
            else:
                for i in range(R):
                    qi = 0 if team_q else i
                    for b in range(B):
                        x = percept[i, b]
                        if qlearn:  # each behaviour's own choice, eq (16) or exploring (§10)
                            m = 0
                            for beh in range(n):
                                s = sop[beh, x]
                                q = Q[lo + b, qi, beh, s]
                                act = q[0] >= q[1]
                                if explore:
                                    u = beh_u[lo + b, e, k - 1, i, beh]
                                    act = (u < 0.5 * beh_eps) if u < beh_eps else act
                                if q_rule:  # only where it applies
                                    act = act and applies[beh, s] != 0
                                m |= np.int64(act) << beh
                        else:
                            m = np.int64(masks[lo + b, x])
                        cd = np.int64(code[i, b, m])
                        ctrl[i, b] = cd >> 4
                        behaviour[i, b] = (cd & 15) | (cd >> 63)
            if q_rule:
                step_terms(state, world, lo, e, k, p, behaviour, reward, terms)
            else:
                task.step(state, world, lo, e, k, p, behaviour, reward)
            if R == 3:  # the team's reward: mean over robots, one loop over trials
                r0, r1, r2 = reward[0], reward[1], reward[2]
                for b in range(B):
                    total[b] += (0.0 + r0[b] + r1[b] + r2[b]) / R
            else:  # the same additions (0.0 first), loops over trials inside
                team[:] = 0.0
                for i in range(R):
                    reward_i = reward[i]
                    for b in range(B):
                        team[b] += reward_i[b]
                for b in range(B):
                    total[b] += team[b] / R
            if learn and n == 5:  # eq (12), the paper's five layers in one pass that vectorises
                # (each robot's controller and a * r loaded and computed once, not once a layer;
                # the hits are bit tests of a one-hot word, one test and one select a layer:
                # five equality tests of the controller LLVM merges into a switch, branchy code)
                w0, w1, w2, w3, w4 = w[0], w[1], w[2], w[3], w[4]
                for j in range(R * B):
                    hot = 1 << (ctrl_flat[j] + 1)  # bit l + 1: layer l controls (bit 0: none)
                    ar = a * reward_flat[j]
                    h0 = ar if hot & 2 else 0.0
                    h1 = ar if hot & 4 else 0.0
                    h2 = ar if hot & 8 else 0.0
                    h3 = ar if hot & 16 else 0.0
                    h4 = ar if hot & 32 else 0.0
                    w0[j] = keep * w0[j] + h0
                    w1[j] = keep * w1[j] + h1
                    w2[j] = keep * w2[j] + h2
                    w3[j] = keep * w3[j] + h3
                    w4[j] = keep * w4[j] + h4
            elif learn:  # eq (12) for every pair of the structure, as one pass that vectorises
                for layer in range(n):
                    w_l = w[layer]
                    for j in range(R * B):
                        hit = a * reward_flat[j] if ctrl_flat[j] == layer else 0.0
                        w_l[j] = keep * w_l[j] + hit
            if qlearn and beta > 0.0 and q_rule:  # one-step Q-learning (§10)
                task.perceive(state, world, lo, e, p, after)
                _q_learning(Q[lo:hi], ctrl, percept, after, terms, layer_behaviour, sop, inp)
            elif qlearn and beta > 0.0:  # each behaviour's table, where its choice mattered (§10)
                for i in range(R):  # robot 0 first (team tables: each sees the updates before)
                    qi = 0 if team_q else i
                    for b in range(B):
                        c, x, r = ctrl[i, b], percept[i, b], reward[i, b]
                        for layer in range(n if c < 0 else c + 1):
                            beh = layer_behaviour[i, b, layer]
                            q = Q[lo + b, qi, beh, sop[beh, x]]
                            a_ = 0 if layer == c else 1  # acted and controlled, or passed
                            q[a_] += beta * (r - q[a_])
            if count:
                for i in range(R):
                    for b in range(B):
                        if ctrl[i, b] >= 0:
                            credit_sum[lo + b, behaviour[i, b]] += reward[i, b]
                            credit_steps[lo + b, behaviour[i, b]] += 1
            if tracing:
                task.record(state, 0, trace[k])
                for i in range(R):
                    trace_ctrl[k, i] = ctrl[i, 0]
                    trace_reward[k, i] = reward[i, 0]
        tracing = False
        for b in range(B):
            t = lo + b
            ep_reward[t, e] = total[b] / steps
            for i in range(R):
                for layer in range(n):
                    V[t, i, layer, np.uint64(layer_behaviour[i, b, layer])] = w[layer, i * B + b]


@njit(cache=True, error_model="numpy")
def _q_learning(Q, ctrl, percept, after, terms, layer_behaviour, sop, inp) -> None:
    """One step of behaviours.rule=q_learning (docs/method.md §10) on a block's tables ``Q``:
    every layer from the top down to the controller whose behaviour applies at its state s moves
    Q_b[s, a] toward r_b + gamma max Q_b[s', .] (0 where it does not apply at s'), r_b its own
    reward (``inp.own`` weights of ``terms``); robot 0 first, then 1, ... on team tables."""
    R, B = ctrl.shape
    n = layer_behaviour.shape[2]
    own, applies, beta, gamma = inp.own, inp.applicable, inp.beta, inp.gamma
    team_q = Q.shape[1] == 1
    for i in range(R):
        qi = 0 if team_q else i
        for b in range(B):
            c, x, y = ctrl[i, b], percept[i, b], after[i, b]
            for layer in range(n if c < 0 else c + 1):
                beh = layer_behaviour[i, b, layer]
                s = sop[beh, x]
                if applies[beh, s] == 0:
                    continue
                r = 0.0
                for j in range(own.shape[1]):
                    r += own[beh, j] * terms[j, i, b]
                s_next = sop[beh, y]
                nq = Q[b, qi, beh, s_next]
                best = (nq[0] if nq[0] >= nq[1] else nq[1]) if applies[beh, s_next] != 0 else 0.0
                q = Q[b, qi, beh, s]
                a_ = 0 if layer == c else 1  # acted and controlled, or passed
                q[a_] += beta * (r + gamma * best - q[a_])


@njit(cache=True, inline="always", error_model="numpy")
def _value5(V_flat, packed, p):
    """[`coevo.agent.structure.flat_value`][] for five layers, unrolled (the same additions in the
    same order); ``packed[p]``: structure p's five offsets, layer l in byte l."""
    o = packed[np.uint64(p)]  # unsigned indices: no wrap-around of negative ones to compute
    m = np.uint64(255)
    return (
        V_flat[o & m]
        + V_flat[(o >> np.uint64(8)) & m]
        + V_flat[(o >> np.uint64(16)) & m]
        + V_flat[(o >> np.uint64(24)) & m]
        + V_flat[o >> np.uint64(32)]
    )


@njit(cache=True, parallel=True, error_model="numpy")
def evaluate(block, inp, world, p, out):
    """Every trial's lifetime, in blocks of ``block`` trials over numba's threads; a non-empty
    ``out.trace`` records trial 0's first episode (runs and replays share this entry point)."""
    T = inp.masks.shape[0]
    for j in prange((T + block - 1) // block):
        rows = out.trace.shape[0] if j == 0 else 0  # the first block records (or none)
        lo, hi = j * block, min(T, (j + 1) * block)
        rec = out.trace[:rows], out.trace_ctrl[:rows], out.trace_reward[:rows]
        lifetimes(lo, hi, inp, world, p, out, *rec)
