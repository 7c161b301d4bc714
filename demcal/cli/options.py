"""Shared options: numeric ones, each read by demcal's one number parser
(demcal.core.numbers), and the heap's view."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

import typer

from demcal.core.numbers import MAX_SEEDS, count_parser, number_parser


def seeds_option(what: str, low: int = 1) -> Any:
    """``--seeds``-like options: a whole number from ``low`` to MAX_SEEDS (each a run)."""
    return typer.Option(help=f"{what}, {low} to {MAX_SEEDS}.", parser=count_parser(low, MAX_SEEDS))


def number_option(
    help_text: str, low: float | None = None, high: float | None = None, name: str | None = None
) -> Any:
    """A numeric option read by demcal.core.numbers (no ``1_460``, no ``nan``)."""
    names = (name,) if name else ()
    return typer.Option(*names, help=help_text, parser=number_parser(low, high))


ViewOption = Annotated[
    str | None,
    typer.Option(
        "--view",
        help="walls (a profile per wall, the default) or outline (the highest grain over the "
        "depth, as a photo through the wall sees it): measure.view.",
        show_default=False,
    ),
]


@dataclass(frozen=True)
class PrecisionPair:
    """``--precision`` as parsed: the 95 % half-widths (± μs, ± μr) a pin needs."""

    mu_s: float
    mu_r: float

    @property
    def pair(self) -> tuple[float, float]:
        return self.mu_s, self.mu_r


def precision_option(text: str) -> PrecisionPair:
    """``--precision mu_s=X,mu_r=Y`` as (X, Y), both positive and finite (ValueError, which
    the command line says in one line as for every option); the parser of PrecisionOption."""
    import math

    from demcal.core.text import escaped

    given: dict[str, float] = {}
    for part in text.split(","):
        name, _, value = part.partition("=")
        name = name.strip()
        if name not in ("mu_s", "mu_r") or name in given:
            raise ValueError(f"{escaped(text)[:80]}: give mu_s=X,mu_r=Y")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not (math.isfinite(number) and number > 0):
            raise ValueError(f"{name}={escaped(value)[:40]}: a positive number")
        given[name] = number
    if len(given) != 2:
        raise ValueError(f"{escaped(text)[:80]}: give mu_s=X,mu_r=Y")
    return PrecisionPair(given["mu_s"], given["mu_r"])


PrecisionOption = Annotated[
    PrecisionPair | None,
    typer.Option(
        help="The 95 % half-widths that pin a pair, as mu_s=0.05,mu_r=0.01 (μr in the "
        "case's convention) [default: an eighth of the range along each friction].",
        parser=precision_option,
        metavar="mu_s=X,mu_r=Y",
        show_default=False,
    ),
]
