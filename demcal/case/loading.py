"""Case files: read (size-limited, UTF-8), parsed as YAML, ``--set`` overrides
applied, validated into a `Case`."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from demcal.case.model import Case, case_from_dict
from demcal.case.overrides import apply_override
from demcal.case.yaml_io import parse_yaml
from demcal.core.errors import CaseError
from demcal.core.inputs import MAX_CASE_BYTES, read_text
from demcal.core.paths import package_data_dir


def read_case_data(path: str | Path) -> dict[str, Any]:
    """Read a case file into a plain mapping (not yet validated), through the guarded
    door (`demcal.core.inputs`: a regular file of at most MAX_CASE_BYTES, UTF-8)."""
    path = Path(path)
    text = read_text(path, "case file", MAX_CASE_BYTES, CaseError)
    data = parse_yaml(text, str(path))
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise CaseError(f"{path}: a case must be a mapping of keys, got {type(data).__name__}")
    return data


def load_case(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Case:
    """Load, override (``key.path=value`` strings) and validate a case file (or a
    packaged case by name, `resolve_case`)."""
    path = resolve_case(path)
    original = read_case_data(path)
    data = original
    for assignment in overrides:
        data = apply_override(data, assignment)
    try:
        return case_from_dict(data, str(path))
    except CaseError:
        if not overrides:
            raise
    # the file alone is a case: the refused value came from --set, and is named so
    case_from_dict(original, str(path))
    return case_from_dict(data, f"{path} with --set {' '.join(overrides)}")


def packaged_cases() -> dict[str, Path]:
    """The case files shipped with demcal, by name (``stability/NAME`` for those)."""
    root = package_data_dir("cases")
    found = {path.stem: path for path in sorted(root.glob("*.yaml"))}
    found |= {f"stability/{p.stem}": p for p in sorted((root / "stability").glob("*.yaml"))}
    return found


def case_summary(path: Path) -> str:
    """The first sentence of a case file's opening comment: what it is (a sentence may
    run over several comment lines)."""
    words: list[str] = []
    for line in read_text(path, "case file", MAX_CASE_BYTES, CaseError).splitlines():
        if not line.startswith("#") or not line.lstrip("# ").strip():
            if words:
                break
            continue
        words.append(line.lstrip("# ").strip())
    text = " ".join(words)
    end = next((i for i, c in enumerate(text) if c == "." and text[i + 1 : i + 2] in (" ", "")), -1)
    return text[: end + 1] if end >= 0 else text


def resolve_case(text: str | Path) -> Path:
    """A case file's path: as given when it exists, else a packaged case of that name
    (``glass_spheres``, ``smoke``, ``stability/mu_s_high``), so that a case shipped with
    demcal is reachable from any folder."""
    path = Path(text)
    if os.path.lexists(path):
        return path
    name = str(text).removesuffix(".yaml").removeprefix("cases/")
    packaged = packaged_cases()
    if name in packaged:
        return packaged[name]
    raise CaseError(
        f"{path}: cannot read case file (no such file, and no packaged case of that name; "
        f"`demcal cases` lists them: {', '.join(n for n in packaged if '/' not in n)})"
    )
