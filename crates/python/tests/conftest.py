"""Shared fixtures of the bindings' tests: the embedded catalog, the
repository root, and the `mrr` binary whose JSON the bindings must equal
(`MRR_BIN`, set by the Rust test that runs this suite)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import mrr

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def catalog():
    return mrr.Catalog.embedded()


@pytest.fixture(scope="session")
def root():
    return ROOT


def _bin():
    b = os.environ.get("MRR_BIN")
    if not b:
        pytest.skip("MRR_BIN is not set: the CLI comparisons need the mrr binary")
    return b


@pytest.fixture(scope="session")
def cli():
    """Run `mrr ARGS`; returns (exit code, stdout, stderr)."""
    b = _bin()

    def run(*args):
        p = subprocess.run([b, *args], capture_output=True, text=True, cwd=ROOT)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """Run `mrr ARGS --format json`, which must succeed, and parse it."""

    def run(*args):
        code, out, err = cli(*args, "--format", "json")
        assert code == 0, err
        return json.loads(out)

    return run
