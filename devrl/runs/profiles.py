"""The three run sizes of the book, by name (each chapter's experiment holds its sizes at each).

``smoke`` checks that everything runs (CI, seconds to minutes), ``small`` is the
laptop-sized check (a few hours of one core a chapter; Chapter 3's runs end before
the thesis' time points, so its claims are not testable there), ``paper`` is the
thesis protocol (its seeds, trials and steps). A notebook takes
only the profile's name and derives every size from it.
"""

from __future__ import annotations

from dataclasses import dataclass

from devrl.runs.validation import ParameterError, check_choice

#: Environment variable overriding the default profile of every chapter.
PROFILE_ENV = "DEVRL_PROFILE"


@dataclass(frozen=True)
class Profile:
    """One size of the whole book, by name.

    Each chapter's experiment holds its own run sizes at each profile
    (:attr:`devrl.runs.experiment.Experiment.sizes`). ``resized`` replaces one
    chapter's sizes (a test's or a fingerprint's tiny runs); the runs keep the
    profile's ``name`` in the store."""

    name: str
    #: (experiment name, its sizes) pairs replacing the chapter's own at ``name``.
    resized: tuple[tuple[str, object], ...] = ()

    def with_sizes(self, experiment: str, sizes, name: str | None = None) -> Profile:
        """This profile with ``experiment``'s run sizes replaced by ``sizes``."""
        kept = tuple((e, s) for e, s in self.resized if e != experiment)
        return Profile(name or self.name, kept + ((experiment, sizes),))

    def sizes_of(self, experiment: str):
        """The sizes replacing ``experiment``'s own, or None."""
        return dict(self.resized).get(experiment)


#: The book's three sizes: ``smoke`` checks that everything runs, ``small`` is the
#: laptop-sized check, ``paper`` the thesis protocol.
PROFILES: dict[str, Profile] = {name: Profile(name) for name in ("smoke", "small", "paper")}


def get_profile(name) -> Profile:
    """Return the profile called ``name``, or raise naming the allowed ones."""
    return PROFILES[check_choice("profile", name, PROFILES)]


__all__ = ["ParameterError", "Profile", "PROFILES", "PROFILE_ENV", "get_profile"]
