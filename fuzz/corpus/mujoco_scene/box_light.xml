<mujoco model="fuzz">
  <visual><global offwidth="64" offheight="48"/><headlight ambient="0.2 0.2 0.2"/></visual>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="5 5 0.1" rgba="0.5 0.5 0.5 1"/>
    <geom type="box" pos="1 0 0.5" size="0.5 0.5 0.5"/>
    <body name="rig" mocap="true" pos="0 0 1">
      <camera name="cam" fovy="60"/>
      <geom type="sphere" size="0.05" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
