<!--
  arm6: a six-axis arm written for rrpgen's MJCF front end, laid out as the MuJoCo Menagerie arms
  are (a class per joint size, geoms whose inertias MuJoCo computes, one link with its own
  <inertial>). Not a product's data: the geometry and masses are made up, about those of a 5 kg
  payload arm with a 0.9 m reach. License: MIT, as rrpgen.

  What it shows:
    * classes: joint damping and armature by size (size1 at the base, size3 at the wrist);
    * inertias from geoms at the class's density, a geom with its own mass (link5), and an
      explicit <inertial> (link2);
    * orientation forms: axisangle (link2), xyaxes (link4), zaxis (link5, link6);
    * a hinge off its body's origin: link3's frame is at the middle of the forearm, its joint at
      the elbow (pos="0 -0.19 0");
    * a body without a joint (flange) at the tip, welded to link6: the default tip and tool frame.

  rrpgen build examples/arm.xml reads it through MuJoCo's compiler (pip install 'rrpgen[mjcf]').
-->
<mujoco model="arm6">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>

  <default>
    <default class="arm6">
      <joint axis="0 0 1" range="-3.1 3.1"/>
      <geom density="2000" rgba="0.75 0.75 0.8 1"/>
      <default class="size1">
        <joint damping="4" armature="0.4"/>
      </default>
      <default class="size2">
        <joint damping="2" armature="0.2"/>
      </default>
      <default class="size3">
        <joint damping="0.5" armature="0.05"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="link0" childclass="arm6">
      <geom type="cylinder" size="0.09 0.04" pos="0 0 0.04"/>
      <body name="link1" pos="0 0 0.08">
        <joint name="joint1" class="size1"/>
        <geom type="cylinder" size="0.07 0.06" pos="0 0 0.06"/>
        <body name="link2" pos="0 0 0.16" axisangle="1 0 0 1.5707963267948966">
          <joint name="joint2" class="size1" range="-2 2"/>
          <inertial pos="0 0.2 0.01" quat="0.7071068 0.7071068 0 0" mass="9.5" diaginertia="0.16 0.16 0.012"/>
          <geom type="cylinder" size="0.065 0.06"/>
          <geom type="capsule" fromto="0 0 0 0 0.42 0" size="0.05"/>
          <body name="link3" pos="0 0.61 0">
            <joint name="joint3" class="size2" pos="0 -0.19 0" range="-2.6 2.6"/>
            <geom type="cylinder" size="0.055 0.05" pos="0 -0.19 0"/>
            <geom type="capsule" fromto="0 -0.19 0 0 0.19 0" size="0.04"/>
            <body name="link4" pos="0 0.19 0" xyaxes="1 0 0 0 0 -1">
              <joint name="joint4" class="size3"/>
              <geom type="cylinder" size="0.045 0.05" pos="0 0 0.05"/>
              <body name="link5" pos="0 0 0.1" zaxis="1 0 0">
                <joint name="joint5" class="size3" range="-2.2 2.2"/>
                <geom type="sphere" size="0.045" mass="0.8"/>
                <body name="link6" pos="-0.09 0 0" zaxis="-1 0 0">
                  <joint name="joint6" class="size3"/>
                  <geom type="cylinder" size="0.04 0.01"/>
                  <body name="flange" pos="0 0 0.02">
                    <site name="attachment_site"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
