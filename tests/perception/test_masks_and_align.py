import numpy as np
import pytest
from PIL import Image

from bidemosyn.capture import load_capture
from bidemosyn.perception.synthetic import save_synthetic
from bidemosyn.errors import InputError, UnknownNameError
from bidemosyn.geometry import make_T, rot_z
from bidemosyn.perception import ObjectEstimate, ObjectSpec, align, align_all, perceive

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


def _est(T):
    return ObjectEstimate(T, np.ones(3), np.zeros((0, 3)), np.zeros((0, 3), np.uint8), np.zeros((2, 2), bool))


def test_align_is_eq11_and_carries_the_grasp():
    T_demo = make_T(rot_z(0.3), [0.1, 0.2, 0.05])
    T_cap = make_T(rot_z(1.1), [-0.2, 0.1, 0.05])
    T = align(_est(T_demo), _est(T_cap))
    assert np.allclose(T @ T_demo, T_cap)
    G_obj = make_T(rot_z(0.2), [0.0, 0.02, 0.1])  # a grasp fixed to the object
    assert np.allclose(T @ (T_demo @ G_obj), T_cap @ G_obj)
    assert np.allclose(align(T_demo, T_cap), T)
    # independent of the body frame chosen for the object
    X = make_T(rot_z(0.7), [0.01, 0.0, -0.02])
    assert np.allclose(align(T_demo @ X, T_cap @ X), T)


def test_align_all_requires_every_name():
    e = _est(np.eye(4))
    out = align_all({"a": e}, {"a": e})
    assert np.allclose(out["a"], np.eye(4))
    with pytest.raises(UnknownNameError, match="'b'"):
        align_all({"a": e}, {"b": e})


def test_perceive_rejects_duplicate_names(render):
    cap = render(pouring())
    s = ObjectSpec("x", "bottle", "bottle")
    with pytest.raises(InputError, match="unique"):
        perceive(cap, [s, s])
