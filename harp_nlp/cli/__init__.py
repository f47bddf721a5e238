"""The ``harp-nlp`` command: one module per command family; :mod:`.main` dispatches."""
from .main import main

__all__ = ["main"]
