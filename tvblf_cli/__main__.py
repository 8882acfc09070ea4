"""`python -m tvblf_cli` runs the CLI."""

from tvblf_cli.cli import main

main()
