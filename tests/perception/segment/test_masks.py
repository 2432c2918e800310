import numpy as np
import pytest
from PIL import Image

from bidemosyn.capture import load_capture
from bidemosyn.perception.synthetic import save_synthetic
from bidemosyn.errors import InputError
from bidemosyn.perception import perceive

from tests.perception.perception_scenes import pouring


def test_masks_segmenter_reads_one_png_per_object(render, tmp_path, pouring_specs):
    cap = render(pouring())
    save_synthetic(cap, tmp_path / "c", masks=True)
    loaded = load_capture(tmp_path / "c")
    est = perceive(loaded, pouring_specs, "masks")
    for n in ("bottle", "mug"):
        assert (est[n].mask & ~cap.meta["gt"][n]["mask"]).sum() == 0
        assert np.linalg.norm(est[n].T_world_obj[:3, 3] - cap.meta["gt"][n]["T_world_obj"][:3, 3]) < 0.003
        assert est[n].colors.dtype == np.uint8 and len(est[n].colors) == len(est[n].points)


def test_masks_segmenter_errors_name_the_object(render, tmp_path, pouring_specs):
    cap = render(pouring())
    save_synthetic(cap, tmp_path / "c", masks=True)
    (tmp_path / "c" / "masks" / "mug.png").unlink()
    loaded = load_capture(tmp_path / "c")
    with pytest.raises(InputError, match="'mug'.*not found"):
        perceive(loaded, pouring_specs, "masks")
    Image.fromarray(np.zeros((540, 960), np.uint8)).save(tmp_path / "c" / "masks" / "mug.png")
    with pytest.raises(InputError, match="'mug'.*empty"):
        perceive(loaded, pouring_specs, "masks")
    # a mask that covers only the table: no 3-D points above it
    table_only = np.zeros((540, 960), np.uint8)
    table_only[500:530, 100:200] = 255
    Image.fromarray(table_only).save(tmp_path / "c" / "masks" / "mug.png")
    with pytest.raises(InputError, match="'mug'.*valid 3-D points"):
        perceive(loaded, pouring_specs, "masks")


