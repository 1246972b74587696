<!--
  Two-link elbow arm of the paper (Table 1, true column), in the world x-z plane with z up.

  Convention (docs/paper.md): q1 is measured from the horizontal x axis, q2 is relative
  to link 1, gravity acts along -z. The paper's task-space coordinates (x, y) are world (x, z).
  The hinge axes point along -y so that a positive angle raises the arm (x toward +z).

  Each link is massless but for a point mass at its distal end (paper "Point 5"): explicit
  <inertial> with a 1e-9 kg m^2 inertia so MuJoCo's M(q) equals the analytic point-mass M(q).
  The visual capsules have no mass and no contacts. The site "tool" is the measured point of
  the tip sensor: it sits at the link-2 tip and moves when a payload is grasped (afsmc.model).
  The body "payload" carries no mass until a payload is grasped.
-->
<mujoco model="two_link_elbow">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.8">
    <flag contact="disable"/>
  </option>

  <default>
    <joint type="hinge" axis="0 -1 0" damping="0" armature="0" frictionloss="0" limited="false"/>
    <geom type="capsule" mass="0" contype="0" conaffinity="0" size="0.025"/>
    <site size="0.02" rgba="1 0.5 0 1"/>
  </default>

  <visual>
    <global azimuth="90" elevation="0"/>
  </visual>

  <worldbody>
    <light pos="0 -3 3" dir="0 1 -1"/>
    <geom name="base" type="cylinder" size="0.06 0.05" euler="1.5708 0 0" rgba="0.3 0.3 0.3 1"/>
    <body name="link1" pos="0 0 0">
      <joint name="q1"/>
      <inertial pos="1 0 0" mass="5" diaginertia="1e-9 1e-9 1e-9"/>
      <geom name="link1_geom" fromto="0 0 0 1 0 0" rgba="0.2 0.45 0.8 1"/>
      <site name="elbow" pos="1 0 0"/>
      <body name="link2" pos="1 0 0">
        <joint name="q2"/>
        <inertial pos="0.8 0 0" mass="4" diaginertia="1e-9 1e-9 1e-9"/>
        <geom name="link2_geom" fromto="0 0 0 0.8 0 0" rgba="0.2 0.7 0.45 1"/>
        <site name="tip" pos="0.8 0 0"/>
        <site name="tool" pos="0.8 0 0" rgba="1 0 0 1"/>
        <body name="payload" pos="0.8 0 0">
          <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau1" joint="q1" gear="1"/>
    <motor name="tau2" joint="q2" gear="1"/>
  </actuator>

  <sensor>
    <framepos name="tip_pos" objtype="site" objname="tool"/>
    <framelinvel name="tip_vel" objtype="site" objname="tool"/>
    <jointpos name="q1_pos" joint="q1"/>
    <jointpos name="q2_pos" joint="q2"/>
    <jointvel name="q1_vel" joint="q1"/>
    <jointvel name="q2_vel" joint="q2"/>
  </sensor>
</mujoco>
