"""A slimmed checkpoint keeps the policy bit-exact and resumes into a float32 optimizer."""

import pytest
import torch

from sparsetrav.core.learn.slim import slim_checkpoint


def test_slim_halves_the_moments_and_keeps_weights(tmp_path):
    net = torch.nn.Linear(64, 64)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    net(torch.randn(8, 64)).square().sum().backward()
    opt.step()
    src = tmp_path / "model_1.pt"
    torch.save({"actor_state_dict": net.state_dict(), "optimizer_state_dict": opt.state_dict(),
                "iter": 1}, src)
    before, after = slim_checkpoint(src, tmp_path / "slim" / "model_1.pt")
    assert after < 0.8 * before
    slim = torch.load(tmp_path / "slim" / "model_1.pt", weights_only=False)
    for k, v in net.state_dict().items():
        assert torch.equal(slim["actor_state_dict"][k], v)
    fresh = torch.optim.Adam(net.parameters(), lr=1e-3)
    fresh.load_state_dict(slim["optimizer_state_dict"])
    for p in net.parameters():
        exp_avg = fresh.state[p]["exp_avg"]
        assert exp_avg.dtype == torch.float32  # cast back on load
        torch.testing.assert_close(exp_avg, opt.state[p]["exp_avg"], rtol=1e-2, atol=1e-6)


def test_slim_refuses_a_file_without_optimizer(tmp_path):
    torch.save({"weights": torch.zeros(2)}, tmp_path / "x.pt")
    with pytest.raises(ValueError, match="optimizer_state_dict"):
        slim_checkpoint(tmp_path / "x.pt", tmp_path / "y.pt")


def test_the_resume_state_travels_compressed_and_a_bad_one_is_named(tmp_path):
    from sparsetrav.core.checkpoints import CheckpointError, load_checkpoint
    from sparsetrav.core.learn.slim import compress_state

    state = {"env": {"qpos": torch.zeros(256, 31, dtype=torch.float64)}, "rng": {},
             "episodes": {}}
    torch.save({"iter": 4}, tmp_path / "model_4.pt")
    assert compress_state(tmp_path / "model_4.pt", tmp_path / "out" / "model_4.pt") is None
    torch.save(state, tmp_path / "state_4.pt")
    written = compress_state(tmp_path / "model_4.pt", tmp_path / "out" / "model_4.pt")
    assert written == tmp_path / "out" / "state_4.pt.xz"
    assert written.stat().st_size < 0.2 * (tmp_path / "state_4.pt").stat().st_size  # zeros
    back = load_checkpoint(written, keys=("env", "rng", "episodes"))
    assert torch.equal(back["env"]["qpos"], state["env"]["qpos"])
    written.write_bytes(b"not xz at all")
    with pytest.raises(CheckpointError, match=r"state_4\.pt\.xz: cannot be read as an "
                                              r"xz-compressed PyTorch file"):
        load_checkpoint(written)
