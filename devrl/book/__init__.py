"""The book: the page object, the prose of verdicts, the scorecard, figures, the build,
the PDF and the archive."""
