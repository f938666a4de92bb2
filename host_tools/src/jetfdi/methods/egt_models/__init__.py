"""Detection method ``egt_models``: the thesis's GP formulas of EGT (chapter 3)."""
