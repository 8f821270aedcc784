"""Film theories as plug-ins: one module per theory behind the `FilmTheory` interface (base.py),
and the registry below that names each theory, its cavitation regions and its kernel code.

    short   short.py    Ocvirk, half-Sommerfeld      regions dynamic, fixed     kernel code 0
    long    long.py     Sommerfeld, half-Sommerfeld  regions dynamic, fixed     kernel code 1
    finite  finite.py   2-D Reynolds, tabulated      regions dynamic, reynolds  kernel code 2

`JournalBearing(model=name)` computes its film through the theory registered under that name; the
parameter checks (bearings.model, bearings.region), the FMU's descriptions of bearing_model and
film_region, and the sweep's preparation read the registry, so a theory registered is usable
everywhere at once.

Registering a theory: subclass `FilmTheory`, then

    films.register(MyFilm, "mine", ("dynamic",), kernel_code=None)

in every process that uses it (a bundled theory: one line at the end of this file). The kernel
code is the number under which the C kernel (kernel/) has the theory's film functions; a theory
without one (None) runs on the Python engine: a model asked for the native engine warns and falls
back to it (`native.theory_code` says why). `unregister(name)` removes a theory again. A new cavitation
condition needs a line in REGION_TEXT first.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence

from .. import reynolds
from .base import FilmTheory, ForceMatrix
from .finite import FiniteFilm
from .long import LongFilm
from .short import ShortFilm

__all__ = ["FilmTheory", "ForceMatrix", "REGION_TEXT", "REGION_CODES", "THEORY_NAMES", "REGION_NAMES", "THEORY_REGIONS",
           "register", "unregister", "get", "find", "names", "regions", "bundled"]

# the cavitation conditions a theory may support, with the words the FMU's film_region description uses
REGION_TEXT = {
    "dynamic": "positive pressure of wedge + squeeze; Gumbel for a 2-D film",
    "fixed": "0..pi, the paper's",
    "reynolds": "Swift-Stieber",
}

# the kernel numbers the regions in REGION_TEXT's order (kernel_contract.REGION_CODES, REGION_* in C)
REGION_CODES = {name: code for code, name in enumerate(REGION_TEXT)}

_THEORIES: dict[str, FilmTheory] = {}


def register(theory: type[FilmTheory], name: str, regions: Iterable[str],
             kernel_code: int | None = None) -> FilmTheory:
    """Register the `FilmTheory` subclass `theory` as film model `name` with its cavitation `regions`
    (names of REGION_TEXT) and its C kernel code (None: none, the Python engine only); returns the
    registered instance. A name or kernel code already in use is refused (ValueError)."""
    regions = tuple(regions)
    if not (isinstance(name, str) and name):
        raise ValueError(f"a film theory's name must be a non-empty string, got {name!r}")
    if name in _THEORIES:
        raise ValueError(f"film theory {name!r} is registered already (unregister it first)")
    if not (isinstance(theory, type) and issubclass(theory, FilmTheory)):
        raise ValueError(f"film theory {name!r}: {theory!r} is not a FilmTheory subclass")
    unknown = [r for r in regions if r not in REGION_TEXT]
    if not regions or unknown:
        raise ValueError(f"film theory {name!r}: regions must be a non-empty choice of {list(REGION_TEXT)} "
                         f"(a new one needs a line in films.REGION_TEXT), got {list(regions)}")
    if kernel_code is not None:
        if isinstance(kernel_code, bool) or not isinstance(kernel_code, int) or kernel_code < 0:
            raise ValueError(f"film theory {name!r}: kernel_code must be an integer >= 0 or None, got {kernel_code!r}")
        taken = [t.name for t in _THEORIES.values() if t.kernel_code == kernel_code]
        if taken:
            raise ValueError(f"film theory {name!r}: kernel code {kernel_code} is {taken[0]!r}'s")
    instance = theory(name, regions, kernel_code)
    _THEORIES[name] = instance
    return instance


def unregister(name: str) -> FilmTheory:
    """Remove film theory `name` from the registry and return it (KeyError if it is not there)."""
    if name not in _THEORIES:
        raise KeyError(f"no film theory {name!r} registered (registered: {list(_THEORIES)})")
    return _THEORIES.pop(name)


def find(name: str) -> FilmTheory | None:
    """The theory registered as `name`, or None."""
    return _THEORIES.get(name) if isinstance(name, str) else None


def get(name: str) -> FilmTheory:
    """The theory registered as `name` (KeyError naming the registered ones if there is none)."""
    theory = find(name)
    if theory is None:
        raise KeyError(f"no film theory {name!r} registered (registered: {list(_THEORIES)})")
    return theory


def names() -> tuple[str, ...]:
    """The registered theories' names, in the order of registration."""
    return tuple(_THEORIES)


def regions() -> tuple[str, ...]:
    """The cavitation regions of the registered theories, in the order they first appear."""
    return tuple(dict.fromkeys(r for t in _THEORIES.values() for r in t.regions))


def bundled() -> tuple[FilmTheory, ...]:
    """The theories this package registers itself (the lines at the end of this file), in order:
    the ones the C kernel's contract numbers (kernel_contract.THEORY_CODES)."""
    return _BUNDLED


class _LiveNames(Sequence):
    """A read-only tuple-like view of the registry that follows registrations (for `in`, iteration,
    messages)."""

    def __init__(self, source: Callable[[], tuple[str, ...]]) -> None:
        self._source = source

    def __getitem__(self, index):
        return self._source()[index]

    def __len__(self) -> int:
        return len(self._source())

    def __contains__(self, value: object) -> bool:
        return value in self._source()

    def __iter__(self) -> Iterator[str]:
        return iter(self._source())

    def __eq__(self, other: object) -> bool:
        if isinstance(other, (tuple, list, _LiveNames)):
            return tuple(self) == tuple(other)
        return NotImplemented

    __hash__ = None

    def __repr__(self) -> str:
        return repr(self._source())


class _LiveRegions(Mapping):
    """A read-only {theory name: its regions} view of the registry that follows registrations."""

    def __getitem__(self, name: str) -> tuple[str, ...]:
        return _THEORIES[name].regions

    def __len__(self) -> int:
        return len(_THEORIES)

    def __iter__(self) -> Iterator[str]:
        return iter(list(_THEORIES))

    def __repr__(self) -> str:
        return repr({k: t.regions for k, t in _THEORIES.items()})


THEORY_NAMES: Sequence[str] = _LiveNames(names)        # the registered theories
REGION_NAMES: Sequence[str] = _LiveNames(regions)      # their cavitation regions
THEORY_REGIONS: Mapping[str, tuple[str, ...]] = _LiveRegions()

# ------------------------------------------------------------------ the registry: one line per theory
register(ShortFilm, "short", ("dynamic", "fixed"), kernel_code=0)
register(LongFilm, "long", ("dynamic", "fixed"), kernel_code=1)
register(FiniteFilm, "finite", reynolds.REGIONS, kernel_code=2)
_BUNDLED = tuple(_THEORIES.values())
