"""The pieces the agents are built of.

Batched networks, replay buffers, batch checks, the settings base class."""
