"""The behaviour-based agent: behaviours (Q-table -> activity), purely parallel subsumption, and
Zero-Order structure learning."""
