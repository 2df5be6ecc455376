# @package _global_
# Case 'hand_fixed' of Fig. 3: behaviours=hand, structure=fixed.
defaults:
  - override /behaviours: hand
  - override /structure: fixed

case: hand_fixed
