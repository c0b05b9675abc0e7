"""Do the fingerprints catch a change of the numbers? Each mutant below changes a
constant or an expression of an experiment's code that no configuration holds
(so it would change committed results without changing their keys); applied one
at a time to a copy of ``devrl/``, it must move that experiment's fingerprint.

    .venv/bin/python scripts/mutation_test.py [--experiment gaze] [--book-check] [--out FILE]

(``make mutation`` runs it on every experiment and writes ``benchmarks/mutation.md``,
committed with the machine it ran on.) For every mutant the script computes, in a
fresh process on the mutated copy, the experiment's fingerprint
(:mod:`devrl.runs.fingerprint`, every block) and compares it with the unmutated
code's computed the same way on the same machine. A mutant is *caught on every
platform* when its ``early`` block moves beyond the tolerance the test allows
against another platform's record, or its ``probes`` block moves at all; *caught
where recorded* when only its ``full`` block moves (bit for bit: caught on every
platform with a record in ``fingerprint.json``); and *survives* otherwise. With
``--book-check`` it also trains a longer run of the book's configurations
(:data:`BOOK_CHECK`) and says whether the mutant moves it: a mutant that moves no
longer run is equivalent at the book's sizes and does not belong in the list.
Prints the mutation score per experiment; exits 1 if a listed mutant survives.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Mutant:
    experiment: str
    path: str  # under devrl/
    old: str  # occurs exactly once in the file
    new: str
    what: str


MUTANTS = [
    Mutant("gaze", "gaze/agent.py", "distance / len(span))", "distance / (len(span) + 1))",
           "novelty's normalisation by the 14 features"),
    Mutant("gaze", "gaze/planning.py", "step = 10.0 / (self.n_pair[trials, pair] + 10.0)",
           "step = 12.0 / (self.n_pair[trials, pair] + 12.0)", "UCT's learning-rate schedule"),
    Mutant("gaze", "gaze/planning.py", "SUCCESSORS = 16", "SUCCESSORS = 15",
           "the planner's cap on a state-action's successors"),
    Mutant("gaze", "gaze/environment.py",
           "new_task = self.retarget and holding is not None and task != self.task",
           "new_task = holding is not None and task != self.task",
           "the tutor who keeps his target (tutor_retarget = False)"),
    Mutant("gaze", "gaze/model.py", "self.reward = self.reward_forest.table @ np.array(REWARDS)",
           "self.reward = 0.9 * self.reward_forest.table @ np.array(REWARDS)",
           "the predicted reward r_pred of eq. 2.8"),
    Mutant("abcl", "abcl/agent.py", "return math.sqrt(6.0 / fan_in)",
           "return math.sqrt(5.0 / fan_in)", "the networks' initial weight scale"),
    Mutant("abcl", "abcl/agent.py", "q_next.clamp(low, high)", "q_next.clamp(low, high + 0.5)",
           "target clipping's upper bound"),
    Mutant("abcl", "abcl/environment.py", "QPOS_NOISE, QVEL_NOISE = 0.1, 0.005",
           "QPOS_NOISE, QVEL_NOISE = 0.11, 0.005", "Reacher's reset noise on the arm"),
    Mutant("abcl", "abcl/training.py", "OU_THETA, OU_SIGMA, OU_DT = 0.15, 0.3, 0.01",
           "OU_THETA, OU_SIGMA, OU_DT = 0.15, 0.3, 0.02", "the code's OU noise time step"),
    Mutant("abcl", "abcl/training.py", "dtype=torch.bfloat16, enabled=self.bf16",
           "dtype=torch.bfloat16, enabled=False", "the update's products in bfloat16 (precision)"),
    Mutant("abcl", "abcl/curriculum.py", "fallback[..., 0] = 1.0",
           "fallback[..., -1] = 1.0", "eq. 3.6's fallback when every cp is 0"),
    Mutant("clic", "clic/environment.py", "STICKY = 0.25", "STICKY = 0.3",
           "probability of repeating the previous intended action"),
    Mutant("clic", "clic/bob.py", "(u_move < 0.5)", "(u_move < 0.6)",
           "Bob's choice of axis when both move him closer"),
    Mutant("clic", "clic/bob.py", "TEACHING_THRESHOLD = 0.9", "TEACHING_THRESHOLD = 0.8",
           "the competence above which teaching Bob moves on"),
    Mutant("clic", "clic/curriculum.py", "CODE_DEAD_ZONE = 0.05", "CODE_DEAD_ZONE = 0.04",
           "the dead zone of the code's learning progress"),
    Mutant("clic", "clic/curriculum.py", "CODE_LAG = 9", "CODE_LAG = 8",
           "the lag, in snapshots, of the code's learning progress"),
    Mutant("clic", "clic/training.py", "CODE_SNAPSHOTS = 10", "CODE_SNAPSHOTS = 9",
           "the competence snapshots the code's learning progress keeps"),
    Mutant("clic", "learning/nets.py", "bound = math.sqrt(3.0 / weight.shape[1])",
           "bound = math.sqrt(3.5 / weight.shape[1])", "the Q-network's initial weight scale"),
    Mutant("clic", "learning/nets.py", "betas=(0.9, 0.999), eps: float = 1e-7",
           "betas=(0.9, 0.999), eps: float = 1e-6", "Adam's ε"),
]

#: Found equivalent (they move neither the fingerprint nor 300- or 400-step runs of two
#: of the book's configurations, so they are not listed): the C4.5 trees' rebuild
#: threshold (0.75 → 0.7) and smallest gain ratio (1e-4 → 1e-3), and the factored model's
#: module defaults of its trees and share (every configuration names its own).
#: Longer runs of book configurations, to tell a mutant that moves the book's
#: numbers from one that is equivalent at their sizes: (names, sizes, settings).
BOOK_CHECK = {
    "gaze": (["ANY/R100/mu1/nu10", "ANY/R0/mu1/nu5"], dict(steps=300), [{}, {"planner": "uct"}]),
    "abcl": (["random", "active"], dict(steps=6_000, log_every=1_000, warmup=192), [{}, {"noise": "ou"}]),
    "clic": (["E6/CLIC/all", "Eh/CLIC/teaching"], dict(steps=20_000, log_every=2_000, warmup=2_000,
                                                     demo_every=5_000), [{}]),
}

WORKER = r"""
import dataclasses, json, sys
import numpy as np
from devrl.runs import fingerprint
from devrl.chapters import CHAPTERS
from devrl.runs.device import one_thread
from devrl.runs.profiles import PROFILES
experiment, out, book = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
numbers = {f"{b}/{k}": v for b, block in fingerprint.compute(experiment).items() for k, v in block.items()}
if book:
    names, sizes, variants = book
    spec = next(c for c in CHAPTERS.values() if c.package == experiment)
    profile = spec.experiment.resized(PROFILES["smoke"], **sizes)
    with one_thread():
        for variant in variants:
            configs = [spec.experiment.make_config(n, profile, **variant) for n in names]
            specs = [(c, r) for c in configs for r in (0, 1)]
            for (c, r), curves in zip(specs, spec.experiment.train(specs, None)):
                for k, v in curves.items():
                    numbers[f"book/{c['name'] if 'name' in c else c['strategy']}/{variant}/{r}/{k}"] = v
np.savez(out, **{k: np.asarray(v, dtype=np.float64) for k, v in numbers.items()})
"""


def _compute(tree: Path, experiment: str, book: bool) -> dict[str, np.ndarray]:
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "numbers.npz"
        env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", TQDM_DISABLE="1")
        subprocess.run([sys.executable, "-c", WORKER, experiment, str(out),
                        json.dumps(BOOK_CHECK[experiment] if book else None)],
                       check=True, env=env, cwd=scratch)
        with np.load(out) as saved:
            return dict(saved)


def _moved(base: dict, mutant: dict, prefix: str, rtol=0.0, atol=0.0) -> bool:
    keys = [k for k in base if k.startswith(prefix)]
    return any(k not in mutant or base[k].shape != mutant[k].shape
               or not np.allclose(base[k], mutant[k], rtol=rtol, atol=atol, equal_nan=True)
               for k in keys)


def run(experiments, book: bool, say=print) -> int:
    from devrl.runs.fingerprint import ATOL, RTOL

    say("| experiment | mutant | change | verdict |")
    say("|---|---|---|---|")
    survived = 0
    with tempfile.TemporaryDirectory() as scratch:
        tree = Path(scratch)
        for experiment in experiments:
            shutil.rmtree(tree / "devrl", ignore_errors=True)
            shutil.copytree(ROOT / "devrl", tree / "devrl")
            base = _compute(tree, experiment, book)
            mutants = [m for m in MUTANTS if m.experiment == experiment]
            caught = 0
            for mutant in mutants:
                source = tree / "devrl" / mutant.path
                original = source.read_text()
                if original.count(mutant.old) != 1:
                    raise SystemExit(f"{mutant.path}: {mutant.old!r} occurs "
                                     f"{original.count(mutant.old)} times, not once")
                source.write_text(original.replace(mutant.old, mutant.new))
                try:
                    numbers = _compute(tree, experiment, book)
                finally:
                    source.write_text(original)
                if _moved(base, numbers, "early/", RTOL, ATOL) or _moved(base, numbers, "probes/"):
                    verdict = "caught on every platform"
                elif _moved(base, numbers, "full/") or _moved(base, numbers, "early/"):
                    verdict = "caught where recorded (full block)"
                else:
                    verdict = "SURVIVES"
                caught += verdict != "SURVIVES"
                survived += verdict == "SURVIVES"
                moves = ("; moves the longer book runs" if _moved(base, numbers, "book/") else
                         "; EQUIVALENT on the longer book runs") if book else ""
                say(f"| {experiment} | {mutant.what} | `{mutant.path}`: `{mutant.old}` → "
                    f"`{mutant.new}` | {verdict}{moves} |")
            say(f"| {experiment} | **mutation score** | | **{caught}/{len(mutants)}** |")
    return 1 if survived else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiment", action="append", choices=sorted(BOOK_CHECK))
    parser.add_argument("--book-check", action="store_true",
                        help="also train longer book runs to tell equivalent mutants")
    parser.add_argument("--out", type=Path, help="also write the table, with the machine and "
                        "commit it ran on, to this Markdown file")
    args = parser.parse_args(argv)
    lines: list[str] = []
    from devrl.runs.provenance import git_state

    git = git_state()  # the code the mutants are applied to is this commit's

    def say(line: str) -> None:
        print(line, flush=True)
        lines.append(line)

    failed = run(args.experiment or list(BOOK_CHECK), args.book_check, say)
    if args.out:
        from devrl.runs.fingerprint import describe_platform

        args.out.write_text(
            "# Mutation test of the fingerprints\n\n"
            f"`make mutation` (`scripts/mutation_test.py`) on {describe_platform()}, at commit "
            f"`{git['commit']}`{' (with uncommitted changes)' if git['dirty'] else ''}: each mutant "
            "applied alone to a copy of `devrl/`, its fingerprint compared with the unmutated "
            "code's computed on the same machine.\n\n" + "\n".join(lines) + "\n")
    return failed


if __name__ == "__main__":
    sys.exit(main())
