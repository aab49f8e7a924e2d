"""Subcommands of the wheelchair-vs command line, one module each."""
