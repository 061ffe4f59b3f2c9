<?xml version="1.0"?>
<!--
  Parametric 3-PUU manipulator (Fernandes & Selvakumar, RoSMa 2018), rendered to a TREE URDF.

  Render it with the xacro command alone:  xacro urdf/3puu.urdf.xacro [name:=value ...]
  Every design parameter of puu_pin.Design is an argument, with the same default and the same
  valid range; all values SI (m, rad, kg, kg/m^3). base_radius is derived as
  platform_radius + leg_length * cos(theta0) unless given (then it must equal that to 1e-9 m).
  An invalid value stops xacro with one message naming the argument, its value and the valid
  range. xacro ignores an argument it does not declare: check the spelling of the names below.
  Frames and names follow docs/conventions.md.

  Tree, for each leg i = 1, 2, 3 at phi_i = (i - 1) * 120 deg:
    base -actuator_i (prismatic +z)-> slider_i -proximal_ia-> proximal_cross_i -proximal_ib-> leg_i
         -distal_ia-> distal_cross_i -distal_ib-> yoke_i
  The platform hangs on leg 1 (yoke_1 -fixed-> platform); legs 2 and 3 end in the frames
  leg_2_tip and leg_3_tip. Loop closures, by name: every link platform_anchor_<i> is welded (6D,
  position and orientation) to the link leg_<i>_tip; the actuated joints are actuator_<i>.
  Joint angles are zero at the home pose, which closes exactly because
  base_radius = platform_radius + leg_length * cos(theta0).

  Joint frames of leg i: slider frame x = radial u_i, y = tangent t_i, z = up. The proximal
  cross and leg frames are turned by psi = theta0 - pi/2 about t_i, so that the leg frame's z
  axis runs along the leg s_i, from the proximal to the distal U-joint centre.
  mobility 2R1T: proximal axes t_i (y), s_i (z); distal axes t_i (y), t_i x s_i (x).
  mobility 3T:   proximal axes t_i (y), t_i x s_i (x); distal axes t_i x s_i (x), t_i (y).
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="puu_3puu">
  <xacro:arg name="mobility" default="2R1T"/>
  <xacro:arg name="platform_radius" default="0.05"/>
  <xacro:arg name="leg_length" default="0.07"/>
  <xacro:arg name="theta0" default="1.2217304763960306"/>
  <xacro:arg name="stroke" default="0.05"/>
  <xacro:arg name="base_radius" default=""/>
  <xacro:arg name="proximal_u_limit" default="0.7853981633974483"/>
  <xacro:arg name="distal_u_limit" default="0.7853981633974483"/>
  <xacro:arg name="leg_radius" default="0.004"/>
  <xacro:arg name="joint_radius" default="0.006"/>
  <xacro:arg name="slider_height" default="0.02"/>
  <xacro:arg name="slider_width" default="0.02"/>
  <xacro:arg name="platform_thickness" default="0.008"/>
  <xacro:arg name="drill_offset" default="0.1"/>
  <xacro:arg name="drill_body_radius" default="0.012"/>
  <xacro:arg name="drill_mass" default="0.3"/>
  <xacro:arg name="bit_length" default="0.04"/>
  <xacro:arg name="bit_radius" default="0.00175"/>
  <xacro:arg name="link_density" default="2700.0"/>
  <xacro:arg name="steel_density" default="7850.0"/>

  <!-- Argument checks, in puu_pin.Design's order and with its messages. xacro has no error
       element: xacro.fatal() stops the rendering. -->
  <xacro:if value="${xacro.arg('mobility') not in ('2R1T', '3T')}">
    <xacro:property name="message"
                    value="${'design parameter %r = %r is invalid: one of 2R1T, 3T' % ('mobility', xacro.arg('mobility'))}"/>
    ${xacro.fatal(message)}
  </xacro:if>
  <xacro:macro name="check_range" params="name low high unit low_open:=True high_open:=False">
    <!-- A property evaluates its text to an int or float when it reads as one. -->
    <xacro:property name="value" value="$(arg ${name})"/>
    <xacro:property name="is_number"
                    value="${python.isinstance(value, (int, float)) and not python.isinstance(value, bool)}"/>
    <xacro:property name="inside"
                    value="${is_number and isfinite(value) and (value &gt; low if low_open else value &gt;= low) and (value &lt; high if high_open else value &lt;= high)}"/>
    <xacro:unless value="${inside}">
      <xacro:property name="message"
                      value="${'design parameter %r = %s is invalid: a finite number in %s%g, %g%s %s' % (name, python.repr(python.float(value)) if is_number else python.repr(xacro.arg(name)), '(' if low_open else '[', low, high, ')' if high_open else ']', unit)}"/>
      ${xacro.fatal(message)}
    </xacro:unless>
  </xacro:macro>
  <xacro:macro name="check_less" params="name limit text">
    <xacro:property name="value" value="${python.float(xacro.arg(name))}"/>
    <xacro:unless value="${value &lt; limit}">
      <xacro:property name="message"
                      value="${'design parameter %r = %r is invalid: less than %s = %g m%s' % (name, value, text, limit, ' (the drill body has positive length)' if name == 'bit_length' else '')}"/>
      ${xacro.fatal(message)}
    </xacro:unless>
  </xacro:macro>
  <xacro:check_range name="platform_radius" low="0" high="2" unit="m"/>
  <xacro:check_range name="leg_length" low="0" high="2" unit="m"/>
  <xacro:check_range name="theta0" low="0" high="${pi / 2}" unit="rad" high_open="True"/>
  <xacro:check_range name="stroke" low="0" high="2" unit="m"/>
  <xacro:if value="${xacro.arg('base_radius') != ''}">
    <xacro:check_range name="base_radius" low="0" high="4" unit="m"/>
  </xacro:if>
  <xacro:check_range name="proximal_u_limit" low="0" high="${pi}" unit="rad" high_open="True"/>
  <xacro:check_range name="distal_u_limit" low="0" high="${pi}" unit="rad" high_open="True"/>
  <xacro:check_range name="leg_radius" low="0" high="0.5" unit="m"/>
  <xacro:check_range name="joint_radius" low="0" high="0.5" unit="m"/>
  <xacro:check_range name="slider_height" low="0" high="1" unit="m"/>
  <xacro:check_range name="slider_width" low="0" high="1" unit="m"/>
  <xacro:check_range name="platform_thickness" low="0" high="0.5" unit="m"/>
  <xacro:check_range name="drill_offset" low="0" high="2" unit="m"/>
  <xacro:check_range name="drill_body_radius" low="0" high="0.5" unit="m"/>
  <xacro:check_range name="drill_mass" low="0" high="100" unit="kg"/>
  <xacro:check_range name="bit_length" low="0" high="1" unit="m"/>
  <xacro:check_range name="bit_radius" low="0" high="0.1" unit="m"/>
  <xacro:check_range name="link_density" low="0" high="30000" unit="kg/m^3"/>
  <xacro:check_range name="steel_density" low="0" high="30000" unit="kg/m^3"/>

  <xacro:property name="mobility" value="$(arg mobility)"/>
  <xacro:property name="r" value="${python.float(xacro.arg('platform_radius'))}"/>
  <xacro:property name="L" value="${python.float(xacro.arg('leg_length'))}"/>
  <xacro:property name="theta0" value="${python.float(xacro.arg('theta0'))}"/>
  <xacro:property name="stroke" value="${python.float(xacro.arg('stroke'))}"/>
  <!-- The home pose closes when R = r + L cos(theta0); puu_pin.Design computes it the same way. -->
  <xacro:property name="derived_R" value="${r + L * cos(theta0)}"/>
  <xacro:property name="R"
                  value="${derived_R if xacro.arg('base_radius') == '' else python.float(xacro.arg('base_radius'))}"/>
  <xacro:property name="prox_limit" value="${python.float(xacro.arg('proximal_u_limit'))}"/>
  <xacro:property name="dist_limit" value="${python.float(xacro.arg('distal_u_limit'))}"/>
  <xacro:property name="leg_radius" value="${python.float(xacro.arg('leg_radius'))}"/>
  <xacro:property name="joint_radius" value="${python.float(xacro.arg('joint_radius'))}"/>
  <xacro:property name="slider_height" value="${python.float(xacro.arg('slider_height'))}"/>
  <xacro:property name="slider_width" value="${python.float(xacro.arg('slider_width'))}"/>
  <xacro:property name="platform_thickness" value="${python.float(xacro.arg('platform_thickness'))}"/>
  <xacro:property name="drill_offset" value="${python.float(xacro.arg('drill_offset'))}"/>
  <xacro:property name="drill_body_radius" value="${python.float(xacro.arg('drill_body_radius'))}"/>
  <xacro:property name="drill_mass" value="${python.float(xacro.arg('drill_mass'))}"/>
  <xacro:property name="bit_length" value="${python.float(xacro.arg('bit_length'))}"/>
  <xacro:property name="bit_radius" value="${python.float(xacro.arg('bit_radius'))}"/>
  <xacro:property name="rho" value="${python.float(xacro.arg('link_density'))}"/>
  <xacro:property name="rho_steel" value="${python.float(xacro.arg('steel_density'))}"/>

  <xacro:unless value="${python.abs(R - derived_R) &lt;= 1e-9}">
    <xacro:property name="message"
                    value="${'design parameter %r = %r is invalid: r + L cos(theta0) = %.12g m to 1e-09 m so that the home pose closes; drop base_radius to derive it' % ('base_radius', R, derived_R)}"/>
    ${xacro.fatal(message)}
  </xacro:unless>
  <xacro:check_less name="bit_length" limit="${drill_offset}" text="drill_offset"/>
  <xacro:check_less name="leg_radius" limit="${L / 2}" text="leg_length / 2"/>
  <xacro:check_less name="bit_radius" limit="${drill_body_radius}" text="drill_body_radius"/>
  <xacro:check_less name="drill_body_radius" limit="${r}" text="platform_radius"/>
  <xacro:check_less name="joint_radius" limit="${r / 2}" text="platform_radius / 2"/>

  <xacro:property name="psi" value="${theta0 - pi / 2}"/>
  <xacro:property name="body_length" value="${drill_offset - bit_length}"/>
  <xacro:property name="rail_width" value="${slider_width / 2}"/>
  <xacro:property name="rail_length" value="${2 * stroke + 2 * slider_height}"/>
  <xacro:property name="beam_height" value="${slider_width / 2}"/>
  <xacro:property name="beam_z" value="${-(rail_length / 2 + beam_height / 2)}"/>
  <xacro:property name="actuator_force_limit" value="500.0"/>
  <xacro:property name="actuator_speed_limit" value="0.2"/>
  <xacro:property name="joint_speed_limit" value="10.0"/>

  <xacro:property name="prox_b_axis" value="${'0 0 1' if mobility == '2R1T' else '1 0 0'}"/>
  <xacro:property name="dist_a_axis" value="${'0 1 0' if mobility == '2R1T' else '1 0 0'}"/>
  <xacro:property name="dist_b_axis" value="${'1 0 0' if mobility == '2R1T' else '0 1 0'}"/>

  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="rail_steel"><color rgba="0.65 0.67 0.70 1"/></material>
  <material name="slider_blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="leg_orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="joint_dark"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="platform_green"><color rgba="0.20 0.65 0.35 1"/></material>
  <material name="drill_white"><color rgba="0.90 0.90 0.88 1"/></material>
  <material name="bit_gold"><color rgba="0.85 0.70 0.25 1"/></material>

  <!-- Links that are only frames (and the fixed base) get an explicit zero inertial: a simulator
       that finds none makes one up (PyBullet: 1 kg, unit inertia). Pinocchio, yourdfpy, MuJoCo
       and PyBullet all accept a zero one. -->
  <xacro:macro name="zero_inertial" params="">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </xacro:macro>
  <xacro:macro name="frame_link" params="name">
    <link name="${name}">
      <xacro:zero_inertial/>
    </link>
  </xacro:macro>
  <!-- Inertia of solids about their centre of mass, z the symmetry axis. -->
  <xacro:macro name="cylinder_inertial" params="mass radius length z">
    <inertial>
      <origin xyz="0 0 ${z}" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <inertia ixx="${mass * (3 * radius**2 + length**2) / 12}" ixy="0" ixz="0"
               iyy="${mass * (3 * radius**2 + length**2) / 12}" iyz="0"
               izz="${mass * radius**2 / 2}"/>
    </inertial>
  </xacro:macro>
  <xacro:macro name="box_inertial" params="mass sx sy sz">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <inertia ixx="${mass * (sy**2 + sz**2) / 12}" ixy="0" ixz="0"
               iyy="${mass * (sx**2 + sz**2) / 12}" iyz="0"
               izz="${mass * (sx**2 + sy**2) / 12}"/>
    </inertial>
  </xacro:macro>
  <xacro:macro name="sphere_body" params="name">
    <link name="${name}">
      <xacro:property name="mass" value="${rho_steel * 4 / 3 * pi * joint_radius**3}"/>
      <inertial>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${0.4 * mass * joint_radius**2}" ixy="0" ixz="0"
                 iyy="${0.4 * mass * joint_radius**2}" iyz="0" izz="${0.4 * mass * joint_radius**2}"/>
      </inertial>
      <visual>
        <geometry><sphere radius="${joint_radius}"/></geometry>
        <material name="joint_dark"/>
      </visual>
    </link>
  </xacro:macro>

  <link name="base">
    <xacro:zero_inertial/>
    <xacro:macro name="rail_and_beam" params="phi">
      <visual>
        <origin xyz="${R * cos(phi)} ${R * sin(phi)} 0" rpy="0 0 ${phi}"/>
        <geometry><box size="${rail_width} ${rail_width} ${rail_length}"/></geometry>
        <material name="rail_steel"/>
      </visual>
      <collision>
        <origin xyz="${R * cos(phi)} ${R * sin(phi)} 0" rpy="0 0 ${phi}"/>
        <geometry><box size="${rail_width} ${rail_width} ${rail_length}"/></geometry>
      </collision>
      <visual>
        <origin xyz="${R / 2 * cos(phi + pi / 3)} ${R / 2 * sin(phi + pi / 3)} ${beam_z}"
                rpy="0 0 ${phi + 5 * pi / 6}"/>
        <geometry><box size="${R * sqrt(3) + slider_width} ${slider_width} ${beam_height}"/></geometry>
        <material name="base_grey"/>
      </visual>
      <collision>
        <origin xyz="${R / 2 * cos(phi + pi / 3)} ${R / 2 * sin(phi + pi / 3)} ${beam_z}"
                rpy="0 0 ${phi + 5 * pi / 6}"/>
        <geometry><box size="${R * sqrt(3) + slider_width} ${slider_width} ${beam_height}"/></geometry>
      </collision>
    </xacro:macro>
    <xacro:rail_and_beam phi="0"/>
    <xacro:rail_and_beam phi="${2 * pi / 3}"/>
    <xacro:rail_and_beam phi="${4 * pi / 3}"/>
  </link>

  <xacro:macro name="leg" params="i phi">
    <joint name="actuator_${i}" type="prismatic">
      <parent link="base"/>
      <child link="slider_${i}"/>
      <origin xyz="${R * cos(phi)} ${R * sin(phi)} 0" rpy="0 0 ${phi}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-stroke}" upper="${stroke}" effort="${actuator_force_limit}"
             velocity="${actuator_speed_limit}"/>
    </joint>
    <link name="slider_${i}">
      <xacro:box_inertial mass="${rho * slider_width**2 * slider_height}"
                          sx="${slider_width}" sy="${slider_width}" sz="${slider_height}"/>
      <visual>
        <geometry><box size="${slider_width} ${slider_width} ${slider_height}"/></geometry>
        <material name="slider_blue"/>
      </visual>
      <collision>
        <geometry><box size="${slider_width} ${slider_width} ${slider_height}"/></geometry>
      </collision>
    </link>
    <joint name="proximal_${i}a" type="revolute">
      <parent link="slider_${i}"/>
      <child link="proximal_cross_${i}"/>
      <origin xyz="0 0 0" rpy="0 ${psi} 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="${-prox_limit}" upper="${prox_limit}" effort="0" velocity="${joint_speed_limit}"/>
    </joint>
    <xacro:sphere_body name="proximal_cross_${i}"/>
    <joint name="proximal_${i}b" type="revolute">
      <parent link="proximal_cross_${i}"/>
      <child link="leg_${i}"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="${prox_b_axis}"/>
      <limit lower="${-prox_limit}" upper="${prox_limit}" effort="0" velocity="${joint_speed_limit}"/>
    </joint>
    <link name="leg_${i}">
      <xacro:cylinder_inertial mass="${rho * pi * leg_radius**2 * L}" radius="${leg_radius}"
                               length="${L}" z="${L / 2}"/>
      <visual>
        <origin xyz="0 0 ${L / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${leg_radius}" length="${L}"/></geometry>
        <material name="leg_orange"/>
      </visual>
      <collision>
        <origin xyz="0 0 ${L / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${leg_radius}" length="${L}"/></geometry>
      </collision>
    </link>
    <joint name="distal_${i}a" type="revolute">
      <parent link="leg_${i}"/>
      <child link="distal_cross_${i}"/>
      <origin xyz="0 0 ${L}" rpy="0 0 0"/>
      <axis xyz="${dist_a_axis}"/>
      <limit lower="${-dist_limit}" upper="${dist_limit}" effort="0" velocity="${joint_speed_limit}"/>
    </joint>
    <xacro:sphere_body name="distal_cross_${i}"/>
    <joint name="distal_${i}b" type="revolute">
      <parent link="distal_cross_${i}"/>
      <child link="yoke_${i}"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="${dist_b_axis}"/>
      <limit lower="${-dist_limit}" upper="${dist_limit}" effort="0" velocity="${joint_speed_limit}"/>
    </joint>
    <xacro:sphere_body name="yoke_${i}"/>
  </xacro:macro>

  <xacro:leg i="1" phi="0"/>
  <xacro:leg i="2" phi="${2 * pi / 3}"/>
  <xacro:leg i="3" phi="${4 * pi / 3}"/>

  <!-- The platform rides on leg 1's distal U-joint. -->
  <joint name="platform_mount" type="fixed">
    <parent link="yoke_1"/>
    <child link="platform"/>
    <origin xyz="${-r * cos(psi)} 0 ${-r * sin(psi)}" rpy="0 ${-psi} 0"/>
  </joint>
  <link name="platform">
    <xacro:cylinder_inertial mass="${rho * pi * r**2 * platform_thickness}" radius="${r}"
                             length="${platform_thickness}" z="0"/>
    <visual>
      <geometry><cylinder radius="${r}" length="${platform_thickness}"/></geometry>
      <material name="platform_green"/>
    </visual>
    <collision>
      <geometry><cylinder radius="${r}" length="${platform_thickness}"/></geometry>
    </collision>
  </link>

  <!-- Loop-closure frames: platform_anchor_i (on the platform) = leg_i_tip (end of leg i). -->
  <xacro:macro name="closure_frames" params="i phi">
    <joint name="platform_anchor_${i}_mount" type="fixed">
      <parent link="platform"/>
      <child link="platform_anchor_${i}"/>
      <origin xyz="${r * cos(phi)} ${r * sin(phi)} 0" rpy="0 ${psi} ${phi}"/>
    </joint>
    <xacro:frame_link name="platform_anchor_${i}"/>
    <joint name="leg_${i}_tip_mount" type="fixed">
      <parent link="yoke_${i}"/>
      <child link="leg_${i}_tip"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </joint>
    <xacro:frame_link name="leg_${i}_tip"/>
  </xacro:macro>
  <xacro:closure_frames i="2" phi="${2 * pi / 3}"/>
  <xacro:closure_frames i="3" phi="${4 * pi / 3}"/>

  <!-- The drill hangs below the platform; its frames' z axes point along the drill, downwards
       at home, away from the platform. -->
  <joint name="drill_mount" type="fixed">
    <parent link="platform"/>
    <child link="drill_body"/>
    <origin xyz="0 0 0" rpy="${pi} 0 0"/>
  </joint>
  <link name="drill_body">
    <xacro:cylinder_inertial mass="${drill_mass}" radius="${drill_body_radius}"
                             length="${body_length}" z="${body_length / 2}"/>
    <visual>
      <origin xyz="0 0 ${body_length / 2}" rpy="0 0 0"/>
      <geometry><cylinder radius="${drill_body_radius}" length="${body_length}"/></geometry>
      <material name="drill_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 ${body_length / 2}" rpy="0 0 0"/>
      <geometry><cylinder radius="${drill_body_radius}" length="${body_length}"/></geometry>
    </collision>
  </link>
  <joint name="bit_mount" type="fixed">
    <parent link="drill_body"/>
    <child link="drill_bit"/>
    <origin xyz="0 0 ${body_length}" rpy="0 0 0"/>
  </joint>
  <link name="drill_bit">
    <xacro:cylinder_inertial mass="${rho_steel * pi * bit_radius**2 * bit_length}" radius="${bit_radius}"
                             length="${bit_length}" z="${bit_length / 2}"/>
    <visual>
      <origin xyz="0 0 ${bit_length / 2}" rpy="0 0 0"/>
      <geometry><cylinder radius="${bit_radius}" length="${bit_length}"/></geometry>
      <material name="bit_gold"/>
    </visual>
    <collision>
      <origin xyz="0 0 ${bit_length / 2}" rpy="0 0 0"/>
      <geometry><cylinder radius="${bit_radius}" length="${bit_length}"/></geometry>
    </collision>
  </link>
  <joint name="drill_tip_mount" type="fixed">
    <parent link="drill_bit"/>
    <child link="drill_tip"/>
    <origin xyz="0 0 ${bit_length}" rpy="0 0 0"/>
  </joint>
  <xacro:frame_link name="drill_tip"/>
</robot>
