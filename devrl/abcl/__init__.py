"""Chapter 3.3: accuracy-based curriculum learning (ABCL) for DDPG on MuJoCo Reacher."""
