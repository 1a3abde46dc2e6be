"""``python -m retrogressive`` runs the command line interface."""

from .cli import run

run()
