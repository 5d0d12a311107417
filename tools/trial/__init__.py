"""Trial tooling: configuration, runner and analysis of wall-push trials."""
