"""Price tables for ``report --prices``: per model, USD per million input and output tokens."""

from __future__ import annotations


def load_prices(path) -> dict[str, dict[str, float]]:
    """A price table: model -> {"input": USD per million input tokens, "output": per million output}.

    TOML (``[gpt-4o]`` tables with ``input = 2.5`` and ``output = 10.0``) or JSON of the same shape,
    optionally under a top-level ``models`` key. Raises ValueError with a readable message.
    """
    import tomllib
    from pathlib import Path

    from saytap_eval.runs.jsonio import decode, parse, read_bytes, too_deep

    p = Path(path)
    text = decode(read_bytes(p, "a price file", ValueError, max_bytes=16 * 1024 * 1024), f"price file {p}", ValueError)
    if p.suffix.lower() == ".json":
        data = parse(text, f"price file {p}", ValueError)
    else:
        try:
            data = tomllib.loads(text)
        except (tomllib.TOMLDecodeError, RecursionError) as exc:
            raise ValueError(f"price file {p} is not valid TOML: {exc or 'nested too deeply'}") from None
        if too_deep(data):
            raise ValueError(f"price file {p}: nested too deeply to be a price table")
    data = data.get("models", data) if isinstance(data, dict) else data
    if not isinstance(data, dict):
        raise ValueError(f"price file {p}: expected a table of models")
    out = {}
    for model, row in data.items():
        try:
            prices = {k: float(row[k]) for k in ("input", "output")}
        except (TypeError, KeyError, ValueError):
            hint = ' (in TOML, quote a model name with dots: ["gpt-4.1"])' if isinstance(row, dict) and row and \
                all(isinstance(v, dict) for v in row.values()) else ""
            raise ValueError(f"price file {p}: model {model!r} needs numbers 'input' and 'output' "
                             f"(USD per million tokens){hint}") from None
        if min(prices.values()) < 0:
            raise ValueError(f"price file {p}: model {model!r} has a negative price")
        out[str(model)] = prices
    return out


