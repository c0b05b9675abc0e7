"""From runs to verdicts: the statistics, claims and verdicts built on the book's runs.

It holds the statistics, claims and their verdicts, sensitivity rows, decided runs and the
confirmation on fresh seeds."""
