"""Entry of ``mooredsim diagnosis-history`` for the command dispatcher (``main(argv)``)."""

from .cli import history_main as main

__all__ = ["main"]
