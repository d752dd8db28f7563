"""Evaluation helpers shared by the paper's demo and the benchmark: error measures
(:mod:`.metrics`) and report writing (:mod:`.report`)."""
