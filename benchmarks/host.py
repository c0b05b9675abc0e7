"""The machine a benchmark ran on, printed beside its ratio: the CPU and its
kernels' instruction set, and the share of CPU time the hypervisor gave to other
tenants while the benchmark ran (``steal`` in Linux's ``/proc/stat``). On a
shared virtual machine that share slows a measurement for no fault of the code
(``README.md``: 14–25% at times on the 2-core AMD EPYC)."""

from __future__ import annotations

from pathlib import Path

import torch

from devrl.runs.provenance import cpu_model, torch_cpu_capability

STAT = Path("/proc/stat")


def describe() -> str:
    """The CPU, torch and the instruction set its CPU kernels use."""
    return f"CPU: {cpu_model() or 'unknown'}; torch {torch.__version__}, {torch_cpu_capability()}"


def cpu_times(stat: Path = STAT) -> tuple[int, int] | None:
    """(stolen, all) jiffies of every CPU since boot, from ``stat``'s ``cpu`` line
    (user nice system idle iowait irq softirq steal: guests' time is already in
    user's); None where the file does not exist or says no steal."""
    try:
        fields = stat.read_text().splitlines()[0].split()
    except (OSError, IndexError):
        return None
    if len(fields) < 9 or fields[0] != "cpu":
        return None
    counts = [int(f) for f in fields[1:9]]
    return counts[7], sum(counts)


class StolenShare:
    """The share of CPU time stolen between entering and leaving the block."""

    def __init__(self, stat: Path = STAT):
        self.stat, self.share = stat, None

    def __enter__(self) -> StolenShare:
        self.before = cpu_times(self.stat)
        return self

    def __exit__(self, *exc) -> None:
        after = cpu_times(self.stat)
        if self.before is not None and after is not None and after[1] > self.before[1]:
            self.share = (after[0] - self.before[0]) / (after[1] - self.before[1])

    def __str__(self) -> str:
        if self.share is None:
            return "CPU time stolen by the hypervisor meanwhile: unknown (no /proc/stat)"
        return f"CPU time stolen by the hypervisor meanwhile: {self.share:.1%}"
