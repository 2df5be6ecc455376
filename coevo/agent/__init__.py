"""The behaviour-based agent: behaviours (Q-table -> activity), purely parallel subsumption, and
Zero-Order structure learning."""

import coevo._numba  # noqa: F401  (numba without its BLAS probe: see there)
