"""Planners: the booby heuristic and the paper's baselines, all as Policy objects."""
