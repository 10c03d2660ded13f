"""``pendulab envs``: the Gymnasium environments -- list them, check them, roll them out."""

from __future__ import annotations

import argparse
from typing import Any

EPILOG = """\
examples:
  pendulab envs                                   # the registered ids and their spaces
  pendulab envs --check pendulab/Furuta-Balance-v0     # gymnasium's check_env
  pendulab envs --rollout pendulab/CartPole-Balance-v0 --num-envs 1024 --steps 500 --json

Needs the gym extra: pip install 'pendulab[gym]'.  In Python:
  gymnasium.make_vec(id, num_envs=1024, vectorization_mode="vector_entry_point")
"""


def register(sub: Any) -> None:
    p = sub.add_parser(
        "envs",
        help="Gymnasium environments on the plants: list, check, roll out (gym extra)",
        description="List pendulab's Gymnasium environments, run gymnasium's check_env on one, "
        "or roll one out with random actions (its vector form steps the struct-of-arrays kernel).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--check", metavar="ID", help="run gymnasium.utils.env_checker.check_env on ID")
    p.add_argument("--rollout", metavar="ID", help="roll ID out with uniform random actions")
    p.add_argument("--num-envs", type=int, default=1, help="environments stepped together (default 1)")
    p.add_argument("--steps", type=int, default=200, help="steps of the rollout (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the rollout (default 0)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run)


def _list() -> list[dict[str, Any]]:
    import gymnasium

    from ..envs import TASKS

    out = []
    for tid, t in TASKS.items():
        env = gymnasium.make(tid)
        out.append({"id": tid, "preset": t.preset, "task": t.task, "dt": t.dt,
                    "max_episode_steps": t.max_episode_steps,
                    "observation_shape": list(env.observation_space.shape or ()),
                    "action_shape": list(env.action_space.shape or ())})
        env.close()
    return out


def _rollout(tid: str, num_envs: int, steps: int, seed: int) -> dict[str, Any]:
    import time

    import gymnasium
    import numpy as np

    from ..errors import ParameterError

    if num_envs < 1 or steps < 1:
        raise ParameterError(f"num_envs and steps must be >= 1, got {num_envs}, {steps}")
    envs = gymnasium.make_vec(tid, num_envs=num_envs, vectorization_mode="vector_entry_point")
    envs.reset(seed=seed)
    envs.action_space.seed(seed)
    ret = np.zeros(num_envs)
    ends = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        _, r, term, trunc, _ = envs.step(envs.action_space.sample())
        ret += r
        ends += int(np.count_nonzero(term | trunc))
    dt = time.perf_counter() - t0
    envs.close()
    return {"id": tid, "num_envs": num_envs, "steps": steps, "episodes_ended": ends,
            "mean_return": float(ret.mean()), "env_steps_per_s": num_envs * steps / dt}


def run(args: argparse.Namespace) -> int:
    """Execute ``pendulab envs``."""
    from ..errors import require, unknown

    require("gymnasium", what="the Gymnasium environments", extra="gym")
    from ..envs import TASKS
    from ._common import emit_json

    for tid in (args.check, args.rollout):
        if tid is not None and tid not in TASKS:
            raise unknown("environment", tid, tuple(TASKS))
    if args.check:
        import warnings

        import gymnasium
        from gymnasium.utils.env_checker import check_env

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(gymnasium.make(args.check).unwrapped)
        res: Any = {"id": args.check, "check_env": "passed",
                    "warnings": sorted({str(w.message) for w in caught})}
    elif args.rollout:
        res = _rollout(args.rollout, args.num_envs, args.steps, args.seed)
    else:
        res = _list()
    if args.json:
        emit_json(res)
        return 0
    if isinstance(res, list):
        for e in res:
            print(f"{e['id']:<36} {e['task']:<9} dt {e['dt']:g} s, obs {e['observation_shape']}, "
                  f"action {e['action_shape']}, {e['max_episode_steps']} steps")
    elif "check_env" in res:
        print(f"{res['id']}: check_env passed" + "".join(f"\n  note: {w}" for w in res["warnings"]))
    else:
        print(f"{res['id']}: {res['num_envs']} envs x {res['steps']} steps, {res['episodes_ended']} "
              f"episodes ended, mean return {res['mean_return']:.4g}, "
              f"{res['env_steps_per_s']:.3g} env-steps/s")
    return 0
