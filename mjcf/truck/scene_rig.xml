<!-- Vertical rig for the truck (the paper's road input): each tyre stands on a road plate whose height is driven
     to the road displacement under that wheel, and a tyre spring (tendon tyre_<w>, hub -> plate) carries the
     load. Plates are joint-driven, not mocap, so the tyre damper sees the road velocity. The plates' x, y below
     are where truck.xml puts the hubs; bondbench.fullbody.truck_scene moves each plate under its hub and sets
     the tyre springs' stiffness and damping from the custom numerics tyre_stiffness / tyre_damping (no native
     MJCF home), so truck.xml stays the one place for those numbers. -->
<mujoco model="truck rig">
  <include file="truck.xml"/>

  <option>
    <!-- no contacts on the rig: the tyres reach the road only through their springs -->
    <flag contact="disable"/>
  </option>

  <default>
    <default class="plate">
      <!-- very heavy and gravity-compensated: the tyre force cannot move a plate within a step -->
      <joint type="slide" axis="0 0 1" damping="0" armature="0" limited="false"/>
      <geom type="box" size="0.45 0.35 0.02" pos="0 0 -0.02" contype="0" conaffinity="0" group="2" mass="0"
            rgba="0.35 0.35 0.35 1"/>
      <site type="sphere" size="0.05" group="4" rgba="0.1 0.9 0.1 1"/>
    </default>
    <default class="tyre_spring">
      <tendon width="0.04" rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 12" dir="0 0 -1" directional="true"/>
    <body name="road_fl" pos="4 2.28 0" gravcomp="1" childclass="plate">
      <inertial pos="0 0 0" mass="1e9" diaginertia="1e9 1e9 1e9"/>
      <joint name="road_fl_z"/>
      <geom name="road_fl"/>
      <site name="road_fl"/>
    </body>
    <body name="road_fr" pos="4 -2.28 0" gravcomp="1" childclass="plate">
      <inertial pos="0 0 0" mass="1e9" diaginertia="1e9 1e9 1e9"/>
      <joint name="road_fr_z"/>
      <geom name="road_fr"/>
      <site name="road_fr"/>
    </body>
    <body name="road_rl" pos="-4 2.28 0" gravcomp="1" childclass="plate">
      <inertial pos="0 0 0" mass="1e9" diaginertia="1e9 1e9 1e9"/>
      <joint name="road_rl_z"/>
      <geom name="road_rl"/>
      <site name="road_rl"/>
    </body>
    <body name="road_rr" pos="-4 -2.28 0" gravcomp="1" childclass="plate">
      <inertial pos="0 0 0" mass="1e9" diaginertia="1e9 1e9 1e9"/>
      <joint name="road_rr_z"/>
      <geom name="road_rr"/>
      <site name="road_rr"/>
    </body>
  </worldbody>

  <tendon>
    <!-- tyre springs: stiffness and damping are set from tyre_stiffness / tyre_damping before compiling -->
    <spatial name="tyre_fl" class="tyre_spring"><site site="tyre_susp_fl"/><site site="road_fl"/></spatial>
    <spatial name="tyre_fr" class="tyre_spring"><site site="tyre_susp_fr"/><site site="road_fr"/></spatial>
    <spatial name="tyre_rl" class="tyre_spring"><site site="tyre_susp_rl"/><site site="road_rl"/></spatial>
    <spatial name="tyre_rr" class="tyre_spring"><site site="tyre_susp_rr"/><site site="road_rr"/></spatial>
  </tendon>
</mujoco>
