"""Where demcal's shipped data lives: ``templates/`` and ``cases/``.

In a source checkout (and an editable install) they are the top-level folders beside
``demcal/``; in a built wheel they are installed as the packages ``demcal.templates``
and ``demcal.cases``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

_CHECKOUT = Path(__file__).resolve().parent.parent


def package_data_dir(name: str) -> Path:
    """The folder of shipped data called ``name`` (``templates`` or ``cases``)."""
    beside = _CHECKOUT / name
    if beside.is_dir():
        return beside
    return Path(str(resources.files(f"demcal.{name}")))
