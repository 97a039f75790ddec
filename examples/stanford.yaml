# The Stanford (Scheinman) arm, standard DH (Rz(theta) Tz(d) Tx(a) Rx(alpha)), joint 3 prismatic,
# SI units (m, kg, kg m^2).
#
# Source: Peter Corke's Robotics Toolbox, model `Stanford` (MATLAB mdl_stanford.m; Python
# roboticstoolbox/models/DH/Stanford.py), which cites
#   kinematics: "Modelling, trajectory calculation and servoing of a computer controlled arm",
#               Stanford AIM-177, Figure 2.3;
#   dynamics:   R. P. Paul, "Robot Manipulators: Mathematics, Programming and Control", MIT
#               Press 1981, Tables 6.5 and 6.6 (masses, centres of mass, inertias);
#   and Dobrotin & Scheinman, "Design of a computer controlled manipulator for robot
#   research", IJCAI 1973 (joint ranges).
# Every mass, centre of mass and inertia below is the toolbox's, unchanged (the MATLAB and Python
# files agree on all of them); Paul's tables themselves were not seen.  The geometry follows
# mdl_stanford.m: d6 = 0.263 and a3 = 0 (the Python Stanford.py has d6 = 0 and a3 = 0.0203, the
# PUMA's value).  As in the toolbox, `com` is the toolbox's r (centre of mass in link frame i)
# and the inertia is about the centre of mass in link-frame axes.  The toolbox lists I as
# [Ixx Iyy Izz Ixy Iyz Ixz]; every published product of inertia is 0, so only xx, yy, zz appear
# below.  Motor (armature) inertias are left out.
#
# What is physically odd about the published values:
#  * Link 5: I = (0.003, 0.0004, 0) with com = (0, 0.566, 0.003).  Izz = 0 would belong to a
#    body with no extent off the z5 axis (a thin rod along z5), whose other two moments would
#    then be equal; and 0.0004 + 0 < 0.003 breaks the triangle inequality, so no rigid body has
#    these moments.  Joint 5 spins link 5 about y5 (alpha5 = 90 deg), so Iyy = 0.0004 is the
#    moment it sees.
#  * Link 4: (0.002, 0.001, 0.001) meets the triangle inequality with equality (0.001 + 0.001 =
#    0.002): a flat plate of no thickness in x4.  Legal, and no warning.
#  * Several centres of mass (link 2: y = -1.054, link 3: z = -6.447, link 5: y = 0.566,
#    link 6: z = 1.554) are implausibly large for an arm that reaches about 1.3 m; they are
#    probably a unit slip in the transcription (cm or dm read as m).  They are kept exactly as
#    published so that results compare with the toolbox; no corrected table was found.
# How rrpgen treats them: positive semi-definite tensors (zero moments included) are accepted; a
# tensor that breaks the triangle inequality builds as given, with one warning line (here one:
# links[4].inertia).  `strict: true` in this file (or `--strict`) refuses it instead.  M(q) stays
# regular: every joint moves some mass or inertia.
name: stanford
convention: standard
gravity: [0, 0, -9.81]
parameters:
  d1: 0.412
  d2: 0.154
  d6: 0.263
links:
  - name: q1
    joint: revolute
    d: d1
    a: 0
    alpha: -90 deg
    mass: 9.29
    com: [0, 0.0175, -0.1105]
    inertia: {xx: 0.276, yy: 0.255, zz: 0.071}
  - name: q2
    joint: revolute
    d: d2
    a: 0
    alpha: 90 deg
    mass: 5.01
    com: [0, -1.054, 0]
    inertia: {xx: 0.108, yy: 0.018, zz: 0.100}
  - name: d3
    joint: prismatic
    theta: -90 deg
    a: 0
    alpha: 0
    mass: 4.25
    com: [0, 0, -6.447]
    inertia: {xx: 2.51, yy: 2.51, zz: 0.006}
  - name: q4
    joint: revolute
    d: 0
    a: 0
    alpha: -90 deg
    mass: 1.08
    com: [0, 0.092, -0.054]
    inertia: {xx: 0.002, yy: 0.001, zz: 0.001}
  - name: q5
    joint: revolute
    d: 0
    a: 0
    alpha: 90 deg
    mass: 0.63
    com: [0, 0.566, 0.003]
    inertia: {xx: 0.003, yy: 0.0004, zz: 0}      # as published; breaks the triangle inequality
  - name: q6
    joint: revolute
    d: d6
    a: 0
    alpha: 0
    mass: 0.51
    com: [0, 0, 1.554]
    inertia: {xx: 0.013, yy: 0.013, zz: 0.0003}
