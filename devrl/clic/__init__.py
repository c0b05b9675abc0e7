"""Chapter 4: CLIC, Curriculum Learning and Imitation for Control (thesis §4.2-4.5)."""
