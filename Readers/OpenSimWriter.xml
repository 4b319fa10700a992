<ServerManagerConfiguration>
  <ProxyGroup name="writers">
    <WriterProxy name="OpenSimMotionWriter"
                 class="vtkOpenSimWriter"
                 label="OpenSim Motion Writer">
      <Documentation
        long_help="Writes joint angles (IMU Skeleton's JointAngles) as an OpenSim motion file (*.mot)."
        short_help="Write an OpenSim *.mot of joint angles.">
        Writes the table as OpenSim 4 writes inverse-kinematics results: the header Coordinates,
        version=1, nRows, nColumns, inDegrees=yes and endheader, then a tab-separated time column
        and one column per angle. A joint's &lt;joint&gt;_JNTANG array becomes the columns
        &lt;joint&gt;_&lt;component&gt; in degrees (hip_right_flexion, hip_right_abduction,
        hip_right_internal_rotation, knee_left_flexion, ...; ISB components), its included angle
        &lt;joint&gt;_included. Other arrays are written as &lt;point&gt;_&lt;TYPE&gt;_&lt;component&gt;
        in SI units. Missing samples are NaN. OpenSim's plotter and its Python/Matlab TimeSeriesTable
        read the file.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable" />
        </DataTypeDomain>
        <Documentation>A table of the data contract, e.g. IMU Skeleton's JointAngles output.</Documentation>
      </InputProperty>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" panel_visibility="never">
        <Documentation>The *.mot file to write.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Content" command="SetContent" number_of_elements="1" default_values="0"
                         panel_visibility="never">
        <Documentation>0: joint angles (.mot).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SignificantDigits" command="SetSignificantDigits" number_of_elements="1"
                         default_values="0">
        <IntRangeDomain name="range" min="0" max="17" />
        <Documentation>0 (default): the shortest form that reads back exactly; 1 to 17: rounded to that many digits.</Documentation>
      </IntVectorProperty>
      <Hints>
        <WriterFactory extensions="mot" file_description="OpenSim motion (joint angles)" />
      </Hints>
    </WriterProxy>
    <WriterProxy name="OpenSenseOrientationsWriter"
                 class="vtkOpenSimWriter"
                 label="OpenSense Orientations Writer">
      <Documentation
        long_help="Writes the sensors' orientations as the quaternion table (*.sto) OpenSense's IMU inverse kinematics reads."
        short_help="Write an OpenSense orientations *.sto.">
        Writes every &lt;point&gt;_ORNT array (w, x, y, z, sensor to earth) as one column of
        comma-separated quaternions, tab between sensors, with the header DataRate, DataType=Quaternion,
        version=3, OpenSimVersion=4.1 and endheader, as OpenSense writes from an Xsens or APDM trial.
        With OpenSenseNames the columns are the Rajagopal model's IMU frames (pelvis_imu, torso_imu,
        femur_r_imu, tibia_r_imu, calcn_r_imu, humerus_r_imu, radius_r_imu, hand_r_imu and the left
        ones), so IMU Placer and IMU Inverse Kinematics find them. The earth frame is ENU (z up): give
        OpenSense sensor_to_opensim_rotations -1.5708 0 0, as in its Xsens example.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable" />
        </DataTypeDomain>
        <Documentation>A table of the data contract with point_ORNT arrays (a reader, IMU Orientation Fusion).</Documentation>
      </InputProperty>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" panel_visibility="never">
        <Documentation>The *.sto file to write.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Content" command="SetContent" number_of_elements="1" default_values="1"
                         panel_visibility="never">
        <Documentation>1: quaternions (.sto).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="OpenSenseNames" command="SetOpenSenseNames" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Label the columns with OpenSense's IMU frame names (pelvis_imu, femur_r_imu, ...) instead of the tracked points.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SignificantDigits" command="SetSignificantDigits" number_of_elements="1"
                         default_values="0">
        <IntRangeDomain name="range" min="0" max="17" />
        <Documentation>0 (default): the shortest form that reads back exactly; 1 to 17: rounded to that many digits.</Documentation>
      </IntVectorProperty>
      <Hints>
        <WriterFactory extensions="sto" file_description="OpenSense orientations (quaternions)" />
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
