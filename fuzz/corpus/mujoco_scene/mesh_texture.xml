<mujoco>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="16" height="16" rgb1="1 1 1" rgb2="0 0 0"/>
    <material name="m" texture="grid" texrepeat="2 2" texuniform="true"/>
    <mesh name="tet" vertex="0 0 0 1 0 0 0 1 0 0 0 1"/>
  </asset>
  <worldbody>
    <light name="a" pos="0 0 2"/><light name="b" pos="1 1 2" directional="true"/>
    <geom type="mesh" mesh="tet" material="m"/>
    <geom type="cylinder" size="0.2 0.5" pos="2 0 0" zaxis="1 0 0"/>
  </worldbody>
</mujoco>
