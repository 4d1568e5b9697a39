"""Shared control (dissertation chapters 4-7): intent inference, autonomy and arbitration.

Plain functions and small classes over numpy arrays; nothing here knows about the server. The
same objects run inside a live trial, in a simulation study (``benchmarks/``) and in a notebook.
"""
