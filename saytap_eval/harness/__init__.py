"""The sampling harness: language-model providers, the sampling loop and the recordings.

``providers`` (the provider boundary, its options and the registry of providers by name),
``openai_provider``, ``local`` (a llama.cpp server for a GGUF file), ``recordings`` (replay and
record answer sets), ``redact`` (the one sanitizer for text from
outside: keys masked in every field, only storable characters kept), ``run`` (the sampling loop:
requests, retries, resume, the trial log).

Rule: imports ``saytap_eval.runs``, ``saytap_eval.language``, ``saytap_eval.registry``,
``saytap_eval.errors`` and ``saytap_eval.paths``; never sim, report, experiment or cli.
"""
