#!/usr/bin/env python3
"""softleg beside MuJoCo on the same leg, the same steps and the same torques, in one sitting.

MuJoCo loads assets/leg.urdf itself (45 kg payload as the file has it, no collision shapes, the
URDF's joint limits). Both engines take 8,000 steps of 2 ms from the same squat posture; the
step, count, posture and every step's torques come from softleg's own definition
(`speed --describe`), so the two sides cannot drift apart:

  mujoco_passive   mj_step, no torque (MuJoCo's C loop, `nstep`)
  mujoco_torque    the same with the torque pattern of examples/speed/workloads.rs, through
                   motor actuators and mujoco.rollout (a C loop, no Python per step)
  leg_passive      softleg's Rapier leg alone, no torque
  leg_torque       the same under the same torque pattern
  run_no_exo       squat_to_stand_45kg, the person without the device, 16 s, no practice
  run_zero_torque  squat_to_stand_45kg, the device worn but passive, 16 s, no practice
  run_assist       squat_to_stand_45kg, the person under torque assistance, 16 s, no practice
  run_knee_45kg    knee_45kg (the paper's knee case on the leg), 16 s

Each round runs every workload once, in that order (MuJoCo in this process, softleg's in one
process of the `speed` example, after one untimed warm-up of each); the table gives the median
and the least time over the rounds, and two ratios to MuJoCo (passive workloads to
mujoco_passive, the others to mujoco_torque): median over median, and the median of each round's
own ratio, which a slow spell of a shared machine disturbs less. Last, a check that both
engines simulate the same leg: the largest joint-angle difference after 0.1 s, passive and
driven (before the chain reaches a stop, where MuJoCo's soft limits and Rapier's hard ones part).

Set-up (the peer is not a dependency of the project):
  python3 -m pip install mujoco==4.2.0 numpy
  cargo build --release --example speed
  python3 scripts/speed_vs_mujoco.py --rounds 7

The root crate's criterion bench times the same softleg workloads:
  cargo bench --bench side_by_side
"""

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def describe(binary):
    """The leg workloads as softleg defines them (examples/speed/workloads.rs): steps, step,
    start posture, every step's torques, and softleg's angles after a short check."""
    out = subprocess.run(
        [binary, "--describe"], check=True, capture_output=True, text=True, cwd=ROOT
    )
    return json.loads(out.stdout)


def mujoco_model(mujoco, work):
    """The URDF with a motor on each joint (gear 1, unlimited), at the runs' step."""
    spec = mujoco.MjSpec.from_file(os.path.join(ROOT, "assets", "leg.urdf"))
    for name in work["joints"]:
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    model = spec.compile()
    model.opt.timestep = work["dt_s"]
    return model


def start(mujoco, model, data, work):
    mujoco.mj_resetData(model, data)
    for name, q in work["start_q_rad"].items():
        data.qpos[model.joint(name).qposadr[0]] = q
    mujoco.mj_forward(model, data)


def mujoco_workloads(work):
    import numpy as np
    import mujoco
    from mujoco import rollout

    steps = work["steps"]
    model = mujoco_model(mujoco, work)
    data = mujoco.MjData(model)
    order = [model.actuator(name).id for name in work["joints"]]
    control = np.zeros((1, steps, model.nu))
    control[0][:, order] = np.array(work["torque_nm"])
    state = np.zeros((1, mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    start(mujoco, model, data, work)
    mujoco.mj_getState(model, data, state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    runner = rollout.Rollout(nthread=None)

    def check(driven):
        """MuJoCo's joint angles after the check's steps, to set beside softleg's."""
        start(mujoco, model, data, work)
        for k in range(work["check_steps"]):
            data.ctrl[:] = control[0, k] if driven else 0.0
            mujoco.mj_step(model, data)
        return [data.qpos[model.joint(name).qposadr[0]] for name in work["joints"]]

    def passive():
        start(mujoco, model, data, work)
        data.ctrl[:] = 0.0
        t = time.perf_counter()
        mujoco.mj_step(model, data, nstep=steps)
        return time.perf_counter() - t

    def torque():
        t = time.perf_counter()
        runner.rollout(model, data, state, control)
        return time.perf_counter() - t

    checks = {"passive": check(False), "torque": check(True)}
    passive()
    torque()
    return mujoco.__version__, checks, passive, torque


def softleg_round(binary):
    out = subprocess.run(
        [binary, "--rounds", "1"], check=True, capture_output=True, text=True, cwd=ROOT
    )
    return {d["workload"]: d["seconds"][0] for d in map(json.loads, out.stdout.splitlines())}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=7, help="rounds (default 7)")
    parser.add_argument(
        "--speed",
        default=os.path.join(ROOT, "target", "release", "examples", "speed"),
        help="softleg's speed example (default: target/release/examples/speed)",
    )
    args = parser.parse_args()
    if args.rounds < 1:
        sys.exit("--rounds must be at least 1")
    if not os.access(args.speed, os.X_OK):
        sys.exit(f"{args.speed}: not built (cargo build --release --example speed)")
    work = describe(args.speed)
    steps = work["steps"]
    try:
        version, checks, passive, torque = mujoco_workloads(work)
    except ImportError as e:
        sys.exit(f"MuJoCo is not installed ({e}): python3 -m pip install mujoco==4.2.0 numpy")

    times = {}
    for _ in range(args.rounds):
        times.setdefault("mujoco_passive", []).append(passive())
        times.setdefault("mujoco_torque", []).append(torque())
        for name, s in softleg_round(args.speed).items():
            times.setdefault(name, []).append(s)

    median = {k: statistics.median(v) for k, v in times.items()}
    print(
        f"{steps} steps of {work['dt_s'] * 1e3:g} ms, assets/leg.urdf; {args.rounds} rounds; "
        f"MuJoCo {version}; {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores; {time.strftime('%Y-%m-%d')}"
    )
    print(
        f"{'workload':<16} {'median ms':>10} {'min ms':>8} {'us/step':>8} "
        f"{'x MuJoCo':>9} {'paired':>7}"
    )
    for name, m in median.items():
        peer = "mujoco_passive" if name.endswith("passive") else "mujoco_torque"
        ratio, paired = "", ""
        if not name.startswith("mujoco"):
            ratio = f"{m / median[peer]:.2f}"
            # Each round's softleg time over the same round's MuJoCo time, then the median:
            # the machine's slow spells hit both sides of a pair alike.
            pairs = [a / b for a, b in zip(times[name], times[peer])]
            paired = f"{statistics.median(pairs):.2f}"
        print(
            f"{name:<16} {m * 1e3:>10.2f} {min(times[name]) * 1e3:>8.2f} "
            f"{m / steps * 1e6:>8.2f} {ratio:>9} {paired:>7}"
        )
    print("x MuJoCo: median over median; paired: median of the rounds' own ratios")
    # The same leg? Both engines' joint angles a short time in, before any stop.
    for case, q_mujoco in checks.items():
        q_softleg = work["check_q_rad"][case]
        worst = max(abs(a - b) for a, b in zip(q_mujoco, q_softleg))
        print(
            f"after {work['check_steps'] * work['dt_s']:g} s {case}: largest joint-angle "
            f"difference softleg - MuJoCo {math.degrees(worst):.3f} deg"
        )


if __name__ == "__main__":
    main()
