<?xml version="1.0" encoding="utf-8"?>
<robot name="puma">
  <material name="housing">
    <color rgba="0.75 0.75 0.78 1"/>
  </material>
  <material name="rotor">
    <color rgba="0.25 0.25 0.3 1"/>
  </material>
  <material name="link">
    <color rgba="0.85 0.6 0.2 1"/>
  </material>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="11.6"/>
      <inertia ixx="0.046182499999999994" ixy="0" ixz="0" iyy="0.046182499999999994" iyz="0" izz="0.090625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.125" length="0.03"/>
      </geometry>
      <material name="link"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.125" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <link name="j1_stator">
    <inertial>
      <origin xyz="0 0 0.17500000000000002" rpy="0 0 0"/>
      <mass value="20.2"/>
      <inertia ixx="0.25670833333333337" ixy="0" ixz="0" iyy="0.25670833333333337" iyz="0" izz="0.101"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.17500000000000002" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.35000000000000003"/>
      </geometry>
      <material name="housing"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.17500000000000002" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.35000000000000003"/>
      </geometry>
    </collision>
  </link>
  <link name="j1_rotor">
    <inertial>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <mass value="2.8"/>
      <inertia ixx="0.007583333333333334" ixy="0" ixz="0" iyy="0.007583333333333334" iyz="0" izz="0.013999999999999999"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.05"/>
      </geometry>
      <material name="rotor"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="1.81"/>
      <inertia ixx="0.011474645833333333" ixy="0" ixz="0" iyy="0.011474645833333333" iyz="0" izz="0.0040951250000000015"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.25"/>
      </geometry>
      <material name="link"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.25"/>
      </geometry>
    </collision>
  </link>
  <link name="j2_stator">
    <inertial>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <mass value="14.1"/>
      <inertia ixx="0.10489812500000001" ixy="0" ixz="0" iyy="0.10489812500000001" iyz="0" izz="0.05093625000000001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.085" length="0.26"/>
      </geometry>
      <material name="housing"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.085" length="0.26"/>
      </geometry>
    </collision>
  </link>
  <link name="j2_rotor">
    <inertial>
      <origin xyz="0 0 0.27999999999999997" rpy="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0036852083333333337" ixy="0" ixz="0" iyy="0.0036852083333333337" iyz="0" izz="0.006863750000000001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.27999999999999997" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.085" length="0.04"/>
      </geometry>
      <material name="rotor"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.27999999999999997" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.085" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="j2_bracket">
    <inertial>
      <origin xyz="-0.0925 0 0.1995" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.008467500000000001" ixy="0" ixz="0" iyy="0.006771000000000002" iyz="0" izz="0.0017715000000000003"/>
    </inertial>
    <visual>
      <origin xyz="-0.0925 0 0.1995" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.10200000000000001 0.201"/>
      </geometry>
      <material name="rotor"/>
    </visual>
    <collision>
      <origin xyz="-0.0925 0 0.1995" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.10200000000000001 0.201"/>
      </geometry>
    </collision>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <mass value="1.79"/>
      <inertia ixx="0.03285962666666667" ixy="0" ixz="0" iyy="0.03285962666666667" iyz="0" izz="0.00259192"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.46"/>
      </geometry>
      <material name="link"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.46"/>
      </geometry>
    </collision>
  </link>
  <link name="j3_stator">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="9.3"/>
      <inertia ixx="0.03348" ixy="0" ixz="0" iyy="0.03348" iyz="0" izz="0.01674"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.18"/>
      </geometry>
      <material name="housing"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.18"/>
      </geometry>
    </collision>
  </link>
  <link name="j3_rotor">
    <inertial>
      <origin xyz="0 0 0.195" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0011699999999999998" ixy="0" ixz="0" iyy="0.0011699999999999998" iyz="0" izz="0.0021599999999999996"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.195" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.03"/>
      </geometry>
      <material name="rotor"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.195" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <link name="j3_bracket">
    <inertial>
      <origin xyz="-0.0675 0 0.1395" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.004177500000000001" ixy="0" ixz="0" iyy="0.0033510000000000002" iyz="0" izz="0.0009015000000000003"/>
    </inertial>
    <visual>
      <origin xyz="-0.0675 0 0.1395" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.07200000000000001 0.14100000000000001"/>
      </geometry>
      <material name="rotor"/>
    </visual>
    <collision>
      <origin xyz="-0.0675 0 0.1395" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.07200000000000001 0.14100000000000001"/>
      </geometry>
    </collision>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00018885416666666668" ixy="0" ixz="0" iyy="0.00018885416666666668" iyz="0" izz="0.000354375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.02"/>
      </geometry>
      <material name="link"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.02"/>
      </geometry>
    </collision>
  </link>
  <link name="tcp"/>
  <joint name="base_to_j1_stator" type="fixed">
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="j1_stator"/>
  </joint>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="j1_stator"/>
    <child link="j1_rotor"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="408" velocity="2.617993877991494"/>
    <dynamics damping="115.2" friction="13.5"/>
  </joint>
  <joint name="j1_rotor_to_l1" type="fixed">
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <parent link="j1_rotor"/>
    <child link="l1"/>
  </joint>
  <joint name="l1_to_j2_stator" type="fixed">
    <origin xyz="-0.14999999999999997 0 0.3350000000000001" rpy="0 1.5707963267948963 0"/>
    <parent link="l1"/>
    <child link="j2_stator"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="j2_stator"/>
    <child link="j2_rotor"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.1344640137963142" upper="1.1344640137963142" effort="196" velocity="3.141592653589793"/>
    <dynamics damping="43.900000000000006" friction="5.62"/>
  </joint>
  <joint name="j2_rotor_to_j2_bracket" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="j2_rotor"/>
    <child link="j2_bracket"/>
  </joint>
  <joint name="j2_rotor_to_l2" type="fixed">
    <origin xyz="-0.09999999999999998 0 0.15" rpy="0 -1.5707963267948963 0"/>
    <parent link="j2_rotor"/>
    <child link="l2"/>
  </joint>
  <joint name="l2_to_j3_stator" type="fixed">
    <origin xyz="-0.10499999999999997 0 0.5200000000000001" rpy="0 1.5707963267948963 0"/>
    <parent link="l2"/>
    <child link="j3_stator"/>
  </joint>
  <joint name="j3" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="j3_stator"/>
    <child link="j3_rotor"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.1344640137963142" upper="1.1344640137963142" effort="81" velocity="3.665191429188092"/>
    <dynamics damping="22.700000000000003" friction="2.87"/>
  </joint>
  <joint name="j3_rotor_to_j3_bracket" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="j3_rotor"/>
    <child link="j3_bracket"/>
  </joint>
  <joint name="j3_rotor_to_tool" type="fixed">
    <origin xyz="-0.07499999999999996 0 0.105" rpy="0 -1.5707963267948963 0"/>
    <parent link="j3_rotor"/>
    <child link="tool"/>
  </joint>
  <joint name="tool_to_tcp" type="fixed">
    <origin xyz="0 0 0.27" rpy="0 0 0"/>
    <parent link="tool"/>
    <child link="tcp"/>
  </joint>
</robot>
