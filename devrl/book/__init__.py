"""The book: the page object, the prose of verdicts, the scorecard, figures, build, PDF and archive."""
