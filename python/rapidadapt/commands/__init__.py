"""The subcommands of `rapidadapt`, one module each (see cli.py)."""
