"""The tracking-control design layer: gains, closed loops and the evidence that they work.

This layer consumes linear plants and produces designs with python-control; it never builds CasADi graphs.
"""
