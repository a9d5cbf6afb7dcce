"""The typer command-line face. Thin: parses options, calls the work layer, prints results."""
