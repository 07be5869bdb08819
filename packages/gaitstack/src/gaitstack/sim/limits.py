"""Limits of a run that validation checks before anything is built."""

MAX_TICKS = 5_000_000
"""Longest run in control ticks (28 h at 50 Hz): the recorder keeps every tick in memory."""
