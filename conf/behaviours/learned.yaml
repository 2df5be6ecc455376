# Behaviours learned in each robot's lifetime, no evolution (docs/method.md §10).
kind: learned
