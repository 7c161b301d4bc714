"""`demcal init`: a commented case file to start your own material from
(``templates/case_template.yaml``, shipped with demcal); never over an existing file."""

from __future__ import annotations

import os
import re
from pathlib import Path

from demcal.core.atomic import create_text_atomic
from demcal.core.errors import UsageError
from demcal.core.inputs import MAX_CASE_BYTES, read_text
from demcal.core.output_paths import output_file
from demcal.core.paths import package_data_dir

TEMPLATE_NAME = "case_template.yaml"


# a case's name (demcal.case.model: letters, digits, '_', '.' and '-', at most 64)
VALID_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}")


def case_template() -> str:
    """The commented case template's text."""
    return read_text(package_data_dir("templates") / TEMPLATE_NAME, "case template", MAX_CASE_BYTES)


def named_template(stem: str) -> str:
    """The template with ``name:`` the file's own stem (``my_sand.yaml``: my_sand), where
    that is a valid case name; else the template's own."""
    text = case_template()
    if not VALID_NAME.fullmatch(stem):
        return text
    return text.replace("name: my_material ", f"name: {stem} ", 1)


def write_case_template(path: str | Path) -> Path:
    """Write the template to ``path`` (a new .yaml file); UsageError if anything stands
    there already (a file, a link, a folder): a case of yours is never overwritten."""
    path = output_file(path, (".yaml", ".yml"))
    if os.path.lexists(path):
        raise UsageError(f"{path}: exists; demcal init never overwrites a file (give a new name)")
    # whole or not at all (a full disk leaves nothing), and never over a file that
    # appeared meanwhile
    if not create_text_atomic(path, named_template(path.stem)):
        raise UsageError(f"{path}: exists; demcal init never overwrites a file")
    return path
