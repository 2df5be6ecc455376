# Behaviours are co-evolved Q-tables, one genetic pool per behaviour kind (Section III).
kind: evolved
