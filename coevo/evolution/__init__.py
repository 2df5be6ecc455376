"""Behaviour co-evolution (Section III): pools, trial draws, fitness sharing, operators and the
mutation-rate schedule."""
