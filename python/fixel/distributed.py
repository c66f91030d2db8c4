"""A catalog planned on a Dask cluster: one task per part.

Each task plans one part of the catalog (the same library call as
``fixel plan CATALOG`` and the planner service), and the rows come back in
catalog order, equal to the one-machine run's: a row holds no time and its
plan id is the part's place in the catalog. Workers read the catalog and
its part files themselves, so they need the same paths (a shared file
system, or the same checkout on every machine) and ``fixel`` installed::

    from dask.distributed import Client
    import fixel.distributed
    client = Client("tcp://scheduler:8786")
    rows = fixel.distributed.plan_catalog("parts/catalog.json", client)

Dask is an optional dependency (``pip install "./python[dask]"``).
"""

from __future__ import annotations

import json
import os
import threading
from typing import Any, Dict, List, Optional, Tuple, Union

from . import _fixel

PathLike = Union[str, "os.PathLike[str]"]


_loaded: Dict[Tuple[str, int, int], Any] = {}
_lock = threading.Lock()


def _catalog(path: str) -> Any:
    """The worker's copy of the catalog, read once per version of its file
    (a changed catalog is read again)."""
    st = os.stat(path)
    key = (path, st.st_mtime_ns, st.st_size)
    with _lock:
        if key not in _loaded:
            _loaded.clear()
            _loaded[key] = _fixel.Catalog(path)
        return _loaded[key]


def plan_part(catalog: str, index: int) -> Dict[str, Any]:
    """The row of the catalog's part at ``index`` (what one task computes).

    The native call releases the GIL, so a worker's threads plan parts in
    parallel."""
    return json.loads(_catalog(catalog).plan(index))


def plan_catalog(catalog: PathLike, client: Any, *, retries: int = 0, priority: Optional[Dict[int, int]] = None) -> List[Dict[str, Any]]:
    """Every part of ``catalog`` planned on the Dask ``client``'s cluster, one
    task per part; the rows in catalog order (as :func:`fixel.plan_catalog`).

    The catalog is read here first, so a bad catalog raises
    :class:`fixel.InputError` before any task is sent. ``priority`` maps a
    part's index to a Dask priority (e.g. the slowest parts first).
    """
    path = os.path.abspath(os.fspath(catalog))
    parts = _fixel.Catalog(path).parts()
    futures = [
        client.submit(
            plan_part,
            path,
            i,
            pure=False,
            retries=retries,
            priority=(priority or {}).get(i, 0),
        )
        for i in range(len(parts))
    ]
    return client.gather(futures)
