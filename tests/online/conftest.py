"""Fixtures of the online tests: one scene and its LSTM fits, shared by every test module."""
from __future__ import annotations

import pytest

from online.scenes import fit_lstm, scene


@pytest.fixture(scope="session")
def tracks():
    return scene()


@pytest.fixture(scope="session")
def lstm_f5(tracks):
    return fit_lstm(tracks, "f5")


@pytest.fixture(scope="session")
def lstm_f6(tracks):
    return fit_lstm(tracks, "f6", seed=1)
