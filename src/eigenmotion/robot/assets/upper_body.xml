<mujoco model="eigenmotion_upper_body">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false" />
  <worldbody>
    <body name="base_mount">
      <inertial pos="0 0 -0.08" mass="5" diaginertia="0.03 0.02 0.03" />
      <geom name="pelvis" type="box" pos="0 0 -0.08" size="0.1 0.14 0.06" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1" />
      <body name="torso">
        <joint name="waist" type="hinge" axis="0 1 0" range="-0.2617993877991494 0.7853981633974483" damping="0.1" armature="0.05" limited="true" />
        <inertial pos="0 0 0.2" mass="10" diaginertia="0.3 0.25 0.3" />
        <geom name="chest" type="box" pos="0 0 0.22" size="0.035 0.15499999999999997 0.22" contype="0" conaffinity="0" rgba="0.75 0.78 0.82 1" />
        <geom name="head" type="sphere" pos="0 0 0.6000000000000001" size="0.1" contype="0" conaffinity="0" rgba="0.75 0.78 0.82 1" />
        <site name="l_shoulder" pos="0 0.21 0.4" size="0.015" rgba="0.2 0.4 1 1" />
        <body name="l_shoulder_pitch_link" pos="0 0.21 0.4">
          <joint name="l_shoulder_pitch" type="hinge" axis="0 1 0" range="-3.141592653589793 1.0471975511965976" damping="0.1" armature="0.01" limited="true" />
          <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
          <body name="l_shoulder_roll_link">
            <joint name="l_shoulder_roll" type="hinge" axis="1 0 0" range="-0.7853981633974483 2.792526803190927" damping="0.1" armature="0.01" limited="true" />
            <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
            <body name="l_upper_arm">
              <joint name="l_upper_arm_yaw" type="hinge" axis="0 0 1" range="-2.0943951023931953 2.0943951023931953" damping="0.1" armature="0.01" limited="true" />
              <inertial pos="0 0 -0.125" mass="1.8" diaginertia="0.009375 0.009375 0.00144" />
              <geom name="l_upper_arm_geom" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.04" contype="0" conaffinity="0" rgba="0.55 0.6 0.7 1" />
              <site name="l_elbow" pos="0 0 -0.25" size="0.012" rgba="0.2 0.4 1 1" />
              <body name="l_elbow_link" pos="0 0 -0.25">
                <joint name="l_elbow_pitch" type="hinge" axis="0 -1 0" range="0 2.530727415391778" damping="0.1" armature="0.01" limited="true" />
                <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
                <body name="l_forearm">
                  <joint name="l_forearm_yaw" type="hinge" axis="0 0 1" range="-2.0943951023931953 2.0943951023931953" damping="0.1" armature="0.01" limited="true" />
                  <inertial pos="0 0 -0.115" mass="1.2" diaginertia="0.0052899999999999996 0.0052899999999999996 0.00054" />
                  <geom name="l_forearm_geom" type="capsule" fromto="0 0 0 0 0 -0.23" size="0.03" contype="0" conaffinity="0" rgba="0.55 0.6 0.7 1" />
                  <body name="l_wrist_link" pos="0 0 -0.23">
                    <joint name="l_wrist_pitch" type="hinge" axis="1 0 0" range="-1.5707963267948966 1.5707963267948966" damping="0.1" armature="0.01" limited="true" />
                    <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
                    <body name="l_hand_link">
                      <joint name="l_wrist_roll" type="hinge" axis="0 1 0" range="-1.3089969389957472 1.3089969389957472" damping="0.1" armature="0.01" limited="true" />
                      <inertial pos="0 0 -0.09" mass="0.7" diaginertia="0.0011666666666666668 0.0016158333333333333 0.0004958333333333333" />
                      <geom name="l_palm" type="box" pos="0 0.01 -0.11" size="0.045 0.01 0.07" contype="2" conaffinity="0" condim="4" friction="1 0.01 0.0001" rgba="0.85 0.75 0.65 1" />
                      <site name="l_hand" pos="0 0 -0.09" quat="0.7071067811865476 0 0.7071067811865476 0" size="0.008" rgba="1 1 0 1" />
                      <site name="l_thumb" pos="0.04 0 -0.09" size="0.008" rgba="1 0.3 0.3 1" />
                      <site name="l_middle" pos="0 0 -0.15" size="0.008" rgba="1 0.3 0.3 1" />
                      <site name="l_pinky" pos="-0.04 0 -0.09" size="0.008" rgba="1 0.3 0.3 1" />
                      <site name="l_wrist" pos="0 0 0" quat="0.7071067811865476 0 0.7071067811865476 0" size="0.01" rgba="0.2 0.9 0.2 1" />
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <site name="r_shoulder" pos="0 -0.21 0.4" size="0.015" rgba="0.2 0.4 1 1" />
        <body name="r_shoulder_pitch_link" pos="0 -0.21 0.4">
          <joint name="r_shoulder_pitch" type="hinge" axis="0 1 0" range="-3.141592653589793 1.0471975511965976" damping="0.1" armature="0.01" limited="true" />
          <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
          <body name="r_shoulder_roll_link">
            <joint name="r_shoulder_roll" type="hinge" axis="-1 0 0" range="-0.7853981633974483 2.792526803190927" damping="0.1" armature="0.01" limited="true" />
            <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
            <body name="r_upper_arm">
              <joint name="r_upper_arm_yaw" type="hinge" axis="0 0 -1" range="-2.0943951023931953 2.0943951023931953" damping="0.1" armature="0.01" limited="true" />
              <inertial pos="0 0 -0.125" mass="1.8" diaginertia="0.009375 0.009375 0.00144" />
              <geom name="r_upper_arm_geom" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.04" contype="0" conaffinity="0" rgba="0.55 0.6 0.7 1" />
              <site name="r_elbow" pos="0 0 -0.25" size="0.012" rgba="0.2 0.4 1 1" />
              <body name="r_elbow_link" pos="0 0 -0.25">
                <joint name="r_elbow_pitch" type="hinge" axis="0 -1 0" range="0 2.530727415391778" damping="0.1" armature="0.01" limited="true" />
                <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
                <body name="r_forearm">
                  <joint name="r_forearm_yaw" type="hinge" axis="0 0 -1" range="-2.0943951023931953 2.0943951023931953" damping="0.1" armature="0.01" limited="true" />
                  <inertial pos="0 0 -0.115" mass="1.2" diaginertia="0.0052899999999999996 0.0052899999999999996 0.00054" />
                  <geom name="r_forearm_geom" type="capsule" fromto="0 0 0 0 0 -0.23" size="0.03" contype="0" conaffinity="0" rgba="0.55 0.6 0.7 1" />
                  <body name="r_wrist_link" pos="0 0 -0.23">
                    <joint name="r_wrist_pitch" type="hinge" axis="-1 0 0" range="-1.5707963267948966 1.5707963267948966" damping="0.1" armature="0.01" limited="true" />
                    <inertial pos="0 0 0" mass="0.05" diaginertia="1e-05 1e-05 1e-05" />
                    <body name="r_hand_link">
                      <joint name="r_wrist_roll" type="hinge" axis="0 1 0" range="-1.3089969389957472 1.3089969389957472" damping="0.1" armature="0.01" limited="true" />
                      <inertial pos="0 0 -0.09" mass="0.7" diaginertia="0.0011666666666666668 0.0016158333333333333 0.0004958333333333333" />
                      <geom name="r_palm" type="box" pos="0 -0.01 -0.11" size="0.045 0.01 0.07" contype="2" conaffinity="0" condim="4" friction="1 0.01 0.0001" rgba="0.85 0.75 0.65 1" />
                      <site name="r_hand" pos="0 0 -0.09" quat="0.7071067811865476 0 0.7071067811865476 0" size="0.008" rgba="1 1 0 1" />
                      <site name="r_thumb" pos="0.04 0 -0.09" size="0.008" rgba="1 0.3 0.3 1" />
                      <site name="r_middle" pos="0 0 -0.15" size="0.008" rgba="1 0.3 0.3 1" />
                      <site name="r_pinky" pos="-0.04 0 -0.09" size="0.008" rgba="1 0.3 0.3 1" />
                      <site name="r_wrist" pos="0 0 0" quat="0.7071067811865476 0 0.7071067811865476 0" size="0.01" rgba="0.2 0.9 0.2 1" />
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <force name="l_wrist_force" site="l_wrist" />
    <torque name="l_wrist_torque" site="l_wrist" />
    <force name="r_wrist_force" site="r_wrist" />
    <torque name="r_wrist_torque" site="r_wrist" />
  </sensor>
</mujoco>
