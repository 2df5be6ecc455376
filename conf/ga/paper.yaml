# Co-evolution as in Table 5 of the paper.
generations: 40
population: 20          # individuals per behaviour pool
trials: 100             # trials per generation (N)
episodes: 20            # lifetime of a trial
fitness_episodes: 6     # trial fitness = mean reward per step over the last K episodes (eq 13)
elites: 2               # best individuals of each pool copied unchanged
p_crossover: 0.8        # eq 19
p_hard: 0.2             # initial hard-mutation rate (eq 17)
p_soft: 0.5             # initial soft-mutation rate (eq 18)
soft_scale: 0.1         # sigma = soft_scale * ||Q||_F in soft mutation (eq 18)
init_sigma: 1.0         # initial and hard-mutation tables ~ N(0, init_sigma^2)
sampling: random        # trial draws: random (uniform with replacement) or balanced
mutation_off_after: 34  # last generation bred with mutation
credit: shared          # per-behaviour fitness: shared (eq 14), lifetime or optimistic (README, Beyond the paper)
credit_weight: 0.5      # lifetime: weight of a behaviour's own rewards in its credit
adapt:                  # mutation-rate adaptation (eqs 26-27)
  eta: 0.95
  theta: 0.2
  kappa: 1.06
  gamma: 0.01
  l1: 5
  l2: 9
