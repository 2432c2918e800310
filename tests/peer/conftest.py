from __future__ import annotations

import pytest

from bidemosyn.peer.aloha.peer_import import have_peer

if not have_peer():
    pytest.skip("the aloha extra (gym-aloha, dm-control) is not installed", allow_module_level=True)


@pytest.fixture(scope="session")
def insertion_demo(tmp_path_factory):
    from bidemosyn.peer.aloha.demo_writer import write_demo
    from bidemosyn.peer.aloha.tasks import get_peer_task

    return write_demo(get_peer_task("insertion"), tmp_path_factory.mktemp("peer") / "demo", seed=0)
