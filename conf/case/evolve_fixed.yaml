# @package _global_
# Case 'evolve_fixed' of Fig. 3: behaviours=evolved, structure=fixed.
defaults:
  - override /behaviours: evolved
  - override /structure: fixed

case: evolve_fixed
