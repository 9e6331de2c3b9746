"""Unitree A1 model files."""
