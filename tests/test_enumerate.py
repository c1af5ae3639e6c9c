"""The enumerator against OEIS and against a naive grow-and-dedupe enumeration (docs/spec.md §4)."""

import json
from math import comb

import pytest
from reference import naive_animals

from verifier.cli import main
from verifier.world.enumerate import (
    compositions,
    count_with_multiplicity,
    fixed_configurations,
    mirror_classes,
    multiplicity_configurations,
)
from verifier.world.grid import is_connected, mirror_packed, pack, unpack

A001207 = [1, 3, 11, 44, 186, 814, 3652, 16689, 77359]
UP_TO_MIRROR = [1, 2, 7, 24, 99, 416, 1852, 8386, 38797]


@pytest.mark.parametrize("n", range(1, 10))
def test_counts_match_oeis(n):
    masks = list(fixed_configurations(n))
    assert len(masks) == A001207[n - 1]
    assert sum(1 for _ in mirror_classes(n)) == UP_TO_MIRROR[n - 1]


@pytest.mark.parametrize("n", range(1, 7))
def test_equals_naive_enumeration(n):
    masks = list(fixed_configurations(n))
    assert len(masks) == len(set(masks))
    assert set(masks) == naive_animals(n)
    for mask in masks:
        cells = unpack(mask)
        assert len(cells) == n and is_connected(cells) and pack(cells) == mask


@pytest.mark.parametrize("n", range(1, 7))
def test_mirror_classes_are_one_per_class(n):
    reps = set(mirror_classes(n))
    classes = {min(m, mirror_packed(m)) for m in fixed_configurations(n)}
    assert reps == classes


def test_compositions():
    assert list(compositions(4, 2)) == [(1, 3), (2, 2), (3, 1)]
    assert all(sum(p) == 7 and min(p) >= 1 for p in compositions(7, 3))
    assert sum(1 for _ in compositions(7, 3)) == comb(6, 2)


@pytest.mark.parametrize("n", range(1, 6))
def test_multiplicity_family(n):
    configs = list(multiplicity_configurations(n))
    assert len(configs) == len(set(configs))
    fixed = {k: A001207[k - 1] for k in range(1, n + 1)}
    assert len(configs) == count_with_multiplicity(fixed, n)
    for mask, counts in configs:
        assert sum(counts) == n and min(counts) >= 1 and len(counts) == len(unpack(mask))


def test_enumerate_json_document(capsys):
    assert main(["enumerate", "--max-robots", "6", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["max_robots"] == 6
    assert [row["n"] for row in doc["per_n"]] == list(range(1, 7))
    assert [row["fixed"] for row in doc["per_n"]] == A001207[:6]
    assert [row["up_to_mirror"] for row in doc["per_n"]] == UP_TO_MIRROR[:6]
    assert [row["with_multiplicity"] for row in doc["per_n"]] == [1, 4, 18, 87, 441, 2310]
    assert set(doc["per_n"][0]) == {"n", "fixed", "up_to_mirror", "with_multiplicity", "seconds"}


@pytest.mark.parametrize("argv", [["enumerate"], ["enumerate", "--max-robots", "x"],
                                  ["enumerate", "--max-robots", "-1"], ["nonsense"],
                                  ["enumerate", "--max-robots", "3", "--bogus"]])
def test_bad_usage_is_one_line_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:")
