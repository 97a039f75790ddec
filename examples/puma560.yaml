# The Unimation PUMA 560, standard DH (Rz(theta) Tz(d) Tx(a) Rx(alpha)), SI units (m, kg, kg m^2).
#
# Source: Peter Corke's Robotics Toolbox, model `Puma560` (Python: roboticstoolbox/models/DH/
# Puma560.py; MATLAB: mdl_puma560.m, "params of 8/95"), which takes its kinematic and inertial
# values from P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters
# reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613, itself built on
# B. Armstrong, O. Khatib and J. Burdick, "The explicit dynamic model and inertial parameters of
# the PUMA 560 arm", Proc. IEEE ICRA 1986.  Every a, d, alpha, mass, centre of mass and inertia
# below is the toolbox's, unchanged; both toolbox files agree on all of them except the pedestal:
#  * d1: the Python Puma560.py includes the 26.45 inch pedestal (mounting surface to shoulder
#    axis; an older Python revision wrote it as 0.672 m); the MATLAB mdl_puma560 uses d1 = 0.
#    We keep the pedestal; it only shifts the base.
# As in the toolbox, `com` is the toolbox's r (centre of mass in link frame i) and the inertia is
# about the centre of mass in link-frame axes.  The toolbox lists I as [Ixx Iyy Izz Ixy Iyz Ixz];
# every published product of inertia is 0, so only xx, yy, zz appear below.  Motor inertias, gear
# ratios and friction of the toolbox model are left out.
#
# What is physically odd about the published values:
#  * Link 1 is massless (m1 = 0) yet has an inertia, I1 = (0, 0.35, 0).  The toolbox notes that
#    Armstrong found no value for m1 and that it "does not appear in the equation for tau1".
#    This is legal for the dynamics: y1 is the joint-1 axis (alpha1 = 90 deg), the centre of mass
#    sits on that fixed axis, and link 1 only ever spins about it, so I1yy = 0.35 is the one
#    number of link 1 that enters M, C, g or tau.  As a rigid body it is impossible: moments
#    (0, 0, 0.35) break the triangle inequality (0 + 0 < 0.35).
#  * Link 3's moments (Ixx, Iyy, Izz) = (0.066, 0.086, 0.0125) break the triangle inequality:
#    0.066 + 0.0125 = 0.0785 < 0.086, so no rigid body has them.
#  * Link 1's zero moments: I1xx = 0 alone would make it a thin rod along x1, I1zz = 0 alone one
#    along z1; both together leave a point at the centre of mass, which would have I1yy = 0 too.
#    They are presumably placeholders for unknown values; they never enter the dynamics.
# How rrpgen treats them: a zero mass and positive semi-definite tensors are accepted; each tensor
# that breaks the triangle inequality builds as given, with one warning line (here two:
# links[0].inertia and links[2].inertia).  `strict: true` in this file (or `--strict`) refuses
# them instead.  M(q) stays regular: every joint moves some inertia.
name: puma560
convention: standard
gravity: [0, 0, -9.81]
parameters:
  inch: 0.0254
  d1: 26.45 * inch   # pedestal: mounting surface to shoulder axis
  a2: 0.4318
  a3: 0.0203
  d3: 0.15005
  d4: 0.4318
links:
  - name: q1
    joint: revolute
    d: d1
    a: 0
    alpha: 90 deg
    mass: 0                                  # as published; see header
    com: [0, 0, 0]
    inertia: {xx: 0, yy: 0.35, zz: 0}        # as published; see header
  - name: q2
    joint: revolute
    d: 0
    a: a2
    alpha: 0
    mass: 17.4
    com: [-0.3638, 0.006, 0.2275]
    inertia: {xx: 0.13, yy: 0.524, zz: 0.539}
  - name: q3
    joint: revolute
    d: d3
    a: a3
    alpha: -90 deg
    mass: 4.8
    com: [-0.0203, -0.0141, 0.070]
    inertia: {xx: 0.066, yy: 0.086, zz: 0.0125}  # as published; breaks the triangle inequality
  - name: q4
    joint: revolute
    d: d4
    a: 0
    alpha: 90 deg
    mass: 0.82
    com: [0, 0.019, 0]
    inertia: {xx: 1.8e-3, yy: 1.3e-3, zz: 1.8e-3}
  - name: q5
    joint: revolute
    d: 0
    a: 0
    alpha: -90 deg
    mass: 0.34
    com: [0, 0, 0]
    inertia: {xx: 0.3e-3, yy: 0.4e-3, zz: 0.3e-3}
  - name: q6
    joint: revolute
    d: 0
    a: 0
    alpha: 0
    mass: 0.09
    com: [0, 0, 0.032]
    inertia: {xx: 0.15e-3, yy: 0.15e-3, zz: 0.04e-3}
