"""The florence2-sam2 backend on tiny, randomly initialised checkpoints written to a
local folder: the real loading, generation, parsing and SAM2 code paths, no download."""

import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.perception import ObjectSpec, make_segmenter, scene_cloud

from tests.perception.perception_scenes import pouring

torch = pytest.importorskip("torch")
tf = pytest.importorskip("transformers")

LOCS = [f"<loc_{i}>" for i in range(1000)]


def _tokenizer():
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers

    special = ["<pad>", "<s>", "</s>", "<unk>", "<image>"] + LOCS
    words = ["locate", "the", "in", "image.", "bottle", "mug", "blue", "green", "a"]
    vocab = {t: i for i, t in enumerate(special + words)}
    tok = Tokenizer(models.WordLevel(vocab, unk_token="<unk>"))
    tok.pre_tokenizer = pre_tokenizers.Sequence([pre_tokenizers.Split(r"<[^>]+>", "isolated"),
                                                 pre_tokenizers.WhitespaceSplit()])
    tok.decoder = decoders.WordPiece(prefix="##")
    fast = tf.PreTrainedTokenizerFast(tokenizer_object=tok, bos_token="<s>", eos_token="</s>", pad_token="<pad>",
                                      unk_token="<unk>", extra_special_tokens={"image_token": "<image>"})
    fast.add_special_tokens({"additional_special_tokens": LOCS})
    return fast, vocab


def _florence(folder):
    fast, vocab = _tokenizer()
    vc = tf.Florence2VisionConfig(depths=[1, 1, 1, 1], embed_dim=[16] * 4, num_heads=[1] * 4, num_groups=[1] * 4,
                                  projection_dim=16, window_size=2, max_position_embeddings=50)
    tc = tf.BartConfig(vocab_size=len(vocab), d_model=16, encoder_layers=1, decoder_layers=1,
                       encoder_attention_heads=1, decoder_attention_heads=1, encoder_ffn_dim=32, decoder_ffn_dim=32,
                       max_position_embeddings=128, pad_token_id=0, bos_token_id=1, eos_token_id=2,
                       decoder_start_token_id=2, forced_eos_token_id=2)
    torch.manual_seed(0)
    model = tf.Florence2ForConditionalGeneration(tf.Florence2Config(vision_config=vc, text_config=tc,
                                                                     image_token_id=vocab["<image>"])).eval()
    ip = tf.CLIPImageProcessorPil(size={"height": 64, "width": 64}, crop_size={"height": 64, "width": 64},
                                  do_center_crop=False)
    ip.image_seq_length = 5  # 2x2 patches + 1 pooled token at 64 px
    post = {"description_with_bboxes_or_polygons": {}, "pure_text": {}}
    proc = tf.Florence2Processor(image_processor=ip, tokenizer=fast, post_processor_config=post)
    model.save_pretrained(folder)
    proc.save_pretrained(folder)
    return vocab


def _sam2(folder, S=128):
    bb = tf.Sam2HieraDetConfig(hidden_size=8, num_attention_heads=1, image_size=[S, S], blocks_per_stage=[1, 2, 1, 1],
                               embed_dim_per_stage=[8, 16, 32, 64], num_attention_heads_per_stage=[1] * 4,
                               window_size_per_stage=[4] * 4, global_attention_blocks=[2],
                               window_positional_embedding_background_size=[2, 2])
    vc = tf.Sam2VisionConfig(backbone_config=bb, backbone_channel_list=[64, 32, 16, 8],
                             backbone_feature_sizes=[[S // 4] * 2, [S // 8] * 2, [S // 16] * 2], fpn_hidden_size=32)
    pc = tf.Sam2PromptEncoderConfig(hidden_size=32, image_size=S, patch_size=16, mask_input_channels=4)
    mc = tf.Sam2MaskDecoderConfig(hidden_size=32, mlp_dim=64, num_attention_heads=2, iou_head_hidden_dim=32)
    torch.manual_seed(0)
    tf.Sam2Model(tf.Sam2Config(vision_config=vc, prompt_encoder_config=pc, mask_decoder_config=mc)).save_pretrained(folder)


@pytest.fixture(scope="session")
def weights(tmp_path_factory):
    d = tmp_path_factory.mktemp("vfm")
    vocab = _florence(d / "florence2")
    _sam2(d / "sam2")
    return d, vocab


def _force(model, token_ids):
    """Make the decoder emit ``token_ids`` (one per step) by overriding its logits."""
    step = {"i": 0}

    def hook(_module, _inp, out):
        forced = torch.full_like(out, -1e9)
        for t in range(out.shape[1]):
            tid = token_ids[min(step["i"], len(token_ids) - 1)]
            forced[:, t, tid] = 0.0
            step["i"] += 1
        return forced

    return model.lm_head.register_forward_hook(hook)


def test_weights_folder_is_required_and_checked(tmp_path):
    with pytest.raises(InputError, match="weights"):
        make_segmenter("florence2-sam2")
    with pytest.raises(InputError, match="florence2"):
        make_segmenter("florence2-sam2", weights=tmp_path)


def test_random_florence_runs_generation_and_parsing(render, weights):
    from PIL import Image

    seg = make_segmenter("florence2-sam2", weights=weights[0], max_new_tokens=12)
    cap = render(pouring())
    boxes = seg.detector.detect(Image.fromarray(cap.rgb), "bottle")
    assert isinstance(boxes, list)
    for b in boxes:
        assert b.shape == (4,) and 0 <= b[0] <= b[2] <= 960 and 0 <= b[1] <= b[3] <= 540
    # a generated answer is dequantised to pixels (1000 bins over the image size)
    parsed = seg.detector.parse("</s><s>bottle<loc_100><loc_200><loc_300><loc_400></s>", (960, 540))
    assert len(parsed) == 1 and np.allclose(parsed[0], [96.5, 108.3, 288.5, 216.3], atol=1.0)


def test_full_path_box_then_sam2_mask(render, weights):
    d, vocab = weights
    seg = make_segmenter("florence2-sam2", weights=d, max_new_tokens=12)
    cap = render(pouring())
    ys, xs = np.nonzero(cap.meta["gt"]["bottle"]["mask"])
    q = [int(round(1000 * v / n)) for v, n in ((xs.min(), 960), (ys.min(), 540), (xs.max(), 960), (ys.max(), 540))]
    answer = [vocab["<s>"], vocab["bottle"]] + [vocab[f"<loc_{k}>"] for k in q] + [vocab["</s>"]]
    handle = _force(seg.detector.model, answer)
    try:
        boxes = seg.detector.detect(__import__("PIL.Image").Image.fromarray(cap.rgb), "bottle")
    finally:
        handle.remove()
    assert len(boxes) == 1 and np.allclose(boxes[0], [xs.min(), ys.min(), xs.max(), ys.max()], atol=2.0)
    mask = seg.masker.mask(cap.rgb, boxes[0])
    assert mask.shape == (540, 960) and mask.dtype == bool
    assert np.array_equal(mask, seg.masker.mask(cap.rgb, boxes[0]))  # deterministic, embedding cached
    spec = ObjectSpec("bottle", "bottle", "bottle", arm="left", symmetry="axial")
    handle = _force(seg.detector.model, [vocab["</s>"]])  # no box at all
    try:
        with pytest.raises(InputError, match="'bottle'.*no box"):
            seg.segment(cap, [spec], scene_cloud(cap))
    finally:
        handle.remove()


def test_missing_transformers_names_the_extra(monkeypatch):
    import builtins

    from bidemosyn.errors import MissingExtraError
    from bidemosyn.perception.segment import florence_sam

    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "transformers":
            raise ImportError("no transformers", name="transformers")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(MissingExtraError, match=r"bidemosyn\[vfm\]"):
        florence_sam._import()


def _force_masks(model, targets: list[tuple[np.ndarray, np.ndarray]]):
    """Make SAM2 answer each box with the mask of the nearest target ``(box (4,) px, mask
    (H, W) bool)``: its logits at the decoder's resolution, the first of its masks scored best."""
    F = torch.nn.functional

    def hook(_module, _args, kwargs, out):
        box = kwargs["input_boxes"][0, 0].numpy() / model.config.prompt_encoder_config.image_size
        H, W = targets[0][1].shape
        box = box * np.array([W, H, W, H])
        _, mask = min(targets, key=lambda t: np.abs(t[0] - box).sum())
        h, w = out.pred_masks.shape[-2:]
        logits = F.interpolate(torch.from_numpy(mask.astype(np.float32))[None, None], size=(h, w), mode="area")[0, 0]
        out.pred_masks[...] = (logits * 20.0 - 10.0).to(out.pred_masks.dtype)
        out.iou_scores[...] = torch.tensor([1.0, 0.0, 0.0])[: out.iou_scores.shape[-1]]
        return out

    return model.register_forward_hook(hook, with_kwargs=True)


def test_its_masks_feed_the_same_pose_code_on_a_cluttered_twin_capture(weights, tmp_path):
    """A twin pouring capture with 3 distractors through the florence2-sam2 segmenter whose
    networks (tiny, random) are made to answer each prompt with the object's box and its
    box with the object's mask (here the classic segmenter's): its estimates are the classic
    path's and the distractors are its obstacles, through the same pose and obstacle code."""
    from bidemosyn.capture import load_capture
    from bidemosyn.perception.perceive import perceive_scene
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    d, vocab = weights
    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=6, distractors=3)[0]
    cap = load_capture(write_capture_dir(build_scene(task, spec.instances, spec.placement,
                                                     distractors=spec.distractors), tmp_path / "cap", {}))
    specs = [ObjectSpec(o.name, o.prompt, o.category, o.arm.value, o.symmetry, o.rests) for o in task.objects]
    classic = perceive_scene(cap, specs, "classic", workcell=wc)
    H, W = cap.rgb.shape[:2]
    targets, answer = [], []
    for s in specs:
        ys, xs = np.nonzero(classic.objects[s.name].mask)
        box = np.array([xs.min(), ys.min(), xs.max(), ys.max()], float)
        targets.append((box, classic.objects[s.name].mask))
        q = [int(round(1000 * v / n)) for v, n in zip(box, (W, H, W, H))]
        answer += [vocab["<s>"], vocab["bottle"]] + [vocab[f"<loc_{k}>"] for k in q] + [vocab["</s>"]]
    seg = make_segmenter("florence2-sam2", weights=d, max_new_tokens=12,
                         workspace_center_x=wc.workspace.center[0])
    handles = [_force(seg.detector.model, answer), _force_masks(seg.masker.model, targets)]
    try:
        vfm = perceive_scene(cap, specs, seg, workcell=wc)
    finally:
        for h in handles:
            h.remove()
    for s in specs:
        a, b = vfm.objects[s.name], classic.objects[s.name]
        assert np.linalg.norm(a.T_world_obj[:3, 3] - b.T_world_obj[:3, 3]) < 0.01, s.name
        # the tiny SAM2's masks are upsampled from its decoder's 32 x 32 grid: a mug's thin
        # handle comes out shorter than in the classic mask
        assert np.allclose(a.size, b.size, atol=0.015), s.name
    assert len(vfm.obstacles) == len(classic.obstacles) == 3
