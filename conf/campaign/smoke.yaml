# @package _global_
# A campaign small enough to run in a minute: the protocol end to end (docs/campaigns.md).
name: smoke
description: Three of the paper's cases on a tiny budget, to try the protocol.
tasks: [lifting]
budget: [ga.generations=3, ga.trials=6, ga.population=4, ga.episodes=4, ga.fitness_episodes=2,
         simulator.steps=20, ga.assess=3, ga.incumbent=best_trial]
statistics: [final_mean, best_so_far, auc]
margin: 0.05
evaluation_seeds: 200-205
tuning: {seeds: 100-101, trials: 2, statistic: final_mean}
against: [evolve_fixed]
methods:
  evolve_learn:
    overrides: [case=evolve_learn]
    space: {ga.p_crossover: {low: 0.5, high: 1.0}}
  evolve_fixed:
    overrides: [case=evolve_fixed]
    space: {ga.p_crossover: {low: 0.5, high: 1.0}}
  hand_fixed:
    overrides: [case=hand_fixed]
