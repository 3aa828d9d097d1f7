"""The traverse pays each phase's terms as the standalone teacher does, failures included:
per-term rewards and the forfeit on failure match a teacher's RewardManager on the same
states."""

from __future__ import annotations

import torch

from sparsetrav.core.env.rewards import RewardManager
from sparsetrav.tasks.brachiation.traverse import BRACHIATE, JUMP_DOWN, Traverse, TraverseConfig


def test_traverse_terms_carry_every_field_of_the_teachers():
    task = Traverse(TraverseConfig(lidar=False))
    terms = {t.name: t for t in task.reward_terms()}
    for phase, block in task.blocks.items():
        for term in block.reward_terms():
            if term.name == "success":  # a traverse succeeds as a whole: its own term
                continue
            mine = terms[f"{phase}_{term.name}"]
            assert (mine.weight, mine.dt_scaled, mine.forfeit_on_failure) == (
                term.weight, term.dt_scaled, term.forfeit_on_failure), mine.name
    assert "success" in terms and not any(n.endswith("_success") for n in terms)


def test_each_phase_pays_what_its_teacher_pays_on_the_same_states(make_env):
    n = 6
    env = make_env(Traverse, TraverseConfig, num_envs=n)
    task, manager = env.task, env.rewards
    assert "forfeit" in manager.names, "the traverse must forfeit progress on failure"
    # One ladder, goal and contact state: the blocks read the traverse's.
    assert all(block.shared is task.shared for block in task.blocks.values())
    assert task.blocks["jump_down"].contacts is task.contacts
    # Envs 2-3 begin in brachiate and 4-5 in jump-down, as the phase detector would
    # start them, so every block is paid within a few steps.
    for phase, name, ids in ((BRACHIATE, "brachiate", [2, 3]), (JUMP_DOWN, "jump_down", [4, 5])):
        ids = torch.tensor(ids)
        task.current[ids] = phase
        task.blocks[name].begin(env, ids)
    teachers = {name: RewardManager(block.reward_terms(), n, env.dt)
                for name, block in task.blocks.items()}
    mixed = torch.zeros(n, dtype=torch.bool)  # the episode has been in more than one phase
    first = task.current.clone()
    seen = {"steps": {name: 0 for name in teachers}, "forfeits": 0}
    compute = manager.compute

    def compared(e, failed=None, void=None):
        out = compute(e, failed, void)
        nonlocal mixed
        mixed |= task.current != first
        for index, (name, teacher) in enumerate(teachers.items()):
            rows = task.current == index
            # A teacher's episode starts when its phase does: out of phase, nothing accrues.
            teacher.episode_sums[~rows] = 0.0
            # The teacher's terms read its own block's state (env.task = the block).
            teacher.compute(e.term_env(task.blocks[name]), failed, void)
            if not rows.any():
                continue
            for j, term in enumerate(teacher.names):
                if term == "forfeit":
                    continue
                k = manager.names.index(f"{name}_{term}")
                torch.testing.assert_close(manager.step_terms[rows, k],
                                           teacher.step_terms[rows, j], msg=f"{name}_{term}")
            single = rows & ~mixed
            mine = manager.step_terms[single, manager.names.index("forfeit")]
            theirs = (teacher.step_terms[single, teacher.names.index("forfeit")]
                      if "forfeit" in teacher.names else torch.zeros_like(mine))
            torch.testing.assert_close(mine, theirs, msg=f"{name} forfeit")
            seen["steps"][name] += 1
            seen["forfeits"] += int((mine < 0).sum())
        return out

    manager.compute = compared
    gen = torch.Generator().manual_seed(0)
    for _ in range(150):
        actions = 2 * torch.rand(n, env.num_actions, generator=gen) - 1
        _, _, done, _ = env.step(actions)
        for teacher in teachers.values():
            teacher.episode_sums[done] = 0.0
        mixed[done] = False
        first[done] = task.current[done]
        if seen["forfeits"] and all(seen["steps"].values()):
            break
    assert all(seen["steps"].values()), seen
    # Some episode earned progress and then failed: the forfeit was paid and matched.
    assert seen["forfeits"] > 0, seen
