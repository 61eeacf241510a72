"""Closed-loop control of the platform of any cable robot: rigid-body plant, CLF-QP / PD tension controllers,
simulation."""
