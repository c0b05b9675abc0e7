"""devrl: the executable companion to Fournier's (2019) thesis on developmental reinforcement learning.

The thesis: Fournier (2019), *Intrinsically Motivated and Interactive Reinforcement
Learning: a Developmental Approach*.

One package per thesis chapter (``gaze`` for Chapter 2, ``abcl`` for Chapter 3,
``clic`` for Chapter 4) and the pieces they share: run sizes (``profiles``),
seeding, the result store, statistics and claims, the figure style and the
``regenerate`` command line.
"""

__version__ = "0.1.0"
