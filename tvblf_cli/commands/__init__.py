"""One module per CLI command (or group of close commands). Each imports only typer at module level; the work is
imported inside the command so that `tvblf --help` stays instant. Register a new command with one line in cli.py."""
