"""controllers: the brain (fuzzy sets, FQL, ANFIS, the putting agent). Imports numpy (matplotlib only to plot), never putter/."""
