"""``python -m hovertop`` runs the command-line interface."""

from hovertop.cli import console_main

console_main()
