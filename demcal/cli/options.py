"""Shared options: numeric ones, each read by demcal's one number parser
(demcal.core.numbers), and the heap's view."""

from __future__ import annotations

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
