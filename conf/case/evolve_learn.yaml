# @package _global_
# Case 'evolve_learn' of Fig. 3: behaviours=evolved, structure=learned.
defaults:
  - override /behaviours: evolved
  - override /structure: learned

case: evolve_learn
