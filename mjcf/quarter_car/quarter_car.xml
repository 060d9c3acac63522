<!-- Quarter-car: a sprung mass (a quarter of a passenger car body) on a suspension spring-damper over an unsprung
     wheel mass, each moving vertically only. Every number and its source: README.md beside this file. The
     tyre's road side lives in scene.xml (tyre spring-damper from the wheel hub to the driven road plate). -->
<mujoco model="quarter_car">
  <compiler angle="radian" autolimits="true"/>
  <!-- RK4 at 0.5 ms: the fastest mode (wheel hop, |lambda| = 74 1/s) gives dt*|lambda| = 0.04, far inside
       RK4's stability limit; `bondbench bench --machine quarter_car` lists the other settings. -->
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.81"/>

  <custom>
    <!-- the active suspension's control rate: one action per 1 ms (2 timesteps), the scenarios' sample rate -->
    <numeric name="ctrl_rate_hz" data="1000"/>
  </custom>

  <default>
    <default class="quarter_car">
      <joint type="slide" axis="0 0 1" damping="0" armature="0" limited="false"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" mass="0"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="1" group="3" condim="1" mass="0"/>
      </default>
      <default class="mount">
        <site type="sphere" size="0.03" group="4" rgba="0.9 0.1 0.1 1"/>
      </default>
      <default class="spring">
        <tendon width="0.02" rgba="0.2 0.5 0.9 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Sprung mass: a quarter of a 1600 kg passenger car, centre of mass 0.7 m above the road. -->
    <body name="body" pos="0 0 0.7" childclass="quarter_car">
      <inertial pos="0 0 0" mass="400" diaginertia="30 30 40"/>
      <joint name="body_heave"/>
      <geom name="body" class="visual" type="box" size="0.4 0.3 0.1" rgba="0.2 0.4 0.8 1"/>
      <site name="body_susp" class="mount"/>
    </body>
    <!-- Unsprung mass: wheel, tyre, hub, brake and half the links; hub 0.3 m above the road (tyre radius). -->
    <body name="wheel" pos="0 0 0.3" childclass="quarter_car">
      <inertial pos="0 0 0" mass="40" diaginertia="0.9 1.6 0.9"/>
      <joint name="wheel_heave"/>
      <geom name="wheel" class="collision" type="cylinder" size="0.3 0.1" zaxis="0 1 0"/>
      <geom name="wheel_visual" class="visual" type="cylinder" size="0.3 0.1" zaxis="0 1 0" rgba="0.1 0.1 0.1 1"/>
      <site name="wheel_susp" class="mount"/>
      <site name="wheel_hub" class="mount"/>
    </body>
  </worldbody>

  <tendon>
    <!-- Suspension: k_s = 20 kN/m, c_s = 1.5 kN s/m (unstressed at qpos0). -->
    <spatial name="susp" class="spring" stiffness="20000" damping="1500">
      <site site="body_susp"/><site site="wheel_susp"/></spatial>
  </tendon>

  <actuator>
    <!-- Active suspension: a force along the suspension (N, positive pushes body and wheel apart, as a compressed
         spring does), limited to half the sprung weight; ctrl 0 leaves the passive car. -->
    <motor name="susp_act" tendon="susp" gear="1" ctrllimited="true" ctrlrange="-2000 2000"/>
  </actuator>
</mujoco>
