# A fixed structure, structure.order (default: the task's hand-designed one, Table 2).
mode: fixed
