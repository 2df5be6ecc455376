# coevo: the composed experiment. `case` goes last: it picks `behaviours` and `structure`.
defaults:
  - coevo_schema
  - simulator: lifting
  - behaviours: evolved
  - structure: learned
  - ga: paper
  - case: evolve_learn
  - _self_

seed: 0   # the run's seed: every random stream derives from it (common random numbers across cases)
