# Zero-Order structure learning (Section II): every robot learns its structure in its lifetime.
mode: learned
