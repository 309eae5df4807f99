<?xml version="1.0"?>
<!-- The project's own Kinova JACO2 6-DOF 3-finger arm (j2n6s300), written by
     tools/sim/make_jaco_meshes.py from shared/reference/jaco2-kinematics.md. Edit the script,
     not this file. Visual meshes: meshes/*.obj (our primitives); collisions: primitives. -->
<robot name="j2n6s300">
  <link name="root"/>
  <link name="link_base">
    <inertial>
      <origin xyz="0.0 0.0 0.1255" rpy="0 0 0"/>
      <mass value="0.46784"/>
      <inertia ixx="1.158033e-03" ixy="0" ixz="0" iyy="1.158033e-03" iyz="0" izz="3.989950e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_base.obj"/></geometry>
      <material name="link_base_color"><color rgba="0.18 0.18 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0784" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0413" length="0.1568"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.0 -0.002 -0.0605" rpy="0 0 0"/>
      <mass value="0.7477"/>
      <inertia ixx="1.913929e-03" ixy="0" ixz="0" iyy="1.913929e-03" iyz="0" izz="6.376722e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_1.obj"/></geometry>
      <material name="link_1_color"><color rgba="0.1 0.1 0.11 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.08" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0413" length="0.16"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.11875" rpy="1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0413" length="0.0826"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.0 -0.2065 -0.01" rpy="0 0 0"/>
      <mass value="0.99"/>
      <inertia ixx="1.397517e-02" ixy="0" ixz="0" iyy="4.884000e-04" iyz="0" izz="1.424973e-02"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_2.obj"/></geometry>
      <material name="link_2_color"><color rgba="0.1 0.1 0.11 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0215" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0413" length="0.043"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 -0.41 -0.0215" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0413" length="0.043"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 -0.205 -0.0215" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.068 0.41 0.036"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.0 0.081 -0.0086" rpy="0 0 0"/>
      <mass value="0.6763"/>
      <inertia ixx="2.574071e-03" ixy="0" ixz="0" iyy="3.043350e-04" iyz="0" izz="2.574071e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_3.obj"/></geometry>
      <material name="link_3_color"><color rgba="0.1 0.1 0.11 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0215" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0413" length="0.043"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.105 -0.0114" rpy="1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.03" length="0.17"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.2073 -0.0114" rpy="1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0315" length="0.063"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="0.0 -0.037 -0.0642" rpy="0 0 0"/>
      <mass value="0.426367"/>
      <inertia ixx="7.736131e-04" ixy="0" ixz="0" iyy="7.736131e-04" iyz="0" izz="2.115313e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_4.obj"/></geometry>
      <material name="link_4_color"><color rgba="0.1 0.1 0.11 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 -0.018515 -0.03207" rpy="2.6180084509137136 0.0 0.0"/>
      <geometry><cylinder radius="0.0315" length="0.07406186940659816"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.0315"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 -0.03703 -0.06414" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.0315"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <inertial>
      <origin xyz="0.0 -0.037 -0.0642" rpy="0 0 0"/>
      <mass value="0.426367"/>
      <inertia ixx="7.736131e-04" ixy="0" ixz="0" iyy="7.736131e-04" iyz="0" izz="2.115313e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_5.obj"/></geometry>
      <material name="link_5_color"><color rgba="0.1 0.1 0.11 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 -0.018515 -0.03207" rpy="2.6180084509137136 0.0 0.0"/>
      <geometry><cylinder radius="0.0315" length="0.07406186940659816"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.0315"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 -0.03703 -0.06414" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.0315"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <inertial>
      <origin xyz="0.0 0.0 -0.06" rpy="0 0 0"/>
      <mass value="0.99"/>
      <inertia ixx="2.117445e-03" ixy="0" ixz="0" iyy="1.921425e-03" iyz="0" izz="1.623105e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_6.obj"/></geometry>
      <material name="link_6_color"><color rgba="0.22 0.22 0.24 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.045" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.1055" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.093 0.105 0.031"/></geometry>
    </collision>
  </link>
  <link name="end_effector"/>
  <link name="link_finger_1">
    <inertial>
      <origin xyz="0.022 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1.026042e-06" ixy="0" ixz="0" iyy="3.244167e-06" iyz="0" izz="3.388542e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_finger_1.obj"/></geometry>
      <material name="link_finger_1_color"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.027 -0.003 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.058 0.0265 0.023"/></geometry>
    </collision>
  </link>
  <link name="link_finger_tip_1">
    <inertial>
      <origin xyz="0.022 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="7.552083e-07" ixy="0" ixz="0" iyy="2.762708e-06" iyz="0" izz="2.674167e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_finger_tip_1.obj"/></geometry>
      <material name="link_finger_tip_1_color"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0255 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.053 0.02 0.0225"/></geometry>
    </collision>
  </link>
  <link name="link_finger_2">
    <inertial>
      <origin xyz="0.022 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1.026042e-06" ixy="0" ixz="0" iyy="3.244167e-06" iyz="0" izz="3.388542e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_finger_2.obj"/></geometry>
      <material name="link_finger_2_color"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.027 -0.003 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.058 0.0265 0.023"/></geometry>
    </collision>
  </link>
  <link name="link_finger_tip_2">
    <inertial>
      <origin xyz="0.022 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="7.552083e-07" ixy="0" ixz="0" iyy="2.762708e-06" iyz="0" izz="2.674167e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_finger_tip_2.obj"/></geometry>
      <material name="link_finger_tip_2_color"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0255 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.053 0.02 0.0225"/></geometry>
    </collision>
  </link>
  <link name="link_finger_3">
    <inertial>
      <origin xyz="0.022 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1.026042e-06" ixy="0" ixz="0" iyy="3.244167e-06" iyz="0" izz="3.388542e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_finger_3.obj"/></geometry>
      <material name="link_finger_3_color"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.027 -0.003 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.058 0.0265 0.023"/></geometry>
    </collision>
  </link>
  <link name="link_finger_tip_3">
    <inertial>
      <origin xyz="0.022 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="7.552083e-07" ixy="0" ixz="0" iyy="2.762708e-06" iyz="0" izz="2.674167e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link_finger_tip_3.obj"/></geometry>
      <material name="link_finger_tip_3_color"><color rgba="0.3 0.3 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0255 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.053 0.02 0.0225"/></geometry>
    </collision>
  </link>
  <joint name="joint_base" type="fixed">
    <parent link="root"/>
    <child link="link_base"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="joint_1" type="continuous">
    <parent link="link_base"/>
    <child link="link_1"/>
    <origin xyz="0.0 0.0 0.15675" rpy="0.0 3.141592653589793 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="40" velocity="0.6283"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.0 0.0016 -0.11875" rpy="-1.5707963267948966 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8203047" upper="5.4628806" effort="80" velocity="0.6283"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.0 -0.41 0.0" rpy="0.0 3.141592653589793 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.3316126" upper="5.9515727" effort="40" velocity="0.6283"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_4" type="continuous">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.0 0.2073 -0.0114" rpy="-1.5707963267948966 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="0.8378"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_5" type="continuous">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.0 -0.03703 -0.06414" rpy="1.0471975511965976 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="0.8378"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_6" type="continuous">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.0 -0.03703 -0.06414" rpy="1.0471975511965976 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="0.8378"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_end_effector" type="fixed">
    <parent link="link_6"/>
    <child link="end_effector"/>
    <origin xyz="0.0 0.0 -0.16" rpy="3.141592653589793 0.0 1.5707963267948966"/>
  </joint>
  <joint name="joint_finger_1" type="revolute">
    <parent link="link_6"/>
    <child link="link_finger_1"/>
    <origin xyz="0.00279 0.03126 -0.11467" rpy="-1.7047873384941834 0.6476144647144773 1.67317415161155"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.51" effort="2" velocity="1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_finger_tip_1" type="revolute">
    <parent link="link_finger_1"/>
    <child link="link_finger_tip_1"/>
    <origin xyz="0.044 -0.003 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2" effort="2" velocity="1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_finger_2" type="revolute">
    <parent link="link_6"/>
    <child link="link_finger_2"/>
    <origin xyz="0.02226 -0.02707 -0.11482" rpy="-1.570796327 0.649262481663582 -1.38614049188413"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.51" effort="2" velocity="1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_finger_tip_2" type="revolute">
    <parent link="link_finger_2"/>
    <child link="link_finger_tip_2"/>
    <origin xyz="0.044 -0.003 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2" effort="2" velocity="1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_finger_3" type="revolute">
    <parent link="link_6"/>
    <child link="link_finger_3"/>
    <origin xyz="-0.02226 -0.02707 -0.11482" rpy="-1.570796327 0.649262481663582 -1.75545216211587"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.51" effort="2" velocity="1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="joint_finger_tip_3" type="revolute">
    <parent link="link_finger_3"/>
    <child link="link_finger_tip_3"/>
    <origin xyz="0.044 -0.003 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2" effort="2" velocity="1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
