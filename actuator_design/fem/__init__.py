"""Nonlinear finite-element reference of the fiber-reinforced tube (felupe)."""
