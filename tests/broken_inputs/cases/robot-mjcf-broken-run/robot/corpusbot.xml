<mujoco model="corpusbot">
  <worldbody>
    <body name="base" pos="0 0 0.3">
      <freejoint/>
      <geom type="box" 