"""The Promela export, and SPIN's verdict on it where SPIN is installed."""

import re
import shutil
import subprocess

import pytest

from verifier.cli import main
from verifier.studies.promela import parse_configuration, promela_model
from verifier.world.grid import S, parse_view_key
from verifier.world.rules import paper_table

PAPER = paper_table()


def test_configuration_format():
    assert parse_configuration("0,0;1,1,2") == [(0, 0), (1, 1), (1, 1)]
    with pytest.raises(ValueError):
        parse_configuration("0,1")


def test_export_writes_the_table_and_robots(tmp_path, capsys):
    out = tmp_path / "m.pml"
    assert main(["export-promela", "--config", "0,0;0,2;1,1", "-o", str(out)]) == 0
    text = out.read_text()
    assert "#define N 3" in text and "table[8] = 3;" in text and "assert(reach == N)" in text
    assert main(["export-promela", "--config", "0,0;0,4"]) == 2


def spin_errors(table, config, tmp_path):
    if not (shutil.which("spin") and shutil.which("gcc")):
        pytest.skip("SPIN or gcc absent: apt-get install spin gcc to run this test")
    (tmp_path / "m.pml").write_text(promela_model(table, parse_configuration(config)))
    subprocess.run(["spin", "-a", "m.pml"], cwd=tmp_path, check=True, capture_output=True)
    subprocess.run(["gcc", "-O2", "-DSAFETY", "-o", "pan", "pan.c"], cwd=tmp_path, check=True, capture_output=True)
    out = subprocess.run(["./pan"], cwd=tmp_path, capture_output=True, text=True).stdout
    return int(re.search(r"errors: (\d+)", out).group(1))


def test_spin_agrees_the_paper_keeps_a_line_connected(tmp_path):
    assert spin_errors(PAPER, "0,0;0,2;0,4", tmp_path) == 0


def test_spin_catches_a_disconnecting_table(tmp_path):
    view = parse_view_key("100000")
    broken = PAPER._replace(moves=tuple(S if v == view else m for v, m in enumerate(PAPER.moves)))
    assert spin_errors(broken, "0,0;0,2", tmp_path) > 0
