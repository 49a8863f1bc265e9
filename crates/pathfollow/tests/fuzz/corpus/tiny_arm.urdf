<robot name="tiny">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0 0 0.1" rpy="0.3 0.2 0.1"/><mass value="1"/>
    <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
  <link name="b"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><origin xyz="0 0 0.2" rpy="0 0 0.5"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0" rpy="0.1 0 0"/><axis xyz="1 1 0"/>
    <limit lower="0.1" upper="0.1" effort="0" velocity="0"/></joint>
  <joint name="loop" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 0"/></joint>
</robot>
