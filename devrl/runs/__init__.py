"""Computing and keeping runs.

The result store, executors, the run loop, checkpoints, provenance, fingerprints,
profiles and the status of what is stored."""
