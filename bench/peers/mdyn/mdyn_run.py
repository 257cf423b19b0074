#!/usr/bin/env python3
"""One MDyn (A. Camara, github.com/AlfredoCamaraC/MDyn) calculation of a
bench/peers case, on the modes vbi computes for the same beam.

    mdyn_run.py MDYN_DIR MODE_SHAPES_CSV CASE DT [SAMPLING [HISTORY_FILE]]

MODE_SHAPES_CSV is `vbi modes CONFIG --count 10 --out DIR`'s
mode_shapes.csv of the case's configuration (bench/peers/mdyn_*.json),
whose frequencies and Rayleigh damping ratios (`vbi modes --json`) come
through the environment, MDYN_FREQ_HZ and MDYN_XI (comma lists; compare.py
sets them).
CASE: "force" (a constant force, MDyn's MovingLoads.ConstantMovingLoads) or
"quarter" (a mass on a spring, MDyn's MovingLoads.VBIvertical). Prints the
peak downward mid-span deflection and the CPU seconds of the set-up of the
load and modal matrices together with the time loop.
SAMPLING "nodes" (default) gives MDyn the modes at vbi's nodes; "all" at
every point of the CSV (nodes and element midpoints, MDyn's own elements
then half as long): MDyn interpolates a mode linearly between its nodes,
vbi uses the cubic (Hermite) shape inside an element.
Written for vbi's bench/peers; it calls MDyn's classes and functions and
contains none of MDyn's code.
"""
import os
import sys
import time

import numpy as np

mdyn, shapes_csv, case, dt = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
sys.path.insert(0, os.path.join(mdyn, "code"))
from MDyn_forcing import MovingLoads  # noqa: E402
from MDyn_solver import InitialiseMDOFNewmark, MDOFNewmark, structuralResponse  # noqa: E402
from MDyn_utils import ModalMatrices  # noqa: E402

# The case: bench/peers/mdyn_force.json and mdyn_quarter.json (the bridge
# and vehicle of MDyn's examples moving_vehicle_loads/ and
# moving_vehicle_quartercar/: 40 m, 100 elements, 18.5 t, 730 kN/m, 100 km/h,
# 7 modes, run for 2 L / v).
L, n_modes = 40.0, 7
mass, k_v = 18.5e3, 730e3
speed = 100.0 / 3.6
t_end = 2.0 * L / speed

# vbi's mode shapes at the nodes (the CSV samples nodes and element midpoints)
rows = [l for l in open(shapes_csv) if not l.startswith("#")][1:]
data = np.array([[float(v) for v in l.split(",")] for l in rows])
x_all = data[:, 0]
sampling = sys.argv[5] if len(sys.argv) > 5 else "nodes"
keep = slice(None, None, 2) if sampling == "nodes" else slice(None)
x_nodes, phi_nodes = x_all[keep], data[keep, 1:]
n_el = len(x_nodes) - 1
assert n_el % 2 == 0 and abs(x_nodes[-1] - L) < 1e-9, (n_el, x_nodes[-1])
n_nodes = len(x_nodes)
freq = np.array([float(v) for v in os.environ["MDYN_FREQ_HZ"].split(",")])
xi = np.array([float(v) for v in os.environ["MDYN_XI"].split(",")])
dof_active = [1, 2, 3, 4, 5, 6]
phi = np.zeros((6 * n_nodes, phi_nodes.shape[1]))
phi[2 * n_nodes:3 * n_nodes, :] = phi_nodes  # Uz; the other DOFs unused here

kw = dict(DOFactive=dof_active, modesToInclude=range(1, n_modes + 1),
          NumberOfNodes=n_nodes, Phi=phi, wnv=2 * np.pi * freq, xinv=xi,
          beta=0.25, gamma=0.5, NodeX=x_nodes, NodeNumber=np.arange(n_nodes) + 1.0,
          BeamNode1=np.arange(n_el) + 1.0, BeamNode2=np.arange(n_el) + 2.0,
          BeamLength=np.full(n_el, L / n_el), BeamNumber=np.arange(n_el) + 1.0,
          DirectionLoad=3, DirectionMoment=4,
          VehicleBeams=np.column_stack([np.arange(n_el) + 1.0, np.zeros(n_el)]),
          XCGVehicle0=[0.0], YCGVehicle0=[0.0], VVehicle=[speed], IrregularityFlag="Off")
if case == "force":
    kw.update(PVehicle=[[-mass * 9.81]], XVehicle=[[0.0]], YVehicle=[[0.0]])
else:
    kw.update(MassVehicles=[[mass]], DampingVehicles=[[0.0]], StiffnessVehicles=[[k_v]],
              VehicleType=["quarterCar"], XVehicle=[[0]], YVehicle=[[0]])

t = np.arange(0.0, t_end, dt)
c0 = time.process_time()
ml = MovingLoads(**kw)
M, C, K, phi_r = ModalMatrices(**kw).filterModalMatrices()
pn0, u, udot = ModalMatrices(**kw).initialiseModalVectors()
r = np.zeros(6 * n_nodes)
rdot = np.zeros(6 * n_nodes)
if case != "force":
    q, qdot, q2dot = (ml.initialiseVehicleResponse() for _ in range(3))
    F = ml.InitialiseVehicleReactions()
    zp = ml.InitialiseContactIrregularities()
mid = 2 * n_nodes + n_el // 2
w_mid = np.zeros(len(t))
for i in range(1, len(t)):
    u2dot, kbar, a, b = InitialiseMDOFNewmark(pn0, u, udot, 0.25, 0.5, t[i] - t[i - 1], M, C, K)
    xy = ml.FindCentroidLoadConstantSpeed(0, t[i])
    if case == "force":
        p = ml.ConstantMovingLoads(0, xy)
    else:
        p, q[0], qdot[0], F[0], zp[0], _ = ml.VBIvertical(0, xy, r, rdot, q[0], qdot[0], F[0],
                                                         zp[0], [t[i - 1], t[i]])
    pn = np.dot(np.transpose(phi_r), p)
    pn.shape = u.shape
    u, udot, u2dot = MDOFNewmark(pn0, pn, u, udot, u2dot, 0.25, 0.5, t[i] - t[i - 1], kbar, a, b)
    r, rdot, _ = structuralResponse(u, udot, u2dot, phi_r)
    pn0 = pn
    w_mid[i] = r[mid]
cpu = time.process_time() - c0
print("case %s dt %g steps %d peak_mid_m %.12e solver_cpu_s %.6f" % (case, dt, len(t) - 1,
                                                                     -w_mid.min(), cpu))
if len(sys.argv) > 6:
    np.savetxt(sys.argv[6], np.column_stack([t, w_mid]), delimiter=",", fmt="%.17g")
