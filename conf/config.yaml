# coevo: the composed experiment. Every key and its default is in the schema
# (coevo/config/schema.py); these groups pick what differs. `case` goes last: it picks
# `behaviours` and `structure`.
defaults:
  - coevo_schema
  - simulator: lifting
  - behaviours: evolved
  - structure: learned
  - ga: paper
  - case: evolve_learn
  - _self_
