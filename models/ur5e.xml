<!--
  Universal Robots UR5e, 6-DOF, from primitives (no meshes), after Universal Robots' published
  "DH parameters for calculations of kinematics and dynamics" (universal-robots.com, article
  "Parameters for calculations of kinematics and dynamics"): standard DH, masses and centres of
  mass in the DH frames.

    i   d (m)    a (m)     alpha    m (kg)   centre of mass (m, frame i)
    1   0.1625   0         +pi/2    3.761    0 -0.02561 0.00193
    2   0        -0.425    0        8.058    0.2125 0 0.11336
    3   0        -0.3922   0        2.846    0.15 0 0.0265
    4   0.1333   0         +pi/2    1.37     0 -0.0018 0.01634
    5   0.0997   0         -pi/2    1.3      0 0.0018 0.01634
    6   0.0996   0         0        0.365    0 0 -0.001159

  Inertias: Universal Robots publishes none, so they are chosen here, about each centre of mass,
  axes of frame i: links 2 and 3 are uniform solid cylinders of radius 0.06 m and length |a_i|
  along x_i (m r^2/2 along, m (3 r^2 + l^2)/12 across); link 1 a uniform solid sphere of radius
  0.06 m and links 4-6 of radius 0.045 m (2/5 m r^2). No armature, no damping.

  Body i sits at the origin of DH frame i-1 and turns about its z axis; its <inertial> is the
  centre of mass carried into that body by Tz(d) Tx(a) Rx(alpha). The site "flange" is frame 6,
  "tool" is 0.05 m along z_6 (the controlled point). Torque motors with gear 1. No joint limits,
  no contacts; gravity -9.81 m/s^2 along z.
-->
<mujoco model="ur5e">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <joint type="hinge" limited="false"/>
    <geom type="capsule" size="0.03" mass="0" contype="0" conaffinity="0" rgba="0.45 0.55 0.7 1"/>
    <default class="visual">
      <geom group="1"/>
    </default>
    <site size="0.015" rgba="1 0.5 0 1"/>
  </default>

  <worldbody>
    <light pos="0 -2 3" dir="0 0.5 -1"/>
    <geom name="base" type="cylinder" size="0.075 0.05" pos="0 0 -0.05" rgba="0.3 0.3 0.3 1"/>
    <body name="shoulder_link" pos="0 0 0" quat="1 0 0 0">
      <joint name="shoulder_pan" axis="0 0 1" armature="0" damping="0"/>
      <inertial pos="0 -0.00193 0.13689" quat="0.707106781187 0.707106781187 0 0" mass="3.761" diaginertia="0.00541584 0.00541584 0.00541584"/>
      <geom class="visual" fromto="0 0 0 0 0 0.1625"/>
      <body name="upper_arm_link" pos="0 0 0.1625" quat="0.707106781187 0.707106781187 0 0">
        <joint name="shoulder_lift" axis="0 0 1" armature="0" damping="0"/>
        <inertial pos="-0.2125 0 0.11336" quat="1 0 0 0" mass="8.058" diaginertia="0.0145044 0.1285418875 0.1285418875"/>
        <geom class="visual" fromto="0 0 0 -0.425 0 0"/>
        <body name="forearm_link" pos="-0.425 0 0" quat="1 0 0 0">
          <joint name="elbow" axis="0 0 1" armature="0" damping="0"/>
          <inertial pos="-0.2422 0 0.0265" quat="1 0 0 0" mass="2.846" diaginertia="0.0051228 0.039042575887 0.039042575887"/>
          <geom class="visual" fromto="0 0 0 -0.3922 0 0"/>
          <body name="wrist_1_link" pos="-0.3922 0 0" quat="1 0 0 0">
            <joint name="wrist_1" axis="0 0 1" armature="0" damping="0"/>
            <inertial pos="0 -0.01634 0.1315" quat="0.707106781187 0.707106781187 0 0" mass="1.37" diaginertia="0.0011097 0.0011097 0.0011097"/>
            <geom class="visual" fromto="0 0 0 0 0 0.1333"/>
            <body name="wrist_2_link" pos="0 0 0.1333" quat="0.707106781187 0.707106781187 0 0">
              <joint name="wrist_2" axis="0 0 1" armature="0" damping="0"/>
              <inertial pos="0 0.01634 0.0979" quat="0.707106781187 -0.707106781187 0 0" mass="1.3" diaginertia="0.001053 0.001053 0.001053"/>
              <geom class="visual" fromto="0 0 0 0 0 0.0997"/>
              <body name="wrist_3_link" pos="0 0 0.0997" quat="0.707106781187 -0.707106781187 0 0">
                <joint name="wrist_3" axis="0 0 1" armature="0" damping="0"/>
                <inertial pos="0 0 0.098441" quat="1 0 0 0" mass="0.365" diaginertia="0.00029565 0.00029565 0.00029565"/>
                <geom class="visual" fromto="0 0 0 0 0 0.0996"/>
                <site name="flange" pos="0 0 0.0996" quat="1 0 0 0"/>
                <site name="tool" pos="0 0 0.1496" rgba="1 0 0 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau_shoulder_pan" joint="shoulder_pan" gear="1"/>
    <motor name="tau_shoulder_lift" joint="shoulder_lift" gear="1"/>
    <motor name="tau_elbow" joint="elbow" gear="1"/>
    <motor name="tau_wrist_1" joint="wrist_1" gear="1"/>
    <motor name="tau_wrist_2" joint="wrist_2" gear="1"/>
    <motor name="tau_wrist_3" joint="wrist_3" gear="1"/>
  </actuator>
</mujoco>
