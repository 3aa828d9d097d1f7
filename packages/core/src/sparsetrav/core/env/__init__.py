"""The env runtime: tasks on the batched backend as an ``rsl_rl.env.VecEnv``."""

from sparsetrav.core.env.balance_assist import BalanceAssistConfig
from sparsetrav.core.env.curriculum import CurriculumConfig, LevelCurriculum
from sparsetrav.core.env.randomization import DomainRandomizationConfig
from sparsetrav.core.env.reward_terms import RewardTermConfig
from sparsetrav.core.env.rewards import RewardManager, RewardTerm
from sparsetrav.core.env.task import Task, TaskConfig
from sparsetrav.core.env.terrain_pool import TerrainPool
from sparsetrav.core.env.vec_env import EnvConfig, SparsetravEnv

__all__ = ["BalanceAssistConfig", "CurriculumConfig", "DomainRandomizationConfig", "EnvConfig",
           "LevelCurriculum", "RewardManager", "RewardTerm", "RewardTermConfig", "SparsetravEnv",
           "Task", "TaskConfig", "TerrainPool"]
