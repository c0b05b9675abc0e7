"""Chapter 2: novelty search and gaze following (TEXPLORE-VANIR with a gaze bonus)."""
