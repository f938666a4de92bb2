"""Isolation method ``fault_tree``: the thesis's tree of GP fault indices (4.1.2)."""
