"""The shipped robot models (installed as dt_drake.models)."""
