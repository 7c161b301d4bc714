"""Where demcal's shipped data lives: ``templates/`` and ``cases/``.

In a source checkout (and an editable install) they are the top-level folders beside
``demcal/``; in a built wheel they are installed as the packages ``demcal.templates``
and ``demcal.cases``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

_CHECKOUT = Path(__file__).resolve().parents[2]


def package_data_dir(name: str) -> Path:
    """The folder of shipped data called ``name`` (``templates`` or ``cases``)."""
    beside = _CHECKOUT / name
    if beside.is_dir():
        return beside
    # an installed wheel: a folder without __init__.py, i.e. a namespace package
    spec = importlib.util.find_spec(f"demcal.{name}")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError(f"demcal's {name} folder is not installed")
    return Path(next(iter(spec.submodule_search_locations)))
