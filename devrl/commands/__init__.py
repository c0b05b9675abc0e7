"""The command line and the commands with modules of their own."""
