<?xml version="1.0"?>
<!-- Mini Cheetah: 13 links (trunk + ab/ad, thigh, shank per leg, leg order FR FL HR HL),
     12 revolute joints. SI units. Rotor masses are lumped into the links that carry the
     motors; the hip-link CAD inertia is replaced by the nearest physically valid one.
     Provenance of every number: README.md in this directory. -->
<robot name="mini_cheetah">
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.52"/>
      <inertia ixx="0.01203322" ixy="0" ixz="0" iyy="0.0397725" iyz="0" izz="0.04677072"/>
    </inertial>
    <collision name="trunk_box">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.38 0.098 0.1"/></geometry>
    </collision>
  </link>
  <link name="FR_abad">
    <inertial>
      <origin xyz="0 -0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="-5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="-9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="0 0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002057644191" ixy="-0.0002104956704" ixz="-1.278605102e-05" iyy="0.002177801215" iyz="1.742244877e-05" izz="0.0004894776058"/>
    </inertial>
    <collision name="FR_knee">
      <origin xyz="0 0 -0.209" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <link name="FR_shank">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision name="FR_foot">
      <origin xyz="0 -0.004 -0.195" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="FR_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="FR_abad"/>
    <origin xyz="0.19 -0.049 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="17" velocity="40"/>
  </joint>
  <joint name="FR_hip_joint" type="revolute">
    <parent link="FR_abad"/>
    <child link="FR_thigh"/>
    <origin xyz="0 -0.062 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.0" upper="3.0" effort="17" velocity="40"/>
  </joint>
  <joint name="FR_knee_joint" type="revolute">
    <parent link="FR_thigh"/>
    <child link="FR_shank"/>
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.8" effort="26" velocity="25.72"/>
  </joint>
  <link name="FL_abad">
    <inertial>
      <origin xyz="0 0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="0 -0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002057644191" ixy="0.0002104956704" ixz="-1.278605102e-05" iyy="0.002177801215" iyz="-1.742244877e-05" izz="0.0004894776058"/>
    </inertial>
    <collision name="FL_knee">
      <origin xyz="0 0 -0.209" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <link name="FL_shank">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision name="FL_foot">
      <origin xyz="0 0.004 -0.195" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="FL_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="FL_abad"/>
    <origin xyz="0.19 0.049 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="17" velocity="40"/>
  </joint>
  <joint name="FL_hip_joint" type="revolute">
    <parent link="FL_abad"/>
    <child link="FL_thigh"/>
    <origin xyz="0 0.062 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.0" upper="3.0" effort="17" velocity="40"/>
  </joint>
  <joint name="FL_knee_joint" type="revolute">
    <parent link="FL_thigh"/>
    <child link="FL_shank"/>
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.8" effort="26" velocity="25.72"/>
  </joint>
  <link name="HR_abad">
    <inertial>
      <origin xyz="0 -0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="-5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="-9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <link name="HR_thigh">
    <inertial>
      <origin xyz="0 0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002057644191" ixy="-0.0002104956704" ixz="-1.278605102e-05" iyy="0.002177801215" iyz="1.742244877e-05" izz="0.0004894776058"/>
    </inertial>
    <collision name="HR_knee">
      <origin xyz="0 0 -0.209" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <link name="HR_shank">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision name="HR_foot">
      <origin xyz="0 -0.004 -0.195" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="HR_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="HR_abad"/>
    <origin xyz="-0.19 -0.049 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="17" velocity="40"/>
  </joint>
  <joint name="HR_hip_joint" type="revolute">
    <parent link="HR_abad"/>
    <child link="HR_thigh"/>
    <origin xyz="0 -0.062 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.0" upper="3.0" effort="17" velocity="40"/>
  </joint>
  <joint name="HR_knee_joint" type="revolute">
    <parent link="HR_thigh"/>
    <child link="HR_shank"/>
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.8" effort="26" velocity="25.72"/>
  </joint>
  <link name="HL_abad">
    <inertial>
      <origin xyz="0 0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <link name="HL_thigh">
    <inertial>
      <origin xyz="0 -0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002057644191" ixy="0.0002104956704" ixz="-1.278605102e-05" iyy="0.002177801215" iyz="-1.742244877e-05" izz="0.0004894776058"/>
    </inertial>
    <collision name="HL_knee">
      <origin xyz="0 0 -0.209" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <link name="HL_shank">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision name="HL_foot">
      <origin xyz="0 0.004 -0.195" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="HL_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="HL_abad"/>
    <origin xyz="-0.19 0.049 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="17" velocity="40"/>
  </joint>
  <joint name="HL_hip_joint" type="revolute">
    <parent link="HL_abad"/>
    <child link="HL_thigh"/>
    <origin xyz="0 0.062 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.0" upper="3.0" effort="17" velocity="40"/>
  </joint>
  <joint name="HL_knee_joint" type="revolute">
    <parent link="HL_thigh"/>
    <child link="HL_shank"/>
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.8" effort="26" velocity="25.72"/>
  </joint>
</robot>
