"""controllers: the brain (fuzzy sets, FQL, ANFIS, the putting agent). Imports numpy only, never putter/."""
