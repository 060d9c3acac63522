<!-- Drive-over scene for the truck: the truck stays in place (its bodies have only heave, roll and pitch) and
     the road moves under it at -V along x. The road body carries the half-sine bump, which
     bondbench.fullbody.truck_scene builds via MjSpec from the scenario's height H and length L (a convex
     prism under the left and right wheels alike), placed so that the front tyres' contact points reach the
     bump start at t = 0. The tyres touch the floor and the bump through explicit contact pairs, also made
     there, whose direct (-stiffness, -damping) solref is derived from tyre_stiffness / tyre_damping. -->
<mujoco model="truck drive-over">
  <include file="truck.xml"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20"/>
  </visual>

  <asset>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
             markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 12" dir="0 0 -1" directional="true"/>
    <!-- flat road: collides with the tyres only through the contact pairs -->
    <geom name="floor" type="plane" size="0 0 0.05" material="groundplane" contype="0" conaffinity="0"/>
    <!-- the moving road: driven at -V along x; very heavy so contact forces cannot change its speed -->
    <body name="road">
      <inertial pos="0 0 0" mass="1e9" diaginertia="1e9 1e9 1e9"/>
      <joint name="road_x" type="slide" axis="1 0 0" damping="0" armature="0" limited="false"/>
    </body>
  </worldbody>
</mujoco>
