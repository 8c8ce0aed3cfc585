"""Shared fixtures: the repository, its scenarios and the `vibrobot` command line, whose
output files the package must reproduce exactly."""

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `vibrobot` binary: $VIBROBOT_CLI, else the workspace's debug build (built here
    if it is missing or stale)."""
    given = os.environ.get("VIBROBOT_CLI")
    if given:
        return Path(given)
    subprocess.run(["cargo", "build", "--quiet", "--locked", "-p", "vibrobot-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "vibrobot"


@pytest.fixture
def run_cli(cli, tmp_path):
    """Runs `vibrobot ARGS... --out DIR` and returns DIR."""

    def run(*args: str) -> Path:
        out = tmp_path / f"out{len(list(tmp_path.iterdir()))}"
        subprocess.run([str(cli), *args, "--out", str(out)], check=True, capture_output=True, text=True)
        return out

    return run


def read_csv(path: Path):
    """Header and the columns of a CSV file as lists of text."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {h: [r[i] for r in body] for i, h in enumerate(header)}


def numbers(texts):
    """CSV numbers as float64 (shortest round-trip text: exact); empty fields as NaN."""
    return np.array([float(t) if t != "" else np.nan for t in texts], dtype=np.float64)


def read_json(path: Path):
    return json.loads(path.read_text())


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal bit for bit (NaN equal to NaN of the same bits)."""
    a, b = np.ascontiguousarray(a, dtype=np.float64), np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(np.all(a.view(np.uint64) == b.view(np.uint64)))


def same_column(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal columns: float columns bit for bit (NaN included), others element by element."""
    if a.dtype == np.float64:
        return same_bits(a, b)
    return a.shape == b.shape and bool(np.array_equal(a, b))
