"""Project-wide pytest options: --runslow runs the long physics cases (marked slow)."""
import pytest


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run the long tests marked slow (10-minute runs, full sweeps)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="long run: use --runslow (CI runs the fast subset)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
