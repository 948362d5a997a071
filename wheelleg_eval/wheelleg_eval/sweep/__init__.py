"""Studies: a grid or a random sample of parameters over a scenario, run as tasks of the
engine (wheelleg_eval.engine), one CSV row per case, maps beside it (scripts/sweep)."""
