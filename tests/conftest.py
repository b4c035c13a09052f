"""Fixtures shared by every test: the hand-written answers on the path, and one no-network guard."""

import socket
import sys
from pathlib import Path

import pytest

# Hand-written fixtures live in tests/handwritten; make them importable as `handwritten` (and fakes.py).
sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture
def no_network(monkeypatch):
    """Fail any outgoing connection (TCP or UDP connect, IPv4/IPv6, and name lookups) during the test."""
    def refuse(*a, **k):
        raise AssertionError("the test tried to open a network connection")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket.socket, "connect_ex", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    monkeypatch.setattr(socket, "getaddrinfo", refuse)
