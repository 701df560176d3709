"""The installed package works outside the checkout: the wheel carries the shipped training
configs, agents and rl-baselines3-zoo hyperparameters, ``train --config NAME`` finds a config by
name, ``compare`` finds the agents (and says so when a folder has none), and a shipped agent loads
with plain stable-baselines3 as the README shows."""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import stable_baselines3 as sb3
import torch
import yaml

from wheelchair_gym.cli import main
from wheelchair_gym.envs import ENV_IDS
from wheelchair_gym.evaluation.policies import make_actor, resolve_policy
from wheelchair_gym.training import load_config
from wheelchair_gym.training.config import config_names
from wheelchair_gym.training.trainer import _policy_kwargs

REPO = Path(__file__).resolve().parents[1]
AGENTS = ("ppo_real", "residual_ppo_real", "residual_ppo_stack_real", "residual_sac_real")
IDEAL_CONFIGS = ("ppo", "residual_ppo", "residual_ppo_velocity", "sac")
UNPUBLISHED_CONFIGS = ("residual_recurrent_ppo_real",)
CONFIGS = (*AGENTS, *IDEAL_CONFIGS, *UNPUBLISHED_CONFIGS)
"""The shipped configs: one per shipped (real-plant) agent, the ideal-plant ones of the first
release's agents (kept in training/agents_ideal, not in the package), and recipes with no
published agent yet."""


@pytest.fixture(scope="module")
def unpacked_wheel(tmp_path_factory) -> Path:
    """The wheel built from this checkout, unpacked as pip would install it."""
    tmp = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "hatchling", "build", "-t", "wheel", "-d", str(tmp / "dist")],
        cwd=REPO,
        check=True,
        capture_output=True,
    )
    (wheel,) = (tmp / "dist").glob("*.whl")
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(tmp / "site")
    return tmp / "site"


def test_wheel_ships_configs_and_agents(unpacked_wheel):
    pkg = unpacked_wheel / "wheelchair_gym"
    assert sorted(p.stem for p in (pkg / "configs").glob("*.yaml")) == sorted(CONFIGS)
    assert sorted(p.name for p in (pkg / "hyperparams").glob("*.yml")) == ["ppo.yml", "sac.yml"]
    for name in AGENTS:
        for suffix in (".zip", "_vecnormalize.pkl", ".json"):
            assert (pkg / "agents" / f"{name}{suffix}").is_file()


def test_wheel_carries_the_license_it_declares(unpacked_wheel):
    (licence,) = unpacked_wheel.glob("*.dist-info/licenses/LICENSE")
    assert licence.read_text().startswith("MIT License")


def test_installed_package_finds_configs_and_agents_outside_the_checkout(unpacked_wheel, tmp_path):
    probe = (
        "import json, wheelchair_gym, wheelchair_gym.cli.evaluation as cli\n"
        "from wheelchair_gym.training import load_config\n"
        "cfg = load_config('residual_ppo')\n"
        "print(json.dumps({'module': wheelchair_gym.__file__, 'source': cfg.source,\n"
        "    'agents': sorted(p.name for p in cli._agents_dir().glob('*.zip'))}))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe],
        cwd=tmp_path,
        env={"PYTHONPATH": str(unpacked_wheel), "PATH": "/usr/bin:/bin"},
        check=True,
        capture_output=True,
        text=True,
    )
    found = json.loads(out.stdout.strip().splitlines()[-1])
    assert Path(found["module"]).is_relative_to(unpacked_wheel)  # not this checkout
    assert found["source"] == "residual_ppo"
    assert found["agents"] == [f"{name}.zip" for name in AGENTS]


ZOO = {  # (zoo hyperparameter file, env id) -> the shipped config it restates
    ("ppo", "wheelchair_gym/WheelchairTrack-v0"): "ppo",
    ("ppo", "wheelchair_gym/WheelchairTrackResidual-v0"): "residual_ppo",
    ("sac", "wheelchair_gym/WheelchairTrackResidual-v0"): "sac",
}
ZOO_KEYS = {"n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "policy_kwargs"}
"""Keys rl-baselines3-zoo reads itself; every other key is passed to the algorithm."""


@pytest.mark.parametrize(("algo", "env_id"), list(ZOO))
def test_zoo_hyperparameters_restate_the_shipped_configs(algo, env_id):
    path = REPO / "wheelchair_gym" / "hyperparams" / f"{algo}.yml"
    entries = yaml.safe_load(path.read_text())
    assert set(entries) <= set(ENV_IDS) and {k[1] for k in ZOO if k[0] == algo} == set(entries)
    zoo = dict(entries[env_id])
    cfg = load_config(ZOO[(algo, env_id)])
    accepted = set(inspect.signature(getattr(sb3, cfg.algorithm).__init__).parameters)
    hyper = {k: v for k, v in zoo.items() if k not in ZOO_KEYS}
    assert set(hyper) <= accepted and hyper == cfg.hyperparameters
    assert (zoo["n_envs"], zoo["n_timesteps"]) == (cfg.n_envs, cfg.total_timesteps)
    assert (zoo["policy"], zoo["env_kwargs"]) == (cfg.policy, cfg.env_kwargs)
    names = {"dict": dict, "nn": torch.nn}
    assert eval(zoo["policy_kwargs"], names) == _policy_kwargs(cfg)  # the zoo evals it too
    normalize = eval(zoo["normalize"], names)
    assert {**normalize, "gamma": hyper["gamma"]} == cfg.normalize  # the zoo adds gamma


def test_config_by_name_or_path():
    assert config_names() == sorted(CONFIGS)
    by_name = load_config("residual_ppo")
    by_path = load_config(REPO / "wheelchair_gym" / "configs" / "residual_ppo.yaml")
    assert by_name.to_dict() == by_path.to_dict() and by_name.source == "residual_ppo"
    with pytest.raises(ValueError, match=r"does not exist.*shipped config name \['ppo'"):
        load_config("residual_ppo_typo")


def test_train_help_names_every_shipped_config(capsys):
    with pytest.raises(SystemExit):
        main(["train", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert all(name in help_text for name in config_names())


def test_compare_warns_when_it_finds_no_agents(tmp_path, capsys, monkeypatch):
    import wheelchair_gym.cli.evaluation as cli

    seen = {}

    def run_evaluation(args, console, policies) -> int:
        seen["p"] = policies
        return 0

    monkeypatch.setattr(cli, "_run_evaluation", run_evaluation)
    assert main(["compare", "--agents", str(tmp_path), "--out", str(tmp_path / "out")]) == 0
    assert "warning: no agents (*.zip) in" in capsys.readouterr().out
    assert all(p.kind == "controller" for p in seen["p"])
    main(["compare", "--out", str(tmp_path / "out")])
    assert sorted(p.label for p in seen["p"] if p.kind == "sb3") == sorted(AGENTS)


def test_readme_loads_a_shipped_agent_as_the_evaluator_does():
    text = (REPO / "README.md").read_text()
    block = text[text.index("**Loading a shipped agent**") :].split("```python\n")[1]
    snippet = block.split("```")[0].replace("range(2000)", "range(50)")
    names: dict = {}
    exec(snippet, names)
    env = names["env"]
    assert names["done"].shape == (1,) and not env.training
    raw = env.get_original_obs()[0]
    single = gym.make(names["meta"]["env_id"], **names["meta"]["env_kwargs"])
    agent = REPO / "wheelchair_gym" / "agents" / "residual_ppo_stack_real.zip"
    act = make_actor(resolve_policy(str(agent)), single)
    readme_action, _ = names["model"].predict(env.normalize_obs(raw), deterministic=True)
    np.testing.assert_array_equal(readme_action, act(raw))
    single.close()
    env.close()
