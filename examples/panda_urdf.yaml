# The Franka Emika Panda read from its URDF (examples/panda.urdf, franka_description with the
# inertial parameters of Gaz et al. 2019), the chain ending at the hand: the two finger joints are
# held at 0 (panda_finger_joint2 mimics panda_finger_joint1) and the hand and fingers are merged
# into link 7, with the fixed flange joint panda_joint8 and panda_hand_joint.
urdf: panda.urdf
name: panda_urdf
tip: panda_hand
lock: {panda_finger_joint1: 0}
