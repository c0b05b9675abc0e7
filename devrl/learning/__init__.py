"""The pieces the agents are built of: batched networks, replay buffers, batch checks,
the settings base class."""
