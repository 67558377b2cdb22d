"""Approach, then Cartesian PI force control on the sponge: the thesis's control script
(§4.3.1 approach algorithm, Fig. 4.21 law, Table G.1 sponge gains) ported from ambf_client.

AMBF:     c = Client(); c.connect(); psm = c.get_obj_handle('psm/baselink'); time.sleep(dt)
probesim: world = probesim.World.thesis_scene('sponge'); psm = world.get_obj_handle('psm/rcm')
          ... world.step(10)   # one 100 Hz control tick, in process and deterministic
"""

import os
from collections import deque

import numpy as np

import probesim
from probesim import psm as kinematics

DURATION_S = float(os.environ.get("PROBESIM_EXAMPLE_DURATION", "8"))
TARGET_N, KP, KI = 2.0, 1.5e-3, 0.4e-3  # Table G.1, sponge (m/N per 10 ms tick)
DL, DF, COUNT_MAX = 2e-4, 0.1, 20  # approach: step (m), force band (N), ticks in the band
TICK = 10  # physics steps (1 ms) per control tick

world = probesim.World.thesis_scene("sponge")
arm = world.get_obj_handle("psm/rcm")  # joints: 0 outer yaw, 1 outer pitch, 2 insertion
tip = world.get_obj_handle("psm/tip_ball")  # get_force(): the tip-joint sensor (+z pressing)
base = world.psm_base
window: deque = deque(maxlen=10)  # the thesis's moving average, N = 10


def read_force() -> float:
    window.append(tip.get_force()[2])
    return float(np.mean(window))


def tip_in_base() -> np.ndarray:
    return np.linalg.solve(base, np.append(tip.get_pos(), 1.0))[:3]


# Approach: lengthen (or shorten) the insertion until the force has been near the target.
length, count = arm.get_joint_pos(2), 0
while world.time < DURATION_S and count < COUNT_MAX:
    force = read_force()
    length += DL if force < TARGET_N else -DL
    arm.set_joint_pos(2, length)
    count += abs(force - TARGET_N) < DF
    world.step(TICK)

# Cartesian PI: Z_des = Z_read + PI(F* - F), with base z up, so pressing harder is -z.
x_des, y_des, _ = tip_in_base()
integral, forces = 0.0, []
while world.time < DURATION_S:
    error = TARGET_N - read_force()
    integral += error
    z_des = tip_in_base()[2] - (KP * error + KI * integral)
    for i, q in enumerate(kinematics.probe_ik([x_des, y_des, z_des])):
        arm.set_joint_pos(i, q)
    world.step(TICK)
    forces.append(window[-1])

print(f"approach ticks in band: {count}; t = {world.time:.2f} s")
print(f"mean force over the last second: {np.mean(forces[-100:]):.4f} N")
