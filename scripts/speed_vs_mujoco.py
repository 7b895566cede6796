#!/usr/bin/env python3
"""softleg beside MuJoCo on the same leg, the same steps and the same torques, in one sitting.

MuJoCo loads assets/leg.urdf itself (45 kg payload as the file has it, no collision shapes, the
URDF's joint limits). Both engines take 8,000 steps of 2 ms from the same squat posture:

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
own ratio, which a slow spell of a shared machine disturbs less.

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
STEPS = 8000
DT_S = 0.002
# (joint, rad): the same start posture as START_Q_RAD in examples/speed/workloads.rs.
START_Q_RAD = [("ankle", 0.35), ("knee", -1.6), ("hip", 1.4)]


def torque_pattern_nm(t_s):
    """The same function as torque_pattern_nm in examples/speed/workloads.rs."""
    w = 2.0 * math.pi
    return (
        -20.0 + 30.0 * math.sin(w * 0.5 * t_s),
        120.0 + 60.0 * math.sin(w * 0.7 * t_s + 1.0),
        -40.0 + 40.0 * math.sin(w * 0.3 * t_s + 2.0),
    )


def mujoco_model(mujoco):
    """The URDF with a motor on each joint (gear 1, unlimited), at the runs' step."""
    spec = mujoco.MjSpec.from_file(os.path.join(ROOT, "assets", "leg.urdf"))
    for name, _ in START_Q_RAD:
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    model = spec.compile()
    model.opt.timestep = DT_S
    return model


def start(mujoco, model, data):
    mujoco.mj_resetData(model, data)
    for name, q in START_Q_RAD:
        data.qpos[model.joint(name).qposadr[0]] = q
    mujoco.mj_forward(model, data)


def mujoco_workloads():
    import numpy as np
    import mujoco
    from mujoco import rollout

    model = mujoco_model(mujoco)
    data = mujoco.MjData(model)
    order = [model.actuator(name).id for name, _ in START_Q_RAD]
    control = np.zeros((1, STEPS, model.nu))
    for k in range(STEPS):
        for a, tau in zip(order, torque_pattern_nm(k * DT_S)):
            control[0, k, a] = tau
    state = np.zeros((1, mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    start(mujoco, model, data)
    mujoco.mj_getState(model, data, state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    runner = rollout.Rollout(nthread=None)

    def passive():
        start(mujoco, model, data)
        data.ctrl[:] = 0.0
        t = time.perf_counter()
        mujoco.mj_step(model, data, nstep=STEPS)
        return time.perf_counter() - t

    def torque():
        t = time.perf_counter()
        runner.rollout(model, data, state, control)
        return time.perf_counter() - t

    passive()
    torque()
    return mujoco.__version__, passive, torque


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
    try:
        version, passive, torque = mujoco_workloads()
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
        f"{STEPS} steps of {DT_S * 1e3:g} ms, assets/leg.urdf; {args.rounds} rounds; "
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
            f"{m / STEPS * 1e6:>8.2f} {ratio:>9} {paired:>7}"
        )
    print("x MuJoCo: median over median; paired: median of the rounds' own ratios")

if __name__ == "__main__":
    main()
