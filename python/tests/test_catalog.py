"""Catalog runs: in process, by ``fixel plan``, and on a local Dask cluster
of separate worker processes, all with equal rows."""

from __future__ import annotations

import json

import pytest

import fixel
from conftest import EXAMPLES, cli

CATALOG = EXAMPLES / "catalog.json"


@pytest.fixture(scope="module")
def one_machine(tmp_path_factory) -> list[dict]:
    out = tmp_path_factory.mktemp("plan") / "rows.jsonl"
    cli("plan", CATALOG, "--out", out, "--quiet")
    return [json.loads(l) for l in out.read_text().splitlines()]


def test_the_cli_plans_every_part(one_machine) -> None:
    ids = [p[0] for p in fixel.catalog_parts(CATALOG)]
    assert [r["id"] for r in one_machine] == ids
    kinds = {r["planner"] for r in one_machine}
    assert kinds == {"grasp", "jaws", "regions", "vgrip", "fixture", "sheet"}
    for r in one_machine:
        assert (r["plan"] is None) != (r["error"] is None), r
        if r["plan"] is not None:
            assert r["plan"]["part_id"] == r["id"]
    # the catalog holds parts that cannot be held, reported, not dropped
    assert any(r["error"] and r["error"]["code"] == "NotClosed" for r in one_machine)


def test_in_process_equals_the_cli(one_machine) -> None:
    assert fixel.plan_catalog(CATALOG, threads=2) == one_machine
    assert fixel.plan_catalog(CATALOG, threads=1) == one_machine


def test_a_dask_cluster_equals_one_machine(one_machine) -> None:
    # Dask is a test dependency (.ci/run installs it): missing, this fails.
    from dask import distributed

    import fixel.distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            rows = fixel.distributed.plan_catalog(CATALOG, client)
            workers = {w for w in client.has_what().keys()}
    assert len(workers) == 2
    assert rows == one_machine


def test_a_bad_catalog_fails_before_any_task(tmp_path) -> None:
    bad = tmp_path / "c.json"
    bad.write_text(json.dumps({"parts": [{"id": 1, "vgrip": {"file": "nowhere.json"}}]}))
    import fixel.distributed

    class NoClient:
        def submit(self, *a, **k):
            raise AssertionError("a task was sent")

    with pytest.raises(fixel.InputError, match="nowhere.json"):
        fixel.distributed.plan_catalog(bad, NoClient())


def test_a_worker_reads_a_changed_catalog_again(tmp_path) -> None:
    import fixel.distributed

    square = {"contacts": [{"p": [-1, 0.5], "n": [1, 0]}, {"p": [1, -0.5], "n": [-1, 0]},
                           {"p": [0.5, -1], "n": [0, 1]}, {"p": [-0.5, 1], "n": [0, -1]}]}
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"parts": [{"id": 1, "grasp": square}]}))
    assert fixel.distributed.plan_part(str(path), 0)["id"] == 1
    path.write_text(json.dumps({"parts": [{"id": 22, "name": "renamed", "grasp": square}]}))
    row = fixel.distributed.plan_part(str(path), 0)
    assert (row["id"], row["name"]) == (22, "renamed")
    with pytest.raises(fixel.InputError, match="no part at index 1"):
        fixel.distributed.plan_part(str(path), 1)
