# @package _global_
# docs/alternatives.md as a campaign: the paper's hybrid against the alternatives a reviewer asks
# for, on both tasks, tuned equally, claimed on held-out seeds (docs/campaigns.md).
name: alternatives
description: >-
  The paper's hybrid (ESP-evolved behaviours, structure learned from V = 0) against evolved or
  hand-designed structure, one population, random search, hand-designed and lifetime-learned
  behaviours, and the project's best hybrid, on the same robot-step budget.
tasks: [lifting, navigation]
# every run: the paper's budget (Table 5), and the best-so-far chosen inside it (docs/method.md §9)
budget: [ga.assess=20, ga.incumbent=best_trial]
statistics: [final_mean, best_so_far, auc]
# the yardstick of the figures: each task's settled ceiling (docs/optimum.md, docs/data/ceiling_*.csv)
ceiling: {lifting: 1.146609, navigation: 0.913045}
margin: 0.01
evaluation_seeds: 300-329
tuning: {seeds: 100-103, trials: 6, sampler_seed: 0, statistic: final_mean}
against: [paper, best_hybrid]
methods:
  paper:
    label: the paper's method (ESP pools, structure learned in the lifetime from V = 0)
    overrides: [case=evolve_learn]
    space: &ga_learn
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.candidates: {low: 5, high: 60, int: true}
  best_hybrid:
    label: the project's best hybrid (an inherited structure prior, the exact search)
    overrides: [case=evolve_learn, structure.prior=inherited, structure.search=exact]
    space:
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.prior_weight: {low: 0.25, high: 2.0}
  evolve_fixed:
    label: ESP-evolved behaviours in the hand-designed structure
    overrides: [case=evolve_fixed]
    space: &ga
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
  evolve_evolve:
    label: ESP-evolved behaviours and an evolved structure (a pool of structures)
    overrides: [case=evolve_evolve]
    space: *ga
  joint_fixed:
    label: one population of whole behaviour sets, the hand-designed structure
    overrides: [case=evolve_fixed, ga.method=joint]
    space: *ga
  joint_learn:
    label: one population of whole behaviour sets, the structure learned
    overrides: [case=evolve_learn, ga.method=joint]
    space: *ga_learn
  joint_evolve:
    label: one population of whole behaviour sets and structures
    overrides: [case=evolve_evolve, ga.method=joint]
    space: *ga
  random_fixed:
    label: random search over behaviour sets, the hand-designed structure
    overrides: [case=evolve_fixed, ga.method=random]
  random_learn:
    label: random search over behaviour sets, the structure learned
    overrides: [case=evolve_learn, ga.method=random]
    space:
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.candidates: {low: 5, high: 60, int: true}
  random_evolve:
    label: random search over behaviour sets and structures
    overrides: [case=evolve_evolve, ga.method=random]
  hand_fixed:
    label: the hand design (Table 2 behaviours, the hand structure)
    overrides: [case=hand_fixed]
  hand_learn:
    label: the hand-designed behaviours, the structure learned
    overrides: [case=hand_learn]
    space:
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.candidates: {low: 5, high: 60, int: true}
  hand_evolve:
    label: the hand-designed behaviours, an evolved structure
    overrides: [case=hand_evolve]
    space:
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
  bandit_fixed:
    label: >-
      per-robot two-armed bandits over act / No-Action per behaviour state, on the robot's shared
      reward, in the hand structure (case=learn_fixed; docs/method.md §10)
    overrides: [case=learn_fixed]
    space: &bandit
      behaviours.alpha: {low: 0.02, high: 0.5, log: true}
      behaviours.epsilon: {low: 0.01, high: 0.3, log: true}
      behaviours.epsilon_decay: {low: 0.8, high: 1.0}
  bandit_learn:
    label: the same bandits with the structure learned too (case=learn_learn)
    overrides: [case=learn_learn]
    space: *bandit
  qlearn_fixed:
    label: >-
      Q-learning of each behaviour with a discount, each behaviour's own reward and applicability,
      as Mahadevan and Connell [8], in the hand structure (behaviours.rule=q_learning; §10)
    overrides: [case=learn_fixed, behaviours.rule=q_learning]
    space:
      behaviours.alpha: {low: 0.02, high: 0.5, log: true}
      behaviours.epsilon: {low: 0.01, high: 0.3, log: true}
      behaviours.epsilon_decay: {low: 0.8, high: 1.0}
      behaviours.discount: {low: 0.5, high: 0.99}
  team_bandit_fixed:
    label: >-
      the bandits with one table a behaviour shared by the team's robots (the class of shared sets
      the ceiling is taken over), in the hand structure (behaviours.tables=team)
    overrides: [case=learn_fixed, behaviours.tables=team]
    space: *bandit
