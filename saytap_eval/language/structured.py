"""Structured output: each interface's JSON schema as a ``response_format``, and reading JSON answers.

``run --structured`` sends ``{"type": "json_schema", "json_schema": {"name", "strict", "schema"}}``
(OpenAI's form; the request key hashes it, so structured and free answers are recorded apart).
Every answer, structured or not, is read by :func:`read_answer`, which says how it was read:

- ``schema_valid``: the whole answer is one JSON object that matches the interface's schema;
- ``repaired``: a JSON object was found but needed repair: taken out of a code fence or prose,
  trailing commas or single quotes fixed, or schema slips mended (a number written as a string,
  a label in lower case, a row of bits written as a list);
- ``free_text``: no usable JSON; the interface's free-text parser read the answer;
- ``unreadable``: neither form could be read (the verdict is then ``noanswer``).

The JSON form is turned into the free-text form (``Interface.from_json``) and read by the same
parser, so both forms pass the same checks. The schema validator below covers the subset of
JSON Schema the interfaces use (jsonschema is not a dependency).
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

from saytap_eval.language.parsing import ParseResult

FORMATS = ("schema_valid", "repaired", "free_text", "unreadable")


def response_format(iface) -> dict | None:
    """The OpenAI-style ``response_format`` for an interface, or None when it has no schema."""
    if iface.schema is None:
        return None
    name = re.sub(r"[^A-Za-z0-9_-]", "_", f"saytap_{iface.name}")[:64]
    return {"type": "json_schema", "json_schema": {"name": name, "strict": True, "schema": iface.schema}}


def wire_format(rf: dict, style: str = "openai") -> dict:
    """``response_format`` as a server expects it on the wire.

    ``openai``: unchanged (OpenAI and llama.cpp's ``llama-server`` take it). ``json_object``:
    llama-cpp-python's server (``python -m llama_cpp.server``, the local provider) takes
    ``{"type": "json_object", "schema": ...}`` and, at the versions we know, rejects ``json_schema``.
    """
    if style == "openai" or rf.get("type") != "json_schema":
        return rf
    if style == "json_object":
        return {"type": "json_object", "schema": rf["json_schema"]["schema"]}
    raise ValueError(f"unknown response_format style {style!r}")


# --- a small JSON Schema validator (the subset the interfaces use) -------------------------------

_TYPES = {"object": dict, "array": list, "string": str, "boolean": bool}


def validate(obj: Any, schema: dict, path: str = "$") -> list[str]:
    """Problems of ``obj`` against ``schema`` (type, enum, properties, required,
    additionalProperties, pattern, minimum/maximum, exclusiveMinimum/Maximum, items, min/maxItems)."""
    errs: list[str] = []
    t = schema.get("type")
    if t in ("number", "integer"):
        if isinstance(obj, bool) or not isinstance(obj, (int, float)) or not math.isfinite(obj):
            return [f"{path}: expected a number, got {json.dumps(obj)[:40]}"]
        if t == "integer" and not float(obj).is_integer():
            return [f"{path}: expected an integer, got {obj}"]
    elif t in _TYPES and not isinstance(obj, _TYPES[t]):
        return [f"{path}: expected {t}, got {type(obj).__name__}"]
    if "enum" in schema and obj not in schema["enum"]:
        errs.append(f"{path}: {json.dumps(obj)[:40]} is not one of {schema['enum']}")
    for key, test, word in (("minimum", lambda v, b: v >= b, ">="), ("maximum", lambda v, b: v <= b, "<="),
                            ("exclusiveMinimum", lambda v, b: v > b, ">"),
                            ("exclusiveMaximum", lambda v, b: v < b, "<")):
        if key in schema and isinstance(obj, (int, float)) and not test(obj, schema[key]):
            errs.append(f"{path}: {obj} is not {word} {schema[key]}")
    if "pattern" in schema and isinstance(obj, str) and not re.search(schema["pattern"], obj):
        errs.append(f"{path}: {obj[:40]!r} does not match {schema['pattern']}")
    if isinstance(obj, dict):
        props = schema.get("properties", {})
        errs += [f"{path}: missing {k!r}" for k in schema.get("required", []) if k not in obj]
        if schema.get("additionalProperties") is False:
            errs += [f"{path}: unexpected {k!r}" for k in obj if k not in props]
        for k, sub in props.items():
            if k in obj:
                errs += validate(obj[k], sub, f"{path}.{k}")
    if isinstance(obj, list):
        if "minItems" in schema and len(obj) < schema["minItems"]:
            errs.append(f"{path}: fewer than {schema['minItems']} items")
        if "maxItems" in schema and len(obj) > schema["maxItems"]:
            errs.append(f"{path}: more than {schema['maxItems']} items")
        if "items" in schema:
            for i, x in enumerate(obj):
                errs += validate(x, schema["items"], f"{path}[{i}]")
    return errs


# --- finding and mending JSON in model text ------------------------------------------------------

_FENCE = re.compile(r"```(?:json|JSON)?\s*\n?(.*?)```", re.DOTALL)


def _balanced_object(text: str) -> str | None:
    """The first balanced ``{...}`` in text (strings respected), or None."""
    start = text.find("{")
    while start != -1:
        depth, in_str, esc = 0, None, False
        for i in range(start, len(text)):
            ch = text[i]
            if in_str:
                esc = ch == "\\" and not esc
                if ch == in_str and not esc:
                    in_str = None
                continue
            if ch in "\"'":
                in_str = ch
            elif ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0:
                    return text[start:i + 1]
        start = text.find("{", start + 1)
    return None


def _loads(s: str) -> Any:
    try:
        return json.loads(s)
    except (json.JSONDecodeError, RecursionError):
        return None


def extract_json(text: str) -> tuple[Any, bool]:
    """(the JSON value in ``text`` or None, whether it needed repair to be found)."""
    exact = _loads(text.strip())
    if isinstance(exact, dict):
        return exact, False
    candidates = [m.group(1) for m in _FENCE.finditer(text)]
    obj_text = _balanced_object(text)
    if obj_text:
        candidates.append(obj_text)
    for c in candidates:
        for fixed in (c, re.sub(r",\s*([}\]])", r"\1", c)):
            value = _loads(fixed)
            if value is None and "'" in fixed and '"' not in fixed:
                value = _loads(fixed.replace("'", '"'))
            if isinstance(value, dict):
                return value, True
    return None, False


def _mend(obj: Any, schema: dict) -> Any:
    """Schema slips a reader would forgive: numeric strings, label case, bit lists as strings."""
    t = schema.get("type")
    if t == "object" and isinstance(obj, dict):
        props = schema.get("properties", {})
        by_lower = {k.lower(): k for k in props}
        out = {}
        for k, v in obj.items():
            key = k if k in props else by_lower.get(str(k).lower(), k)
            out[key] = _mend(v, props[key]) if key in props else v
        return out
    if t == "number" and isinstance(obj, str):
        try:
            return float(obj.strip())
        except ValueError:
            return obj
    if t == "string" and isinstance(obj, list) and all(x in (0, 1, "0", "1") for x in obj):
        return "".join(str(x) for x in obj)
    if t == "string" and isinstance(obj, str) and "enum" in schema:
        return next((e for e in schema["enum"] if e.lower() == obj.strip().lower()), obj)
    return obj


def read_answer(iface, text: str) -> tuple[ParseResult, str]:
    """Read an answer in either form; returns the ParseResult and one of ``FORMATS``."""
    json_error = None
    if iface.schema is not None and iface.from_json is not None:
        obj, repaired = extract_json(text or "")
        if isinstance(obj, dict):
            errs = validate(obj, iface.schema)
            if errs:
                mended = _mend(obj, iface.schema)
                if not validate(mended, iface.schema):
                    obj, errs, repaired = mended, [], True
            if not errs:
                parsed = iface.parse(iface.from_json(obj))
                if parsed.ok:
                    return parsed, "repaired" if repaired else "schema_valid"
                json_error = f"the JSON answer does not hold a valid answer: {parsed.error}"
            else:
                json_error = f"the JSON answer does not match the schema: {'; '.join(errs[:3])}"
    parsed = iface.parse(text or "")
    if parsed.ok:
        return parsed, "free_text"
    return (ParseResult(error=json_error) if json_error else parsed), "unreadable"
