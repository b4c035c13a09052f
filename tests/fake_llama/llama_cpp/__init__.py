"""A stand-in for llama-cpp-python, for tests only: its server answers with a HAND-WRITTEN text."""
