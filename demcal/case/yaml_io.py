"""YAML read safely, with the YAML 1.2 core schema's scalars.

PyYAML speaks YAML 1.1, where ``010`` is octal 8, ``1:20`` is 80 (base 60), ``1e-4``
is a string and ``yes`` a boolean. A case file is read by the 1.2 core schema
instead: decimal integers (``0o`` octal and ``0x`` hex spelt out), floats with or
without a dot, ``true``/``false``, ``null``; anything else is a string, which the
schema then refuses where a number belongs. No object tags, no duplicate keys, no
complex (non-scalar) keys, and merge keys (``<<``) are refused by name.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from demcal.core.errors import CaseError

# Longest key path and value text a --set or a case may nest or hold.
MAX_DEPTH = 32


# libyaml's parser where PyYAML was built with it (Debian's and the wheels are): the
# same safe constructors and resolvers, parsed five times faster (a 10 000-sphere
# clump list: 2 s instead of 12 on a loaded machine).
_SAFE_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _CaseLoader(_SAFE_LOADER):  # type: ignore[misc]
    """SafeLoader with the YAML 1.2 core schema's implicit scalars (see above)."""


_CaseLoader.yaml_implicit_resolvers = {}
_RESOLVERS = {
    "tag:yaml.org,2002:bool": (r"^(?:true|True|TRUE|false|False|FALSE)$", "tTfF"),
    "tag:yaml.org,2002:null": (r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
    "tag:yaml.org,2002:int": (r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", "-+0123456789"),
    "tag:yaml.org,2002:float": (
        r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        "-+0123456789.",
    ),
}
for _tag, (_pattern, _first) in _RESOLVERS.items():
    _CaseLoader.add_implicit_resolver(_tag, re.compile(_pattern), list(_first))


def _construct_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> int:
    text = str(loader.construct_scalar(node))
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    return int(text, 10)  # 010 is ten, as YAML 1.2 reads it


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    mapping: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        line = key_node.start_mark.line + 1
        if not isinstance(key_node, yaml.ScalarNode):
            raise CaseError(f"line {line}: a key must be a plain name, not a list or mapping")
        if key_node.tag == "tag:yaml.org,2002:merge" or key_node.value == "<<":
            raise CaseError(
                f"line {line}: YAML merge keys (<<) are not supported; write the keys out"
            )
        key = loader.construct_object(key_node)
        if key in mapping:
            raise CaseError(f"duplicate key {key!r} (line {line})")
        mapping[key] = loader.construct_object(value_node)
    return mapping


_CaseLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_CaseLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


# The most values a document may hold once its aliases are expanded: a 10 000-sphere
# clump list is about 90 000; "billion laughs" (aliases of aliases) would be millions.
MAX_EXPANDED_VALUES = 200_000


def _expanded_size(node: yaml.Node, sizes: dict[int, int]) -> int:
    """Values in ``node`` with every alias expanded (a shared node counted each time it is
    referred to), computed once per node."""
    known = sizes.get(id(node))
    if known is not None:
        return known
    if isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(child, sizes) for child in node.value)
    elif isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, sizes) + _expanded_size(v, sizes) for k, v in node.value)
    else:
        size = 1
    sizes[id(node)] = size
    return size


def _load_bounded(text: str) -> Any:
    loader = _CaseLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, {}) > MAX_EXPANDED_VALUES:
            raise CaseError(
                f"the YAML expands to over {MAX_EXPANDED_VALUES} values through its anchors "
                "and aliases; write the values out"
            )
        return loader.construct_document(node)
    finally:
        loader.dispose()


def parse_yaml(text: str, source: str) -> Any:
    """Parse YAML text safely (see the module docstring); CaseError naming ``source``."""
    try:
        return _load_bounded(text)  # a SafeLoader subclass
    except CaseError as err:
        raise CaseError(f"{source}: {err}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise CaseError(f"{source}:{where}: not valid YAML: {problem}") from None
    except RecursionError:
        raise CaseError(f"{source}: YAML nested too deeply") from None
