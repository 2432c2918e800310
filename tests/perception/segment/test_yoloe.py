import importlib.util

import pytest

from bidemosyn.errors import InputError, MissingExtraError
from bidemosyn.perception import make_segmenter


def test_yoloe_needs_a_weights_file(tmp_path):
    with pytest.raises(InputError, match="weights"):
        make_segmenter("yoloe")
    with pytest.raises(InputError, match="weights"):
        make_segmenter("yoloe", weights=tmp_path / "missing.pt")


@pytest.mark.skipif(importlib.util.find_spec("ultralytics") is not None, reason="ultralytics is installed")
def test_yoloe_without_ultralytics_names_the_extra(tmp_path):
    w = tmp_path / "yoloe.pt"
    w.write_bytes(b"not used")
    with pytest.raises(MissingExtraError, match=r"bidemosyn\[yoloe\]"):
        make_segmenter("yoloe", weights=w)


@pytest.mark.skipif(importlib.util.find_spec("ultralytics") is None, reason="ultralytics is not installed")
def test_yoloe_backend_finds_ultralytics():
    from bidemosyn.perception.segment.yoloe import _import

    assert hasattr(_import(), "YOLOE")
