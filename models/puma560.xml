<!--
  PUMA 560, 6-DOF, from primitives (no meshes): the arm of P. I. Corke and B. Armstrong-Helouvry,
  "A search for consensus among model parameters reported for the PUMA 560 robot", Proc. IEEE
  ICRA 1994, pp. 1608-1613, as tabulated in the Robotics Toolbox's mdl_puma560 (P. I. Corke,
  "Robotics, Vision and Control", Springer).

  Standard Denavit-Hartenberg (frame i = frame i-1 Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)):
    i   d (m)     a (m)    alpha     m (kg)  r_i (m, in frame i)         I_i diag (kg m^2, about the COM, frame i)
    1   0         0        +pi/2     0       0 0 0                       (0.175) 0.35 (0.175)
    2   0         0.4318   0         17.4    -0.3638 0.006 0.2275        0.13 0.524 0.539
    3   0.15005   0.0203   -pi/2     4.8     -0.0203 -0.0141 0.070       0.066 0.086 0.0125
    4   0.4318    0        +pi/2     0.82    0 0.019 0                   1.8e-3 1.3e-3 1.8e-3
    5   0         0        -pi/2     0.34    0 0 0                       0.3e-3 0.4e-3 0.3e-3
    6   0         0        0         0.09    0 0 0.032                   0.15e-3 0.15e-3 0.04e-3
  Motor inertia as MuJoCo armature (reflected through the gear): armature_i = Jm_i G_i^2 with
  Jm = 200e-6 (joints 1-3), 33e-6 (4-6) kg m^2 and G = -62.6111, 107.815, -53.7063, 76.0364,
  71.923, 76.686.
  Link 3's published tensor is not physical (Ixx + Izz = 0.0785 < Iyy = 0.086): its Izz is
  raised from 0.0125 to 0.02, the least value that satisfies the triangle inequality.
  Link 1 turns about y_1 only and its centre of mass is on that axis, so only its Iyy = 0.35
  enters the dynamics: its Ixx, Izz (0 in the table) are set to 0.175 (the triangle inequality)
  and its mass (0 in the table) to 1 kg (MuJoCo needs a moving body's mass > 0).

  Body i sits at the origin of DH frame i-1 and turns about its z axis; its <inertial> is r_i,
  I_i carried into that body by Tz(d) Tx(a) Rx(alpha). The site "flange" is frame 6, "tool" is
  0.1 m along z_6 (the controlled point). Torque motors with gear 1 (ctrl = joint torque, N m).
  No joint limits, no contacts; gravity -9.81 m/s^2 along z.
-->
<mujoco model="puma560">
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
    <geom name="base" type="cylinder" size="0.1 0.3" pos="0 0 -0.32" rgba="0.3 0.3 0.3 1"/>
    <body name="link1" pos="0 0 0" quat="1 0 0 0">
      <joint name="q1" axis="0 0 1" armature="0.784029968642" damping="0"/>
      <inertial pos="0 0 0" quat="0.707106781187 0.707106781187 0 0" mass="1" diaginertia="0.175 0.35 0.175"/>
      <geom class="visual" type="sphere" size="0.04"/>
      <body name="link2" pos="0 0 0" quat="0.707106781187 0.707106781187 0 0">
        <joint name="q2" axis="0 0 1" armature="2.324814845" damping="0"/>
        <inertial pos="0.068 0.006 0.2275" quat="1 0 0 0" mass="17.4" diaginertia="0.13 0.524 0.539"/>
        <geom class="visual" fromto="0 0 0 0.4318 0 0"/>
        <body name="link3" pos="0.4318 0 0" quat="1 0 0 0">
          <joint name="q3" axis="0 0 1" armature="0.576873331938" damping="0"/>
          <inertial pos="0 0.07 0.16415" quat="0.707106781187 -0.707106781187 0 0" mass="4.8" diaginertia="0.066 0.086 0.02"/>
          <geom class="visual" fromto="0 0 0 0 0 0.15005"/>
          <geom class="visual" fromto="0 0 0.15005 0.0203 0 0.15005"/>
          <body name="link4" pos="0.0203 0 0.15005" quat="0.707106781187 -0.707106781187 0 0">
            <joint name="q4" axis="0 0 1" armature="0.190790626124" damping="0"/>
            <inertial pos="0 0 0.4508" quat="0.707106781187 0.707106781187 0 0" mass="0.82" diaginertia="0.0018 0.0013 0.0018"/>
            <geom class="visual" fromto="0 0 0 0 0 0.4318"/>
            <body name="link5" pos="0 0 0.4318" quat="0.707106781187 0.707106781187 0 0">
              <joint name="q5" axis="0 0 1" armature="0.170706291657" damping="0"/>
              <inertial pos="0 0 0" quat="0.707106781187 -0.707106781187 0 0" mass="0.34" diaginertia="0.0003 0.0004 0.0003"/>
              <geom class="visual" type="sphere" size="0.04"/>
              <body name="link6" pos="0 0 0" quat="0.707106781187 -0.707106781187 0 0">
                <joint name="q6" axis="0 0 1" armature="0.194064505668" damping="0"/>
                <inertial pos="0 0 0.032" quat="1 0 0 0" mass="0.09" diaginertia="0.00015 0.00015 4e-05"/>
                <geom class="visual" type="sphere" size="0.04"/>
                <site name="flange" pos="0 0 0" quat="1 0 0 0"/>
                <site name="tool" pos="0 0 0.1" rgba="1 0 0 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau_q1" joint="q1" gear="1"/>
    <motor name="tau_q2" joint="q2" gear="1"/>
    <motor name="tau_q3" joint="q3" gear="1"/>
    <motor name="tau_q4" joint="q4" gear="1"/>
    <motor name="tau_q5" joint="q5" gear="1"/>
    <motor name="tau_q6" joint="q6" gear="1"/>
  </actuator>
</mujoco>
