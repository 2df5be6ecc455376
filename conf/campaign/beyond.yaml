# @package _global_
# docs/beyond.md as a campaign: the paper's three future-work ideas (lifetime credit, an inherited
# structure prior; the exact search beside them) against the paper's method and the hand-designed
# structure, on both tasks, tuned equally, claimed on held-out seeds (docs/campaigns.md).
name: beyond
description: >-
  The paper's future work as options: per-behaviour credit from the lifetime (and lenient,
  optimistic credit), an inherited structure prior, the exact structure search, and their
  combinations, against the paper's method and the hand-designed structure.
tasks: [lifting, navigation]
budget: [ga.assess=20, ga.incumbent=best_trial]
statistics: [final_mean, best_so_far, auc]
# the yardstick of the figures: each task's settled ceiling (docs/optimum.md, docs/data/ceiling_*.csv)
ceiling: {lifting: 1.146609, navigation: 0.913045}
margin: 0.01
evaluation_seeds: 400-429
tuning: {seeds: 110-112, trials: 4, sampler_seed: 0, statistic: final_mean}
against: [paper, evolve_fixed, hand_fixed]
methods:
  paper:
    label: the paper's method (evolve_learn)
    overrides: [case=evolve_learn]
    space: &learn
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
  lifetime_credit:
    label: evolve_learn with per-behaviour lifetime credit
    overrides: [case=evolve_learn, ga.credit=lifetime]
    space: &learn_credit
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      ga.credit_weight: {low: 0.05, high: 0.95}
  optimistic_credit:
    label: evolve_learn with optimistic (lenient) credit
    overrides: [case=evolve_learn, ga.credit=optimistic]
    space: *learn
  prior:
    label: evolve_learn with the inherited structure prior
    overrides: [case=evolve_learn, structure.prior=inherited]
    space: &learn_prior
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.prior_weight: {low: 0.25, high: 2.0}
  exact:
    label: evolve_learn with the exact structure search
    overrides: [case=evolve_learn, structure.search=exact]
    space: *learn
  prior_exact:
    label: evolve_learn with the inherited prior and the exact search (the best hybrid)
    overrides: [case=evolve_learn, structure.prior=inherited, structure.search=exact]
    space: *learn_prior
  prior_exact_credit:
    label: the best hybrid with lifetime credit
    overrides: [case=evolve_learn, structure.prior=inherited, structure.search=exact,
                ga.credit=lifetime]
    space:
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.prior_weight: {low: 0.25, high: 2.0}
      ga.credit_weight: {low: 0.05, high: 0.95}
  evolve_fixed:
    label: evolved behaviours in the hand-designed structure
    overrides: [case=evolve_fixed]
    space: &fixed
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
  evolve_fixed_credit:
    label: evolve_fixed with per-behaviour lifetime credit
    overrides: [case=evolve_fixed, ga.credit=lifetime]
    space:
      ga.p_crossover: {low: 0.5, high: 1.0}
      ga.p_hard: {low: 0.05, high: 0.4}
      ga.p_soft: {low: 0.1, high: 0.9}
      ga.credit_weight: {low: 0.05, high: 0.95}
  evolve_fixed_optimistic:
    label: evolve_fixed with optimistic credit
    overrides: [case=evolve_fixed, ga.credit=optimistic]
    space: *fixed
  hand_learn:
    label: the hand behaviours, the structure learned (the paper's case 3)
    overrides: [case=hand_learn]
    space: &hand
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.candidates: {low: 5, high: 60, int: true}
  hand_learn_prior:
    label: hand_learn with the inherited prior
    overrides: [case=hand_learn, structure.prior=inherited]
    space:
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
      structure.prior_weight: {low: 0.25, high: 2.0}
  hand_learn_exact:
    label: hand_learn with the exact search
    overrides: [case=hand_learn, structure.search=exact]
    space:
      structure.alpha0: {low: 0.03, high: 0.3, log: true}
  hand_fixed:
    label: the hand design (the paper's case 4)
    overrides: [case=hand_fixed]
