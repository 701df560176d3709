"""Throughput of the gymnasium envs, in env-steps per second, on one core.

1. Every registered id on the PyBullet backend (100 Hz control, 1 kHz physics: 10 substeps per
   env step): ``env.unwrapped.step(zero action)`` after ``reset(seed=0)``, in env-steps/s and as
   a real-time factor (simulated s per wall s). Timed in the same run on a ``PybulletWorld`` of
   the same robot, payload, floor and pose:

   - ``bare``: the wheel torques set once (``setJointMotorControlArray`` in ``TORQUE_CONTROL`` on
     the drive joints), then only ``stepSimulation()`` x substeps per env step. PyBullet clears
     joint torques after each step, so only the first substep feels them: a cost reference, not
     the same motion (the cost does not depend on the torque).
   - ``bare+torque``: the same with the torques re-applied before every ``stepSimulation()``,
     the least a torque-driven loop must do.
   - ``world``: ``PybulletWorld.step()`` x substeps + one ``state()``: the physics with rolling
     resistance and the state readout, without the env's controllers and observation.
   - ``backend``: ``PybulletBackend.step`` + ``measure`` of the env's own backend: the above plus
     the backend's per-substep ``apply_wheel_torques`` and the ``PlantState``.

   The project's aim: env time / bare time at most 1.25.
2. The same ids on the analytic backend (single env, default 10 RK4 substeps).
3. The analytic vector env ``gym.make_vec(id, num_envs=N, vectorization_mode=
   "vector_entry_point")`` of ``wheelchair_gym/WheelchairTrack-v0`` for N = 1024 and 4096, with
   the default physics_rate (10 RK4 substeps) and with ``physics_rate=100`` (1 substep), in
   env-steps/s (N x vector steps/s); beside it the backend's ``step`` + ``measure``. The
   project's aim: above 1 million env-steps/s at N = 4096 on one core.

Every env is made with ``episode_length=60`` and ``max_tracking_error=100``: a zero torque
action leaves the robot standing while the reference runs off, which would end the episode after
2-4 s (lab DDMR: step 353, wheelchair: step 229) and put resets into the timed loop. A step that
ends an episode resets the env; the count of such resets is stored (0 in every run so far).

Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_envs.py``). Writes
``benchmarks/results/bench_envs.json``.
"""

from _common import environment, limit_threads, pin_to_one_core, time_per_call, write_results

limit_threads()  # OMP_NUM_THREADS=1 etc.: must run before numpy is imported
CPUS = pin_to_one_core()

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pybullet as p  # noqa: E402

import wheelchair_gym  # noqa: E402, F401  (registers the ids)
from wheelchair_gym.envs import ENV_IDS  # noqa: E402
from wheelchair_gym.pybullet_sim.world import PybulletWorld  # noqa: E402

ENV_KWARGS = {"episode_length": 60.0, "max_tracking_error": 100.0}
DRIVE_JOINTS = (
    "wheel_right_joint",
    "wheel_left_joint",
)  # as in wheelchair_gym/pybullet_sim/world.py
VECTOR_ID = "wheelchair_gym/WheelchairTrack-v0"
VECTOR_SIZES = (1024, 4096)
PHYSICS_RATES = (1000.0, 100.0)  # 10 RK4 substeps per control step (default), and 1
AIM_RATIO = 1.25
AIM_N, AIM_STEPS_PER_S = 4096, 1e6


def drive_joints(world: PybulletWorld) -> list[int]:
    """Indices of the drive joints of the loaded robot, by name."""
    c, rid = world.client, world.robot_id
    by_name = {c.getJointInfo(rid, j)[1].decode(): j for j in range(c.getNumJoints(rid))}
    return [by_name[name] for name in DRIVE_JOINTS]


def timed_env(env) -> tuple[dict[str, float], int]:
    """Seconds per ``env.unwrapped.step(0)`` after ``reset(seed=0)``, and the resets needed."""
    env.reset(seed=0)
    u = env.unwrapped
    action = np.zeros(u.action_space.shape, dtype=np.float32)
    ends = [0]

    def step() -> None:
        _, _, terminated, truncated, _ = u.step(action)
        if terminated or truncated:
            ends[0] += 1
            u.reset()

    return time_per_call(step), ends[0]


def row_times(prefix: str, t: dict[str, float]) -> dict[str, float]:
    return {f"{prefix}_us_min": t["min"] * 1e6, f"{prefix}_us_median": t["median"] * 1e6}


def bench_pybullet(env_id: str) -> dict:
    env = gym.make(env_id, backend="pybullet", **ENV_KWARGS)
    t_env, ends = timed_env(env)
    u = env.unwrapped
    cfg, core, k = u.config, u.core, u.config.substeps

    # A world of the same robot, payload (the env's draw), floor, rolling resistance and pose.
    world = PybulletWorld(cfg.robot_params, physics_dt=1.0 / cfg.physics_rate)

    def reset_world() -> None:
        world.reset(
            core.payload_range.payload(*core.payload[0]),
            floor_friction=cfg.floor_friction[0],
            slope=cfg.slope,
            cross_slope=cfg.cross_slope,
            pose=core.reference.trajectory.initial_pose(),
            rolling_resistance=cfg.rolling_resistance,
        )

    reset_world()
    c, rid, drive = world.client, world.robot_id, drive_joints(world)
    step_sim, set_motors = c.stepSimulation, c.setJointMotorControlArray  # bound once
    zero = [0.0, 0.0]
    set_motors(rid, drive, p.TORQUE_CONTROL, forces=zero)

    def bare() -> None:
        for _ in range(k):
            step_sim()

    def bare_torque() -> None:
        for _ in range(k):
            set_motors(rid, drive, p.TORQUE_CONTROL, forces=zero)
            step_sim()

    t_bare = time_per_call(bare)
    t_bare_torque = time_per_call(bare_torque)

    reset_world()
    world.apply_wheel_torques(np.zeros(2))

    def world_step() -> None:
        for _ in range(k):
            world.step()
        world.state()

    t_world = time_per_call(world_step)
    world.close()

    backend, torque, push = u.backend, np.zeros((1, 2)), np.zeros((1, 2))

    t0 = np.zeros(1)

    def backend_step() -> None:
        backend.step(torque, push, t0)
        backend.true_state()

    t_backend = time_per_call(backend_step)  # after the env's timing: it moves the env's robot
    env.close()

    dt = cfg.control_dt
    return {
        "env_id": env_id,
        "robot": cfg.robot,
        "action_mode": cfg.action_mode,
        "substeps": k,
        "control_dt": dt,
        **row_times("env", t_env),
        "env_steps_per_s": 1.0 / t_env["min"],
        "env_steps_per_s_median": 1.0 / t_env["median"],
        "real_time_factor": dt / t_env["min"],
        "real_time_factor_median": dt / t_env["median"],
        **row_times("bare", t_bare),
        "bare_real_time_factor": dt / t_bare["min"],
        **row_times("bare_torque", t_bare_torque),
        **row_times("world", t_world),
        **row_times("backend", t_backend),
        "ratio_env_to_bare": t_env["min"] / t_bare["min"],
        "ratio_env_to_bare_median": t_env["median"] / t_bare["median"],
        "ratio_bare_torque_to_bare": t_bare_torque["min"] / t_bare["min"],
        "ratio_world_to_bare": t_world["min"] / t_bare["min"],
        "ratio_backend_to_bare": t_backend["min"] / t_bare["min"],
        "aim_met": t_env["min"] / t_bare["min"] <= AIM_RATIO,
        "episode_resets_in_timing": ends,
        "loops": t_env["number"],
        "repeats": t_env["repeat"],
    }


def bench_analytic(env_id: str) -> dict:
    env = gym.make(env_id, backend="analytic", **ENV_KWARGS)
    t, ends = timed_env(env)
    cfg = env.unwrapped.config
    env.close()
    return {
        "env_id": env_id,
        "substeps": cfg.substeps,
        **row_times("env", t),
        "env_steps_per_s": 1.0 / t["min"],
        "env_steps_per_s_median": 1.0 / t["median"],
        "real_time_factor": cfg.control_dt / t["min"],
        "episode_resets_in_timing": ends,
        "loops": t["number"],
        "repeats": t["repeat"],
    }


def bench_vector(n: int, physics_rate: float) -> dict:
    venv = gym.make_vec(
        VECTOR_ID,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        backend="analytic",
        physics_rate=physics_rate,
        **ENV_KWARGS,
    )
    venv.reset(seed=0)
    actions = np.zeros((n, 2), dtype=np.float32)
    ends = [0]

    def step() -> None:  # autoreset is next-step: the env resets finished robots itself
        _, _, terminated, truncated, _ = venv.step(actions)
        ends[0] += int(np.count_nonzero(terminated | truncated))

    t = time_per_call(step)
    core = venv.unwrapped.core
    backend, zero = core.backend, np.zeros((n, 2))

    t0 = np.zeros(n)

    def backend_step() -> None:
        backend.step(zero, zero, t0)
        backend.true_state()

    t_backend = time_per_call(backend_step)
    venv.close()
    return {
        "env_id": VECTOR_ID,
        "n": n,
        "physics_rate": physics_rate,
        "substeps": core.cfg.substeps,
        **row_times("vector_step", t),
        "env_steps_per_s": n / t["min"],
        "env_steps_per_s_median": n / t["median"],
        "ns_per_env_step": t["min"] / n * 1e9,
        **row_times("backend", t_backend),
        "backend_share": t_backend["min"] / t["min"],
        "episode_ends_in_timing": ends[0],
        "loops": t["number"],
        "repeats": t["repeat"],
    }


def main() -> None:
    pybullet_rows = [bench_pybullet(env_id) for env_id in ENV_IDS]
    analytic_rows = [bench_analytic(env_id) for env_id in ENV_IDS]
    vector_rows = [bench_vector(n, rate) for n in VECTOR_SIZES for rate in PHYSICS_RATES]

    aim_vector = {
        "n": AIM_N,
        "env_steps_per_s": AIM_STEPS_PER_S,
        "met_by": {
            f"physics_rate={r['physics_rate']:g} ({r['substeps']} RK4 substep"
            f"{'s' if r['substeps'] > 1 else ''})": r["env_steps_per_s"] >= AIM_STEPS_PER_S
            for r in vector_rows
            if r["n"] == AIM_N
        },
    }
    aim_pybullet = {
        "ratio_env_to_bare": AIM_RATIO,
        "met_by": {r["env_id"]: r["aim_met"] for r in pybullet_rows},
    }
    results = {
        "benchmark": "bench_envs",
        "description": "gymnasium env steps per second (zero action), PyBullet and analytic "
        "backends, analytic vector env; one core",
        "env_kwargs": ENV_KWARGS,
        "timing": "perf_counter loops after warm-up; min and median over repeats",
        "reference": "bare PyBullet stepSimulation x substeps of the same URDF, timed in the "
        "same run (torques set once); also with the torques re-applied per substep, and "
        "PybulletWorld.step x substeps + state()",
        "aim": {"pybullet": aim_pybullet, "vector": aim_vector},
        "environment": environment(CPUS),
        "pybullet": pybullet_rows,
        "analytic": analytic_rows,
        "vector": vector_rows,
    }
    path = write_results("bench_envs", results)

    env_info = results["environment"]
    single = "one core" if env_info["single_core"] else "NOT pinned to one core"
    print(f"gymnasium envs, zero action, {single} ({env_info['cpu_model']})")
    print(
        f"PyBullet backend, {pybullet_rows[0]['substeps']} physics substeps per env step "
        "(us per env step, min)"
    )
    print(
        f"{'id':<44} {'env':>7} {'steps/s':>8} {'RTF':>6} {'bare':>7} {'+torque':>8} "
        f"{'world':>7} {'backend':>8} {'env/bare':>9}"
    )
    for r in pybullet_rows:
        print(
            f"{r['env_id']:<44} {r['env_us_min']:>7.1f} {r['env_steps_per_s']:>8,.0f} "
            f"{r['real_time_factor']:>6.1f} {r['bare_us_min']:>7.1f} "
            f"{r['bare_torque_us_min']:>8.1f} {r['world_us_min']:>7.1f} "
            f"{r['backend_us_min']:>8.1f} {r['ratio_env_to_bare']:>9.2f}"
        )
    verdict = ", ".join(f"{k}: {'yes' if v else 'NO'}" for k, v in aim_pybullet["met_by"].items())
    print(f"aim env/bare <= {AIM_RATIO}: {verdict}")
    print("analytic backend, single env")
    print(f"{'id':<44} {'substeps':>8} {'us/step':>8} {'median':>8} {'steps/s':>8} {'RTF':>6}")
    for r in analytic_rows:
        print(
            f"{r['env_id']:<44} {r['substeps']:>8} {r['env_us_min']:>8.1f} "
            f"{r['env_us_median']:>8.1f} {r['env_steps_per_s']:>8,.0f} "
            f"{r['real_time_factor']:>6.1f}"
        )
    print(f"analytic vector env {VECTOR_ID}")
    print(
        f"{'N':>5} {'substeps':>8} {'us/step':>9} {'median':>9} {'env-steps/s':>12} "
        f"{'ns/env-step':>11} {'backend us':>10} {'share':>6}"
    )
    for r in vector_rows:
        print(
            f"{r['n']:>5} {r['substeps']:>8} {r['vector_step_us_min']:>9.1f} "
            f"{r['vector_step_us_median']:>9.1f} {r['env_steps_per_s']:>12,.0f} "
            f"{r['ns_per_env_step']:>11.1f} {r['backend_us_min']:>10.1f} "
            f"{r['backend_share']:>6.0%}"
        )
    verdict = ", ".join(f"{k}: {'yes' if v else 'NO'}" for k, v in aim_vector["met_by"].items())
    print(f"aim > {AIM_STEPS_PER_S:,.0f} env-steps/s at N = {AIM_N}: {verdict}")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
