"""Cost per call of the controllers, for one robot and for a batch of 1024, on one core.

Dynamic controllers: every name in ``CONTROLLER_NAMES``, built with
``make_controller(name, LAB_DDMR, 1e-3)``, called as ``ctrl(qd, qd_ref, qdd_ref)`` with (n, 2)
arrays after ``ctrl.reset(n)``. Kinematic controllers: ``KanayamaLaw`` and ``ThesisPLaw`` with
pose (n, 3), qd (n, 2) and the circle reference sampled at t = 1 s. Inputs are fixed random
values near the reference; the controllers' memory (error integral, previous error) evolves
across calls as in a closed loop. A bare ``np.clip`` of an (n, 2) array to the torque limit is
timed in the same run as a reference.

Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_control.py``). Writes
``benchmarks/results/bench_control.json``.
"""

from _common import environment, limit_threads, pin_to_one_core, time_per_call, write_results

limit_threads()  # OMP_NUM_THREADS=1 etc.: must run before numpy is imported
CPUS = pin_to_one_core()

import numpy as np  # noqa: E402

from wheelchair_gym.control.factory import CONTROLLER_NAMES, make_controller  # noqa: E402
from wheelchair_gym.control.kinematic import KanayamaLaw, ThesisPLaw  # noqa: E402
from wheelchair_gym.robots import LAB_DDMR  # noqa: E402
from wheelchair_gym.trajectories import make_trajectory  # noqa: E402

SIZES = (1, 1024)
DT = 1e-3


def inputs(n: int, rng: np.random.Generator, ref) -> dict[str, np.ndarray]:
    """Measured and reference signals near the circle reference ``ref``."""
    qd_ref = np.array([0.3, 0.5]) + rng.normal(0.0, 0.05, (n, 2))
    pose = np.stack([ref.x, ref.y, ref.theta]) + rng.normal(0.0, 0.02, (n, 3))
    return {
        "pose": pose,
        "qd": qd_ref + rng.normal(0.0, 0.05, (n, 2)),
        "qd_ref": qd_ref,
        "qdd_ref": rng.normal(0.0, 0.5, (n, 2)),
    }


def main() -> None:
    rng = np.random.default_rng(0)
    ref = make_trajectory("circle").sample(1.0)
    lim = LAB_DDMR.params.torque_limit
    rows = []
    for n in SIZES:
        x = inputs(n, rng, ref)
        clip = time_per_call(lambda a=x["qd"]: np.clip(a, -lim, lim))
        pose, qd, qd_ref, qdd_ref = x["pose"], x["qd"], x["qd_ref"], x["qdd_ref"]
        cases = {}
        for name in CONTROLLER_NAMES:
            ctrl = make_controller(name, LAB_DDMR, DT)
            ctrl.reset(n)
            cases[("dynamic", name)] = lambda c=ctrl, a=qd, b=qd_ref, d=qdd_ref: c(a, b, d)
        for law in (KanayamaLaw(), ThesisPLaw()):
            cases[("kinematic", law.name)] = lambda k=law, p=pose, a=qd: k(p, a, ref)
        for (kind, name), fn in cases.items():
            t = time_per_call(fn)
            rows.append(
                {
                    "kind": kind,
                    "controller": name,
                    "n": n,
                    "us_per_call_min": t["min"] * 1e6,
                    "us_per_call_median": t["median"] * 1e6,
                    "ns_per_robot": t["min"] / n * 1e9,
                    "ref_clip_us": clip["min"] * 1e6,
                    "ratio_to_clip": t["min"] / clip["min"],
                    "loops": t["number"],
                    "repeats": t["repeat"],
                }
            )

    results = {
        "benchmark": "bench_control",
        "description": "controller cost per call (lab DDMR, dt = 1 ms), one core",
        "dt": DT,
        "timing": "perf_counter loops after warm-up; min and median over repeats",
        "reference": "np.clip of the (n, 2) qd array to +-torque_limit, timed in the same run",
        "environment": environment(CPUS),
        "results": rows,
    }
    path = write_results("bench_control", results)

    single = "one core" if results["environment"]["single_core"] else "NOT pinned to one core"
    print(f"controller cost per call, {single} ({results['environment']['cpu_model']})")
    print(
        f"{'kind':<10} {'controller':<10} {'n=1 us':>8} {'x clip':>7} "
        f"{'n=1024 us':>10} {'ns/robot':>9} {'x clip':>7}"
    )
    by_key = {(r["kind"], r["controller"], r["n"]): r for r in rows}
    for kind, name, n in by_key:
        if n != 1:
            continue
        one, batch = by_key[(kind, name, 1)], by_key[(kind, name, 1024)]
        print(
            f"{kind:<10} {name:<10} {one['us_per_call_min']:>8.1f} {one['ratio_to_clip']:>7.1f} "
            f"{batch['us_per_call_min']:>10.1f} {batch['ns_per_robot']:>9.1f} "
            f"{batch['ratio_to_clip']:>7.1f}"
        )
    print(
        f"reference np.clip (n, 2): n=1 {by_key[('dynamic', 'pid', 1)]['ref_clip_us']:.2f} us, "
        f"n=1024 {by_key[('dynamic', 'pid', 1024)]['ref_clip_us']:.2f} us"
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
