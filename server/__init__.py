"""Everything around trials: settings, database, experiment loading, participant flow, API, CLI."""
