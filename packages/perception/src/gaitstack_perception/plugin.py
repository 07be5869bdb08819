"""Registers the perceptors and the ``gaitstack perception`` commands."""

from __future__ import annotations
