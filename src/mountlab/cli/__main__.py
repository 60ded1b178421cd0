"""``python -m mountlab.cli``."""

from mountlab.cli import main

main()
