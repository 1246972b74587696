<!--
  Planar three-link arm, from primitives: the paper's two-link elbow arm with one more link, a
  redundant arm for the task-space laws (task space: the tool point in the arm's x-z plane,
  m = 2, n = 3). Parameters chosen here (no published arm): lengths L = 0.6, 0.5, 0.3 m,
  masses m = 4.0, 3.0, 1.5 kg, each link a uniform rod (centre of mass at L/2, inertia
  m L^2/12 about the axes across it, 1e-6 kg m^2 along it).

  Convention as the two-link arm: the hinge axes point along -y so that a positive angle raises
  the arm (x toward +z), q1 from the horizontal x axis, each next angle relative to its link;
  gravity -9.8 m/s^2 along z. The site "tool" is the tip of link 3. Torque motors, gear 1.
-->
<mujoco model="three_link">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.8">
    <flag contact="disable"/>
  </option>

  <default>
    <joint type="hinge" axis="0 -1 0" limited="false"/>
    <geom type="capsule" size="0.03" mass="0" contype="0" conaffinity="0" rgba="0.45 0.55 0.7 1"/>
    <default class="visual">
      <geom group="1"/>
    </default>
    <site size="0.015" rgba="1 0.5 0 1"/>
  </default>

  <worldbody>
    <light pos="0 -3 3" dir="0 1 -1"/>
    <geom name="base" type="cylinder" size="0.06 0.05" euler="1.5708 0 0" rgba="0.3 0.3 0.3 1"/>
    <body name="link1" pos="0 0 0">
      <joint name="q1"/>
      <inertial pos="0.3 0 0" mass="4.0" diaginertia="1e-6 0.12 0.12"/>
      <geom class="visual" fromto="0 0 0 0.6 0 0"/>
      <body name="link2" pos="0.6 0 0">
        <joint name="q2"/>
        <inertial pos="0.25 0 0" mass="3.0" diaginertia="1e-6 0.0625 0.0625"/>
        <geom class="visual" fromto="0 0 0 0.5 0 0"/>
        <body name="link3" pos="0.5 0 0">
          <joint name="q3"/>
          <inertial pos="0.15 0 0" mass="1.5" diaginertia="1e-6 0.01125 0.01125"/>
          <geom class="visual" fromto="0 0 0 0.3 0 0"/>
          <site name="tool" pos="0.3 0 0" rgba="1 0 0 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau_q1" joint="q1" gear="1"/>
    <motor name="tau_q2" joint="q2" gear="1"/>
    <motor name="tau_q3" joint="q3" gear="1"/>
  </actuator>
</mujoco>
