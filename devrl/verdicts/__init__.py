"""From runs to verdicts: statistics, claims and their verdicts, sensitivity rows,
decided runs and the confirmation on fresh seeds."""
