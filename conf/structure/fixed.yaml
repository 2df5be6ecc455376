# The hand-designed structure of Table 2, fixed: nothing is learned.
mode: fixed
search: stochastic
candidates: 20
epsilon: 0.0
alpha0: 0.1
alpha_decay: 0.99
order: null   # the fixed structure, highest priority first; null: the task's hand structure (Table 2 for lifting)
prior: none   # nothing is learned with a fixed structure: a prior has no effect
prior_weight: 1.0
