# Zero-Order structure learning (Section II, eq 12), structure chosen per episode (eq 4, 8).
mode: learned
search: stochastic   # stochastic: best of `candidates` random structures (the paper); exact: optimum
candidates: 20       # K, structures drawn per episode by the stochastic search
epsilon: 0.0         # probability of a uniformly random structure instead (exploration; off)
alpha0: 0.1          # learning rate at episode 0: alpha_e = alpha0 * alpha_decay ** e
alpha_decay: 0.99
order: null         # the structure of the fixed cases (null: the task's hand structure)
prior: none          # newborns start from V = 0 (none, the paper) or from the inherited prior
prior_weight: 1.0    # inherited: V0 = prior_weight * the previous generation's best tables
