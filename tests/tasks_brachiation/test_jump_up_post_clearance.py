"""Jump-up starts clear of the ladder's posts (the paper's ±0.5 m spread reaches them)."""

import mujoco
import pytest
import torch

from sparsetrav.tasks.brachiation import jump_up as jump_up_module
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
from sparsetrav.tasks.brachiation.start_clearance import clear_of_posts

H, M = 0.02, 0.05  # post half side, clearance
POSTS = torch.tensor([[[-0.3, 0.45], [-0.3, -0.45]]], dtype=torch.float64)
# One geom box around the base: x in [-0.2, 0.15], y in [-0.3, 0.3] (relative).
BOX = torch.tensor([[[-0.2, 0.15, -0.3, 0.3]]], dtype=torch.float64)


def _overlaps(xy, posts, boxes):
    """(n,) some box comes within M of a post (the posts' squares grown by H + M)."""
    x_lo, x_hi, y_lo, y_hi = boxes.unbind(-1)
    bx, by = xy[:, 0, None], xy[:, 1, None]
    hit = torch.zeros(len(xy), dtype=torch.bool)
    for p in range(posts.shape[1]):
        px, py = posts[:, p, 0, None], posts[:, p, 1, None]
        k = H + M - 1e-9
        hit |= ((bx + x_lo < px + k) & (bx + x_hi > px - k) &
                (by + y_lo < py + k) & (by + y_hi > py - k)).any(dim=1)
    return hit


def test_a_start_overlapping_a_post_moves_between_the_posts_and_others_stay():
    xy = torch.tensor([[-0.3, 0.3], [-0.3, -0.25], [-0.7, 0.45], [-0.3, 0.0], [-0.3, 0.9]],
                      dtype=torch.float64)
    n = len(xy)
    out = clear_of_posts(xy, POSTS.expand(n, -1, -1), H, BOX.expand(n, -1, -1), M)
    # Left post at 0.45: the box's side (0.3 from the base) stays H + M inside it.
    assert out[0].tolist() == pytest.approx([-0.3, 0.45 - 0.07 - 0.3])
    assert out[1].tolist() == pytest.approx([-0.3, -0.45 + 0.07 + 0.3])
    # Behind the posts; between them with room; wholly outside the ladder: unchanged.
    assert torch.equal(out[2:], xy[2:])
    assert _overlaps(xy, POSTS.expand(n, -1, -1), BOX.expand(n, -1, -1)).tolist() == \
        [True, True, False, False, False]
    assert not _overlaps(out, POSTS.expand(n, -1, -1), BOX.expand(n, -1, -1)).any()


def test_only_the_geoms_beside_a_post_count():
    # A wide geom far behind the base (x -0.6) does not push a base beside the posts.
    boxes = torch.tensor([[[-0.2, 0.15, -0.3, 0.3], [-0.7, -0.6, -0.5, 0.5]]],
                         dtype=torch.float64)
    xy = torch.tensor([[-0.3, 0.0]], dtype=torch.float64)
    assert torch.equal(clear_of_posts(xy, POSTS, H, boxes, M), xy)


def test_a_robot_wider_than_the_gap_moves_to_the_nearer_side_of_the_posts():
    posts = torch.tensor([[[-0.3, 0.36], [-0.3, -0.36]]], dtype=torch.float64).expand(2, -1, -1)
    boxes = torch.tensor([[[-0.2, 0.15, -0.34, 0.34]]], dtype=torch.float64).expand(2, -1, -1)
    xy = torch.tensor([[-0.25, 0.1], [-0.4, 0.0]], dtype=torch.float64)
    out = clear_of_posts(xy, posts, H, boxes, M)
    # 2 * (0.34 + 0.07) > 0.72: no y fits. Ahead: the box's back (0.2) H + M past the
    # post; behind: its front (0.15) H + M before it.
    assert out[0].tolist() == pytest.approx([-0.3 + 0.07 + 0.2, 0.1])
    assert out[1].tolist() == pytest.approx([-0.3 - 0.07 - 0.15, 0.0])
    assert not _overlaps(out, posts, boxes).any()


def _starts_touching_a_post(env) -> int:
    env.curriculum.levels[:] = 1.0
    env.task.reset(env, torch.arange(env.num_envs))
    touching = 0
    for i in range(env.num_envs):
        m = env.backend.model_of_env(i)
        d = mujoco.MjData(m)
        d.qpos[:] = env.backend.qpos[i].numpy()
        mujoco.mj_forward(m, d)
        names = [(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom1) or "") +
                 (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom2) or "")
                 for c in d.contact[:d.ncon]]
        touching += any("post" in n for n in names)
    return touching


def test_no_randomized_start_touches_a_post(make_env, monkeypatch):
    env = make_env(JumpUp, JumpUpConfig, num_envs=64, dr=True, terrain_variants=4)
    assert _starts_touching_a_post(env) == 0
    # The same draws without the clearance: 27 of 128 level-1 starts touched a post,
    # so 64 starts with none would be a 2e-7 chance (binomial, p = 0.2).
    monkeypatch.setattr(jump_up_module, "clear_of_posts", lambda xy, *a: xy)
    env = make_env(JumpUp, JumpUpConfig, num_envs=64, dr=True, terrain_variants=4)
    assert _starts_touching_a_post(env) >= 3


def test_negative_post_clearance_names_the_field():
    with pytest.raises(ValueError, match="post_clearance"):
        JumpUpConfig(post_clearance=-0.01)
