"""Config and scene validation: JSON Schema (jsonschema) plus messages that name key and range."""
from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml
import re


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads 1e-6 and 5.0e7 as floats (YAML 1.1 wants a sign and a dot)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                   |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                   |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                   |[-+]?\.(?:inf|Inf|INF)
                   |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def yaml_load(text: str):
    """Parse YAML text with the float-friendly safe loader."""
    return yaml.load(text, Loader=_Loader)


class ConfigError(ValueError):
    """A bad input: the message names the key and the allowed range. The CLI exits with code 2."""


@lru_cache(maxsize=None)
def load_schema(name: str) -> dict:
    """A schema shipped in silostudy/schemas/<name>.schema.yaml."""
    text = resources.files("silostudy").joinpath("schemas", f"{name}.schema.yaml").read_text()
    return yaml_load(text)


def read_yaml(path: str | Path) -> dict:
    """Parse a YAML mapping; a missing or unreadable file is a ConfigError."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"no such file: {p}")
    try:
        doc = yaml_load(p.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"{p}: expected a mapping of keys at the top level")
    return doc


def _describe(error: jsonschema.ValidationError) -> str:
    key = ".".join(str(k) for k in error.absolute_path) or "(top level)"
    allowed = error.schema.get("description") if isinstance(error.schema, dict) else None
    if allowed is None and error.validator in ("minimum", "maximum", "exclusiveMinimum",
                                                "exclusiveMaximum", "type", "enum"):
        allowed = f"{error.validator} {error.validator_value}"
    text = f"key '{key}': {error.message}"
    return f"{text} (allowed: {allowed})" if allowed else text


def check(doc: Any, schema_name: str, what: str) -> None:
    """Validate `doc` against a shipped schema; raise ConfigError listing every problem."""
    validator = jsonschema.Draft202012Validator(load_schema(schema_name))
    errors = sorted(validator.iter_errors(doc), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        lines = "\n  ".join(_describe(e) for e in errors)
        raise ConfigError(f"invalid {what}:\n  {lines}")
