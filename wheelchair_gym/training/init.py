"""Near-zero initial policies: at step 0 a residual agent *is* its base controller (2TSM).

:func:`zero_init_action` zeroes the weights and bias of the layer that outputs the mean action,
so the deterministic action is exactly 0 for every observation; exploration starts at the
policy's ``log_std_init`` (PPO and RecurrentPPO: the state-independent log-std parameter; SAC:
the bias of its state-dependent log-std layer, whose weights are zeroed too).
"""

from __future__ import annotations

import torch
from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm


def zero_init_action(model: BaseAlgorithm) -> None:
    """Make ``model``'s mean action 0 everywhere (PPO, RecurrentPPO, or SAC without gSDE)."""
    with torch.no_grad():
        if isinstance(model, OnPolicyAlgorithm):
            layer = model.policy.action_net
        elif isinstance(model, SAC) and not model.policy.actor.use_sde:
            actor = model.policy.actor
            layer = actor.mu
            actor.log_std.weight.zero_()
            actor.log_std.bias.fill_(actor.log_std_init)
        else:
            raise ValueError(
                "zero_init_action supports the on-policy algorithms and SAC without gSDE, not "
                f"{type(model).__name__}"
            )
        layer.weight.zero_()
        layer.bias.zero_()
