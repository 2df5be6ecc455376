# The hand-designed behaviours of Table 2; no evolution.
kind: hand
