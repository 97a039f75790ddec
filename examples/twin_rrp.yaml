# Two RRP arms (the seed arm of examples/rrp.yaml) on a turning torso: a tree of 7 joints in
# modified DH with Khalil and Kleinfinger's tree notation.  Each arm's first row names its
# parent (the torso) and is placed by gamma (a turn about the torso's z axis) before the usual
# alpha, a, theta, d: the shoulders sit w to the left and to the right of the torso's axis.
# SI units: m, kg, kg m^2.
name: twin_rrp
convention: modified
gravity: [0, 0, -9.81]
parameters:
  h0: 0.8        # torso height
  w: 0.25        # shoulder offset from the torso's axis
  h1: 0.3        # height of joint 2 above the shoulder
  d2: 0.15
  l3: 0.5
links:
  - name: torso
    joint: revolute
    d: h0
    mass: 12.0
    com: [0, 0, -h0/2]
    inertia: {xx: 0.7, yy: 0.7, zz: 0.2}
  - name: left1
    parent: torso
    joint: revolute
    gamma: 90 deg
    a: w
    d: h1
    mass: 4.0
    com: [0, 0, -h1/2]
    inertia: {xx: 0.04, yy: 0.04, zz: 0.02}
  - name: left2
    joint: revolute
    alpha: 90 deg
    d: d2
    mass: 2.5
    com: [0, 0, -d2/2]
    inertia: {xx: 0.01, yy: 0.012, zz: 0.008}
  - name: left3
    joint: prismatic
    alpha: -90 deg
    mass: 1.5
    com: [0, 0, -l3/2]
    inertia: {xx: 0.032, yy: 0.032, zz: 0.002}
  - name: right1
    parent: torso
    joint: revolute
    gamma: -90 deg
    a: w
    d: h1
    mass: 4.0
    com: [0, 0, -h1/2]
    inertia: {xx: 0.04, yy: 0.04, zz: 0.02}
  - name: right2
    joint: revolute
    alpha: 90 deg
    d: d2
    mass: 2.5
    com: [0, 0, -d2/2]
    inertia: {xx: 0.01, yy: 0.012, zz: 0.008}
  - name: right3
    joint: prismatic
    alpha: -90 deg
    mass: 1.5
    com: [0, 0, -l3/2]
    inertia: {xx: 0.032, yy: 0.032, zz: 0.002}
