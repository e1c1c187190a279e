"""Fixtures of the sweep tests: the example study run once serially, and a running Dask cluster.

Session-scoped: the reference run is shared by test_dataset, test_plot and test_execute.
"""

from __future__ import annotations

import pytest
from sweep_support import EXAMPLE, invoke

from samtb.sweep import local_cluster, open_study


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """The example study run serially in this process through the CLI: (dataset, output path, stdout)."""
    out = tmp_path_factory.mktemp("reference") / "study.nc"
    res = invoke("sweep", EXAMPLE, "-o", out, "--workers", "1")
    assert res.exit_code == 0, res.output + res.stderr
    return open_study(out), out, res.output


@pytest.fixture(scope="session")
def cluster():
    """A running Dask LocalCluster of 2 single-threaded processes, shared by the tests that need one."""
    with local_cluster(2) as c:
        yield c
