from pathlib import Path

import pytest
import torch

from spt.errors import SPTError
from spt.models.inference import load_repro_checkpoint
from spt.models import ReproSPT, build_model
from spt.models.spt import SPT

PEER = Path(__file__).resolve().parents[2] / "shared" / "peer"


def test_spt_shapes_and_registry():
    for pe in ("repro_1d", "sincos_2d", "learned", "none"):
        m = build_model("spt", 7, d_model=16, heads=4, layers=1, ff=32, pos_encoding=pe)
        assert m(torch.zeros(3, 2, 7, 7)).shape == (3, 7, 7)
    with pytest.raises(SPTError, match="unknown model"):
        build_model("nope", 7)


def lightning_state(ref: ReproSPT) -> dict:
    """Our stock-layer mirror's weights under the reproduction's checkpoint keys."""
    s = ref.state_dict()
    out = {"model.pos_encoder.pe": s["pe"]}
    for k, v in s.items():
        if k.startswith("conv"):
            out["model.conv_encoder." + k] = v
        elif k.startswith("transformer_encoder") or k.startswith("decoder"):
            out["model." + k] = v
    return out


def test_repro_checkpoint_loads_exactly(tmp_path):
    torch.manual_seed(0)
    ref = ReproSPT(9).eval()
    torch.save({"state_dict": lightning_state(ref), "epoch": 3}, tmp_path / "fake.ckpt")
    ours = load_repro_checkpoint(tmp_path / "fake.ckpt")
    x = (torch.rand(4, 2, 9, 9) > 0.7).float()
    with torch.no_grad():
        torch.testing.assert_close(ours(x), ref(x), rtol=1e-5, atol=1e-5)


def test_fused_layer_matches_stock_layer_in_training_maths():
    torch.manual_seed(0)
    ref = ReproSPT(7, dropout=0.0)
    ours = SPT(7, dropout=0.0)
    sd = ours.state_dict()
    for k, v in lightning_state(ref).items():
        k = k[len("model."):]
        if k.startswith("conv_encoder.conv"):
            k, v = f"encoder.{2 * (int(k[17]) - 1)}.{k.rsplit('.', 1)[1]}", (v.flatten(1) if v.dim() > 1 else v)
        k = k.replace("transformer_encoder.", "")
        sd[k] = v
    ours.load_state_dict(sd)
    x = torch.rand(2, 2, 7, 7)
    torch.testing.assert_close(ours.train()(x), ref.train()(x), rtol=1e-5, atol=1e-5)


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(SPTError, match="not found"):
        load_repro_checkpoint(tmp_path / "absent.ckpt")
    (tmp_path / "junk.ckpt").write_bytes(b"junk")
    with pytest.raises(SPTError, match="damaged checkpoint"):
        load_repro_checkpoint(tmp_path / "junk.ckpt")


@pytest.mark.skipif(not (PEER / "dspt15.ckpt").is_file(), reason="reproduction checkpoints not present")
@pytest.mark.parametrize("name,M", [("dspt15.ckpt", 15), ("dspt30.ckpt", 30), ("dspt18.ckpt", 18)])
def test_released_checkpoints_load(name, M):
    m = load_repro_checkpoint(PEER / name)
    assert m.map_size == M
    with torch.no_grad():
        assert m(torch.zeros(1, 2, M, M)).shape == (1, M, M)
