# @package _global_
# Case 'hand_learn' of Fig. 3: behaviours=hand, structure=learned.
defaults:
  - override /behaviours: hand
  - override /structure: learned

case: hand_learn
