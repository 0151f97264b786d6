<?xml version='1.0' encoding='utf-8'?>
<robot name="hrp4">
  <!-- Written by assets/hrp4/make_urdf.py from the figures of a public HRP-4 URDF. -->
  <link name="body">
    <inertial>
      <origin xyz="-0.0215609 0.00145914 0.14111505" rpy="0 0 0" />
      <mass value="6.93472" />
      <inertia ixx="0.05776087" ixy="7.331e-05" ixz="0.0014889" iyy="0.0285208" iyz="-0.00075717" izz="0.05527734" />
    </inertial>
  </link>
  <link name="imu" />
  <joint name="imu_joint" type="fixed">
    <parent link="body" />
    <child link="imu" />
    <origin xyz="-0.0325 0 0.1095" rpy="0 0 0" />
  </joint>
  <link name="R_HIP_Y_LINK">
    <inertial>
      <origin xyz="-0.01667657 2e-08 0.04993135" rpy="0 0 0" />
      <mass value="1.1356" />
      <inertia ixx="0.00151524" ixy="-2.8e-07" ixz="-0.00048566" iyy="0.00231285" iyz="0" izz="0.00149651" />
    </inertial>
  </link>
  <joint name="R_HIP_Y" type="revolute">
    <origin xyz="0 -0.0875 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="body" />
    <child link="R_HIP_Y_LINK" />
    <limit lower="-0.78539815" upper="0.78539815" effort="41.65" velocity="5.0789081233" />
  </joint>
  <link name="R_HIP_R_LINK">
    <inertial>
      <origin xyz="-0.00431692 0.00595121 -0.00052352" rpy="0 0 0" />
      <mass value="0.58494148" />
      <inertia ixx="0.00046475" ixy="-1.508e-05" ixz="-6.5e-07" iyy="0.00029804" iyz="2.39e-06" izz="0.00061763" />
    </inertial>
  </link>
  <joint name="R_HIP_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="R_HIP_Y_LINK" />
    <child link="R_HIP_R_LINK" />
    <limit lower="-0.436332305555556" upper="0.436332305555556" effort="224.91" velocity="2.82743338823" />
  </joint>
  <link name="R_HIP_P_LINK">
    <inertial>
      <origin xyz="0.00401404 0.01530275 -0.18851723" rpy="0 0 0" />
      <mass value="2.0648" />
      <inertia ixx="0.03160432" ixy="-3.38e-06" ixz="0.00063965" iyy="0.03070237" iyz="0.00133966" izz="0.00275655" />
    </inertial>
    <collision name="thigh_cylinder">
      <origin xyz="0 0 -0.18" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.055" length="0.24" />
      </geometry>
    </collision>
    <collision name="thigh_top">
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.055" />
      </geometry>
    </collision>
    <collision name="thigh_bottom">
      <origin xyz="0 0 -0.3" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.055" />
      </geometry>
    </collision>
  </link>
  <joint name="R_HIP_P" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="R_HIP_R_LINK" />
    <child link="R_HIP_P_LINK" />
    <limit lower="-1.34390350111111" upper="0.418879013333333" effort="114.95" velocity="5.51873109481" />
  </joint>
  <link name="R_KNEE_P_LINK">
    <inertial>
      <origin xyz="-0.01122115 -0.00133701 -0.15252868" rpy="0 0 0" />
      <mass value="2.08123" />
      <inertia ixx="0.01900442" ixy="-4.75e-06" ixz="-0.0014589" iyy="0.01944097" iyz="2.008e-05" izz="0.00189659" />
    </inertial>
    <collision name="shank_cylinder">
      <origin xyz="0 0 -0.15" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.2" />
      </geometry>
    </collision>
    <collision name="shank_top">
      <origin xyz="0 0 -0.05" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.045" />
      </geometry>
    </collision>
    <collision name="shank_bottom">
      <origin xyz="0 0 -0.25" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.045" />
      </geometry>
    </collision>
  </link>
  <joint name="R_KNEE_P" type="revolute">
    <origin xyz="0 0.01905 -0.358" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="R_HIP_P_LINK" />
    <child link="R_KNEE_P_LINK" />
    <limit lower="0.0122173045555556" upper="2.17642554011111" effort="242.76" velocity="2.61799387799" />
  </joint>
  <link name="R_ANKLE_P_LINK">
    <inertial>
      <origin xyz="-0.00368911 -0.00015844 0.00129883" rpy="0 0 0" />
      <mass value="0.26784726" />
      <inertia ixx="8.094e-05" ixy="-1.6e-07" ixz="-1.33e-06" iyy="0.00015522" iyz="-7e-08" izz="0.00017313" />
    </inertial>
  </link>
  <joint name="R_ANKLE_P" type="revolute">
    <origin xyz="0 0 -0.341150993" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="R_KNEE_P_LINK" />
    <child link="R_ANKLE_P_LINK" />
    <limit lower="-0.989601669" upper="0.267035371" effort="163.41" velocity="4.71238898038" />
  </joint>
  <link name="R_ANKLE_R_LINK">
    <inertial>
      <origin xyz="-0.00340792 1e-08 -0.04591586" rpy="0 0 0" />
      <mass value="0.72287828" />
      <inertia ixx="0.00092215" ixy="0" ixz="0.00011963" iyy="0.00102289" iyz="0" izz="0.00089314" />
    </inertial>
  </link>
  <joint name="R_ANKLE_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="R_ANKLE_P_LINK" />
    <child link="R_ANKLE_R_LINK" />
    <limit lower="-0.593411935555556" upper="0.593411935555556" effort="42.07" velocity="5.02654824574" />
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.01130279 -0.01139641 -0.07868422" rpy="0 0 0" />
      <mass value="0.57831553" />
      <inertia ixx="0.00121526" ixy="8.51e-06" ixz="2.787e-05" iyy="0.00254705" iyz="-2.1e-06" izz="0.00362666" />
    </inertial>
    <collision name="sole">
      <origin xyz="0 0 -0.083" rpy="0 0 0" />
      <geometry>
        <box size="0.224 0.13 0.02" />
      </geometry>
    </collision>
  </link>
  <joint name="RightFootForceSensorJoint" type="fixed">
    <parent link="R_ANKLE_R_LINK" />
    <child link="r_foot" />
    <origin xyz="0 0 -0" rpy="0 0 0" />
  </joint>
  <link name="RightFootForceSensor" />
  <joint name="RightFootForceSensorFrame" type="fixed">
    <parent link="r_foot" />
    <child link="RightFootForceSensor" />
    <origin xyz="0 0 -0.093" rpy="0 0 0" />
  </joint>
  <link name="r_sole" />
  <joint name="r_sole_joint" type="fixed">
    <parent link="r_foot" />
    <child link="r_sole" />
    <origin xyz="0 0 -0.093" rpy="0 0 0" />
  </joint>
  <link name="L_HIP_Y_LINK">
    <inertial>
      <origin xyz="-0.01667657 2e-08 0.04993135" rpy="0 0 0" />
      <mass value="1.1356" />
      <inertia ixx="0.00151524" ixy="-2.8e-07" ixz="-0.00048566" iyy="0.00231285" iyz="0" izz="0.00149651" />
    </inertial>
  </link>
  <joint name="L_HIP_Y" type="revolute">
    <origin xyz="0 0.0875 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="body" />
    <child link="L_HIP_Y_LINK" />
    <limit lower="-0.78539815" upper="0.78539815" effort="41.65" velocity="5.0789081233" />
  </joint>
  <link name="L_HIP_R_LINK">
    <inertial>
      <origin xyz="-0.00431692 0.00595121 -0.00052352" rpy="0 0 0" />
      <mass value="0.58494148" />
      <inertia ixx="0.00046475" ixy="-1.508e-05" ixz="-6.5e-07" iyy="0.00029804" iyz="2.39e-06" izz="0.00061763" />
    </inertial>
  </link>
  <joint name="L_HIP_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="L_HIP_Y_LINK" />
    <child link="L_HIP_R_LINK" />
    <limit lower="-0.436332305555556" upper="0.436332305555556" effort="224.91" velocity="2.82743338823" />
  </joint>
  <link name="L_HIP_P_LINK">
    <inertial>
      <origin xyz="0.00400906 -0.00541624 -0.18827632" rpy="0 0 0" />
      <mass value="2.06366" />
      <inertia ixx="0.03174381" ixy="9.784e-05" ixz="0.00063909" iyy="0.03068623" iyz="-0.00254187" izz="0.00291548" />
    </inertial>
    <collision name="thigh_cylinder">
      <origin xyz="0 0 -0.18" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.055" length="0.24" />
      </geometry>
    </collision>
    <collision name="thigh_top">
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.055" />
      </geometry>
    </collision>
    <collision name="thigh_bottom">
      <origin xyz="0 0 -0.3" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.055" />
      </geometry>
    </collision>
  </link>
  <joint name="L_HIP_P" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="L_HIP_R_LINK" />
    <child link="L_HIP_P_LINK" />
    <limit lower="-1.34390350111111" upper="0.418879013333333" effort="114.95" velocity="5.51873109481" />
  </joint>
  <link name="L_KNEE_P_LINK">
    <inertial>
      <origin xyz="-0.01122115 -0.00133701 -0.15252868" rpy="0 0 0" />
      <mass value="2.08123" />
      <inertia ixx="0.01900442" ixy="-4.75e-06" ixz="-0.0014589" iyy="0.01944097" iyz="2.008e-05" izz="0.00189659" />
    </inertial>
    <collision name="shank_cylinder">
      <origin xyz="0 0 -0.15" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.2" />
      </geometry>
    </collision>
    <collision name="shank_top">
      <origin xyz="0 0 -0.05" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.045" />
      </geometry>
    </collision>
    <collision name="shank_bottom">
      <origin xyz="0 0 -0.25" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.045" />
      </geometry>
    </collision>
  </link>
  <joint name="L_KNEE_P" type="revolute">
    <origin xyz="0 -0.01905 -0.358" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="L_HIP_P_LINK" />
    <child link="L_KNEE_P_LINK" />
    <limit lower="0.0122173045555556" upper="2.17642554011111" effort="242.76" velocity="2.61799387799" />
  </joint>
  <link name="L_ANKLE_P_LINK">
    <inertial>
      <origin xyz="-0.00368911 -0.00015844 0.00129883" rpy="0 0 0" />
      <mass value="0.26784726" />
      <inertia ixx="8.094e-05" ixy="-1.6e-07" ixz="-1.33e-06" iyy="0.00015522" iyz="-7e-08" izz="0.00017313" />
    </inertial>
  </link>
  <joint name="L_ANKLE_P" type="revolute">
    <origin xyz="0 0 -0.341150993" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="L_KNEE_P_LINK" />
    <child link="L_ANKLE_P_LINK" />
    <limit lower="-0.989601669" upper="0.267035371" effort="163.41" velocity="4.71238898038" />
  </joint>
  <link name="L_ANKLE_R_LINK">
    <inertial>
      <origin xyz="-0.00340792 0 -0.04591586" rpy="0 0 0" />
      <mass value="0.72287828" />
      <inertia ixx="0.00092215" ixy="0" ixz="0.00011963" iyy="0.00102289" iyz="0" izz="0.00089314" />
    </inertial>
  </link>
  <joint name="L_ANKLE_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="L_ANKLE_P_LINK" />
    <child link="L_ANKLE_R_LINK" />
    <limit lower="-0.593411935555556" upper="0.593411935555556" effort="42.07" velocity="5.02654824574" />
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.01130279 0.01139641 -0.07868422" rpy="0 0 0" />
      <mass value="0.57831553" />
      <inertia ixx="0.00121526" ixy="-8.51e-06" ixz="2.787e-05" iyy="0.00254705" iyz="2.1e-06" izz="0.00362666" />
    </inertial>
    <collision name="sole">
      <origin xyz="0 0 -0.083" rpy="0 0 0" />
      <geometry>
        <box size="0.224 0.13 0.02" />
      </geometry>
    </collision>
  </link>
  <joint name="LeftFootForceSensorJoint" type="fixed">
    <parent link="L_ANKLE_R_LINK" />
    <child link="l_foot" />
    <origin xyz="0 0 -0" rpy="0 0 0" />
  </joint>
  <link name="LeftFootForceSensor" />
  <joint name="LeftFootForceSensorFrame" type="fixed">
    <parent link="l_foot" />
    <child link="LeftFootForceSensor" />
    <origin xyz="0 0 -0.093" rpy="0 0 0" />
  </joint>
  <link name="l_sole" />
  <joint name="l_sole_joint" type="fixed">
    <parent link="l_foot" />
    <child link="l_sole" />
    <origin xyz="0 0 -0.093" rpy="0 0 0" />
  </joint>
  <link name="CHEST_P_LINK">
    <inertial>
      <origin xyz="-0.00442006 0.00280574 0.03664874" rpy="0 0 0" />
      <mass value="1.24072" />
      <inertia ixx="0.00250228" ixy="-1.572e-05" ixz="-1.986e-05" iyy="0.00266086" iyz="0.00013179" izz="0.0015461" />
    </inertial>
  </link>
  <joint name="CHEST_P" type="revolute">
    <origin xyz="0.01 0 0.197" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="body" />
    <child link="CHEST_P_LINK" />
    <limit lower="-0.209439506666667" upper="0.523598766666667" effort="114.95" velocity="5.51873109481" />
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="-0.02868847 -0.00245957 0.20400698" rpy="0 0 0" />
      <mass value="6.67348" />
      <inertia ixx="0.06656275" ixy="-9.681e-05" ixz="0.00599103" iyy="0.05508979" iyz="-0.00017557" izz="0.04262738" />
    </inertial>
  </link>
  <joint name="CHEST_Y" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="CHEST_P_LINK" />
    <child link="torso" />
    <limit lower="-0.610865227777778" upper="0.610865227777778" effort="107.1" velocity="5.92713813977" />
  </joint>
  <link name="NECK_Y_LINK">
    <inertial>
      <origin xyz="-0.01142441 0.00157484 -0.02134892" rpy="0 0 0" />
      <mass value="0.41214752" />
      <inertia ixx="0.00061014" ixy="4.35e-06" ixz="7.329e-05" iyy="0.00068918" iyz="-1.384e-05" izz="0.00040587" />
    </inertial>
  </link>
  <joint name="NECK_Y" type="revolute">
    <origin xyz="-0.04 0 0.434" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="torso" />
    <child link="NECK_Y_LINK" />
    <limit lower="-1.22173045555556" upper="1.22173045555556" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="NECK_P_LINK">
    <inertial>
      <origin xyz="0.00532833 -0.00053047 0.0176936" rpy="0 0 0" />
      <mass value="0.22297511" />
      <inertia ixx="0.00069884" ixy="-7e-07" ixz="3.33e-05" iyy="0.00093286" iyz="-1.51e-06" izz="0.00100342" />
    </inertial>
  </link>
  <joint name="NECK_P" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="NECK_Y_LINK" />
    <child link="NECK_P_LINK" />
    <limit lower="-0.523598766666667" upper="0.436332305555556" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="R_SHOULDER_P_LINK">
    <inertial>
      <origin xyz="0.00141599 0.04257567 0.00031503" rpy="0 0 0" />
      <mass value="0.42049079" />
      <inertia ixx="0.00044203" ixy="-4.93e-06" ixz="-6.1e-07" iyy="0.00014181" iyz="-3.34e-06" izz="0.00044502" />
    </inertial>
  </link>
  <joint name="R_SHOULDER_P" type="revolute">
    <origin xyz="-0.04 -0.17 0.285" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="torso" />
    <child link="R_SHOULDER_P_LINK" />
    <limit lower="-2.56563395666667" upper="1.04719753333333" effort="214.2" velocity="2.96356906989" />
  </joint>
  <link name="R_SHOULDER_R_LINK">
    <inertial>
      <origin xyz="0.00019752 -0.00272557 -0.04191141" rpy="0 0 0" />
      <mass value="0.52070922" />
      <inertia ixx="0.00062647" ixy="-7.3e-06" ixz="-6.476e-05" iyy="0.00071812" iyz="1.818e-05" izz="0.00029856" />
    </inertial>
  </link>
  <joint name="R_SHOULDER_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="R_SHOULDER_P_LINK" />
    <child link="R_SHOULDER_R_LINK" />
    <limit lower="-1.55334300777778" upper="0.174532922222222" effort="60.6" velocity="2.05250720035" />
  </joint>
  <link name="R_SHOULDER_Y_LINK">
    <inertial>
      <origin xyz="-0.00273859 -0.00036268 -0.17426645" rpy="0 0 0" />
      <mass value="1.0874" />
      <inertia ixx="0.00553694" ixy="1.18e-05" ixz="-4.295e-05" iyy="0.00556222" iyz="-9.379e-05" izz="0.00071841" />
    </inertial>
  </link>
  <joint name="R_SHOULDER_Y" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="R_SHOULDER_R_LINK" />
    <child link="R_SHOULDER_Y_LINK" />
    <limit lower="-1.60570288444444" upper="1.60570288444444" effort="63.82" velocity="2.94262511886" />
  </joint>
  <link name="R_ELBOW_P_LINK">
    <inertial>
      <origin xyz="-0.01222096 0.00049299 -0.07271909" rpy="0 0 0" />
      <mass value="0.6594031" />
      <inertia ixx="0.00121955" ixy="3.9e-06" ixz="4.22e-05" iyy="0.00135563" iyz="-1.497e-05" izz="0.00047041" />
    </inertial>
  </link>
  <joint name="R_ELBOW_P" type="revolute">
    <origin xyz="0 0 -0.283" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="R_SHOULDER_Y_LINK" />
    <child link="R_ELBOW_P_LINK" />
    <limit lower="-2.14675494333333" upper="0.0349065844444444" effort="46.99" velocity="2.64940980453" />
  </joint>
  <link name="R_WRIST_Y_LINK">
    <inertial>
      <origin xyz="-0.00749481 9.419e-05 -0.17044123" rpy="0 0 0" />
      <mass value="0.38384092" />
      <inertia ixx="0.00027044" ixy="-9.74e-06" ixz="1.069e-05" iyy="0.00027334" iyz="1.745e-05" izz="0.00022347" />
    </inertial>
  </link>
  <joint name="R_WRIST_Y" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="R_ELBOW_P_LINK" />
    <child link="R_WRIST_Y_LINK" />
    <limit lower="-1.60570288444444" upper="1.60570288444444" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="R_WRIST_P_LINK">
    <inertial>
      <origin xyz="0.00255098 0.00162183 0.01074678" rpy="0 0 0" />
      <mass value="0.25425855" />
      <inertia ixx="8.763e-05" ixy="1.53e-06" ixz="-3.48e-06" iyy="9.159e-05" iyz="4.48e-06" izz="5.571e-05" />
    </inertial>
  </link>
  <joint name="R_WRIST_P" type="revolute">
    <origin xyz="0 0 -0.234" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="R_WRIST_Y_LINK" />
    <child link="R_WRIST_P_LINK" />
    <limit lower="-0.715584981111111" upper="0.715584981111111" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="r_wrist">
    <inertial>
      <origin xyz="-0.0002787005009 -0.005010830448 -0.0893473111" rpy="0 0 0" />
      <mass value="0.52427223" />
      <inertia ixx="0.0009005579996" ixy="-3.470555336e-05" ixz="-4.827193558e-05" iyy="0.001173588997" iyz="2.14000911e-06" izz="0.0004146102399" />
    </inertial>
  </link>
  <joint name="R_WRIST_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="R_WRIST_P_LINK" />
    <child link="r_wrist" />
    <limit lower="-1.60570288444444" upper="1.60570288444444" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="L_SHOULDER_P_LINK">
    <inertial>
      <origin xyz="0.00141599 -0.04257567 -0.00031503" rpy="0 0 0" />
      <mass value="0.42049079" />
      <inertia ixx="0.00044203" ixy="4.93e-06" ixz="6.1e-07" iyy="0.00014181" iyz="-3.34e-06" izz="0.00044502" />
    </inertial>
  </link>
  <joint name="L_SHOULDER_P" type="revolute">
    <origin xyz="-0.04 0.17 0.285" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="torso" />
    <child link="L_SHOULDER_P_LINK" />
    <limit lower="-2.56563395666667" upper="1.04719753333333" effort="214.2" velocity="2.96356906989" />
  </joint>
  <link name="L_SHOULDER_R_LINK">
    <inertial>
      <origin xyz="0.00019752 -8.916e-05 -0.04191141" rpy="0 0 0" />
      <mass value="0.52070922" />
      <inertia ixx="0.00063033" ixy="-6.01e-06" ixz="-6.476e-05" iyy="0.00071812" iyz="-2.895e-05" izz="0.00030242" />
    </inertial>
  </link>
  <joint name="L_SHOULDER_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="L_SHOULDER_P_LINK" />
    <child link="L_SHOULDER_R_LINK" />
    <limit lower="-0.174532922222222" upper="1.55334300777778" effort="60.6" velocity="2.05250720035" />
  </joint>
  <link name="L_SHOULDER_Y_LINK">
    <inertial>
      <origin xyz="-0.00273859 -0.00036268 -0.17426645" rpy="0 0 0" />
      <mass value="1.0874" />
      <inertia ixx="0.00553694" ixy="1.18e-05" ixz="-4.295e-05" iyy="0.00556222" iyz="-9.379e-05" izz="0.00071841" />
    </inertial>
  </link>
  <joint name="L_SHOULDER_Y" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="L_SHOULDER_R_LINK" />
    <child link="L_SHOULDER_Y_LINK" />
    <limit lower="-1.60570288444444" upper="1.60570288444444" effort="63.82" velocity="2.94262511886" />
  </joint>
  <link name="L_ELBOW_P_LINK">
    <inertial>
      <origin xyz="-0.01222096 0.00049299 -0.07271909" rpy="0 0 0" />
      <mass value="0.6594031" />
      <inertia ixx="0.00121955" ixy="3.9e-06" ixz="4.22e-05" iyy="0.00135563" iyz="-1.497e-05" izz="0.00047041" />
    </inertial>
  </link>
  <joint name="L_ELBOW_P" type="revolute">
    <origin xyz="0 0 -0.283" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="L_SHOULDER_Y_LINK" />
    <child link="L_ELBOW_P_LINK" />
    <limit lower="-2.14675494333333" upper="0.0349065844444444" effort="46.99" velocity="2.64940980453" />
  </joint>
  <link name="L_WRIST_Y_LINK">
    <inertial>
      <origin xyz="-0.00749574 -9.418e-05 -0.17044123" rpy="0 0 0" />
      <mass value="0.38384092" />
      <inertia ixx="0.00027044" ixy="9.76e-06" ixz="1.07e-05" iyy="0.00027334" iyz="-1.745e-05" izz="0.00022346" />
    </inertial>
  </link>
  <joint name="L_WRIST_Y" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <parent link="L_ELBOW_P_LINK" />
    <child link="L_WRIST_Y_LINK" />
    <limit lower="-1.60570288444444" upper="1.60570288444444" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="L_WRIST_P_LINK">
    <inertial>
      <origin xyz="-0.00255098 -0.00162183 0.01074678" rpy="0 0 0" />
      <mass value="0.25425855" />
      <inertia ixx="8.763e-05" ixy="1.53e-06" ixz="3.48e-06" iyy="9.159e-05" iyz="-4.48e-06" izz="5.571e-05" />
    </inertial>
  </link>
  <joint name="L_WRIST_P" type="revolute">
    <origin xyz="0 0 -0.234" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <parent link="L_WRIST_Y_LINK" />
    <child link="L_WRIST_P_LINK" />
    <limit lower="-0.715584981111111" upper="0.715584981111111" effort="12.4" velocity="4.1154863762" />
  </joint>
  <link name="l_wrist">
    <inertial>
      <origin xyz="0.0006362300473 0.005031995353 -0.08934754799" rpy="0 0 0" />
      <mass value="0.52427223" />
      <inertia ixx="0.0009004486352" ixy="3.584898622e-05" ixz="-8.598366128e-05" iyy="0.001173282238" iyz="-6.30856381e-07" izz="0.0004141809344" />
    </inertial>
  </link>
  <joint name="L_WRIST_R" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <parent link="L_WRIST_P_LINK" />
    <child link="l_wrist" />
    <limit lower="-1.60570288444444" upper="1.60570288444444" effort="12.4" velocity="4.1154863762" />
  </joint>
</robot>